//! Several cameras (SPEC §11): split screen equals single-camera renders pasted
//! together, a picture-in-picture that does not clear, render layers per camera,
//! transparency ordered per view, statistics per view, all against the reference too
//! (GPU, both backends).

use crate::assets::unlit;
use crate::support::accuracy::check_against_reference;
use crate::support::{backends, gpu, strict, world};
use bevy_ecs::prelude::*;
use glam::{Vec2, Vec3, Vec4};
use image::RgbaImage;
use lucent_render::{RenderError, Renderer};
use lucent_scene::{
    Anchor, Camera, CameraViewport, Meshes, RenderLayers, ScreenPosition, Text, Transform,
    TransparencyMode, ViewRect, primitives,
};

/// The left or right half of the target.
fn half(right: bool) -> ViewRect {
    ViewRect::Fraction {
        x: if right { 0.5 } else { 0.0 },
        y: 0.0,
        width: 0.5,
        height: 1.0,
    }
}

/// The scene's one camera.
pub(crate) fn camera_of(w: &mut World) -> Entity {
    w.query_filtered::<Entity, With<Camera>>()
        .single(w)
        .unwrap()
}

/// Two blended panes, red at z = 0.5 and blue at z = −0.5, lit by ambient light alone,
/// seen through a camera at +z on the left half and one at −z on the right half.
fn panes(left: TransparencyMode, right: TransparencyMode) -> World {
    let pane = |z: f32, color: &str| {
        format!(
            "(mesh: Quad(width: 2.0, height: 2.0), transform: (translation: (0.0, 0.0, {z})),
              material: (ambient: {color}, diffuse: (0.0, 0.0, 0.0), alpha: 0.5,
                         alpha_mode: Blend, two_sided: true)),"
        )
    };
    let mut w = world(&format!(
        "Scene(ambient: (1.0, 1.0, 1.0),
          camera: (projection: Orthographic(height: 4.0, near: 0.1, far: 20.0),
                   position: (0.0, 0.0, 5.0), transparency: {left:?}),
          entities: [{}{}])",
        pane(0.5, "(1.0, 0.0, 0.0)"),
        pane(-0.5, "(0.0, 0.0, 1.0)")
    ));
    let a = camera_of(&mut w);
    w.entity_mut(a).insert(CameraViewport {
        rect: half(false),
        ..Default::default()
    });
    let back = Camera {
        position: Vec3::new(0.0, 0.0, -5.0),
        transparency: right,
        ..*w.get::<Camera>(a).unwrap()
    };
    w.spawn((
        back,
        CameraViewport {
            rect: half(true),
            order: 1,
            ..Default::default()
        },
        Name::new("back camera"),
    ));
    w
}

/// The showcase through its camera on the left and an orbited one on the right, with a
/// score line over both.
pub(crate) fn split_showcase() -> World {
    let mut w = world(lucent_scene::showcase::SHOWCASE_RON);
    let a = camera_of(&mut w);
    w.entity_mut(a).insert(CameraViewport {
        rect: half(false),
        ..Default::default()
    });
    let orbited = w.get::<Camera>(a).unwrap().orbited(50.0);
    w.spawn((
        orbited,
        CameraViewport {
            rect: half(true),
            order: 1,
            ..Default::default()
        },
    ));
    w
}

/// `world` with only `keep` of its cameras, drawing the whole target.
fn only_camera(mut w: World, keep: Entity) -> World {
    let cameras: Vec<Entity> = w
        .query_filtered::<Entity, With<Camera>>()
        .iter(&w)
        .collect();
    for camera in cameras {
        if camera != keep {
            w.despawn(camera);
        }
    }
    w.entity_mut(keep).remove::<CameraViewport>();
    w
}

/// The cameras of `w` in drawing order.
pub(crate) fn cameras_in_order(w: &World, size: (u32, u32)) -> Vec<Entity> {
    lucent_scene::camera_views(w, size)
        .iter()
        .map(|v| v.entity)
        .collect()
}

/// Each camera of the two-view world `make()` rendered alone at half width, pasted side
/// by side.
pub(crate) fn pasted_singles(
    backend: lucent_render::BackendChoice,
    make: &impl Fn() -> World,
    width: u32,
    height: u32,
) -> RgbaImage {
    let mut pasted = RgbaImage::new(width, height);
    let order = cameras_in_order(&make(), (width, height));
    for (k, camera) in order.into_iter().enumerate() {
        let mut single = only_camera(make(), camera);
        let image = strict(gpu(backend))
            .render(&mut single, width / 2, height)
            .unwrap();
        image::imageops::replace(&mut pasted, &image, (k as u32 * width / 2) as i64, 0);
    }
    pasted
}

/// Splits `make()` into left and right halves and checks the split frame equals each
/// camera rendered alone at half width, pasted side by side, pixel for pixel.
fn assert_pasted(case: &str, make: impl Fn() -> World, width: u32, height: u32) {
    for backend in backends() {
        let mut renderer = strict(gpu(backend));
        let mut split = make();
        let frame = renderer.render(&mut split, width, height).unwrap();
        let stats = Renderer::stats(&split);
        assert_eq!(stats.views.len(), 2, "{case}: one entry per view");
        let pasted = pasted_singles(backend, &make, width, height);
        let differing = frame
            .pixels()
            .zip(pasted.pixels())
            .filter(|(a, b)| a != b)
            .count();
        assert_eq!(
            differing,
            0,
            "{case} on {}: the split frame differs from the pasted singles",
            backend.name()
        );
    }
}

#[test]
fn split_screen_equals_two_single_camera_renders_pasted() {
    assert_pasted(
        "panes",
        || {
            panes(
                TransparencyMode::SortedBackToFront,
                TransparencyMode::WeightedBlended,
            )
        },
        96,
        48,
    );
    // Shadows: each view fits its own cascades.
    assert_pasted("showcase", split_showcase, 160, 64);
}

/// 240 small cubes over the showcase's spheres on layer 2, which only the left camera
/// draws, and the showcase's entities moved: the instance buffers grow while the right view's
/// draw list keeps its length.
pub(crate) fn grow(w: &mut World) {
    let left = cameras_in_order(w, (128, 64))[0];
    w.entity_mut(left).insert(RenderLayers::layer(0).with(2));
    let mut q = w.query_filtered::<&mut Transform, With<lucent_scene::MeshHandle>>();
    for mut transform in q.iter_mut(w) {
        transform.translation.y += 0.3;
    }
    let cube = primitives::cube(0.15).unwrap();
    let cube = w.resource_mut::<Meshes>().add(cube);
    for i in 0..240 {
        let (x, y) = ((i % 24) as f32 * 0.25 - 3.0, (i / 24) as f32 * 0.25 + 1.2);
        let color = Vec3::new((i % 7) as f32 / 7.0, 0.5, (i % 5) as f32 / 5.0);
        w.spawn((
            cube,
            unlit(color),
            Transform::from_translation(Vec3::new(x, y, 0.5)),
            RenderLayers::layer(2),
        ));
    }
}

#[test]
fn views_follow_a_scene_that_grows() {
    // The instance buffers every view binds are replaced when they grow: the second
    // view must bind the new ones too.
    for backend in backends() {
        let mut renderer = strict(gpu(backend));
        let mut w = split_showcase();
        renderer.render(&mut w, 128, 64).unwrap();
        grow(&mut w);
        let frame = renderer.render(&mut w, 128, 64).unwrap();
        let grown = || {
            let mut w = split_showcase();
            grow(&mut w);
            w
        };
        let pasted = pasted_singles(backend, &grown, 128, 64);
        let differing = frame
            .pixels()
            .zip(pasted.pixels())
            .filter(|(a, b)| a != b)
            .count();
        assert_eq!(differing, 0, "{}", backend.name());
    }
}

#[test]
fn each_view_sorts_its_own_transparency() {
    // Seen from +z the red pane is in front, from −z the blue one: the front pane's
    // half over the back pane's half over black, each blend stored in 8 bits.
    // Back: 0.5·(0, 0, 1) + 0.5·0 = (0, 0, 0.5) → 128; front red: 0.5·(1, 0, 0) +
    // 0.5·(0, 0, 128/255) → (128, 0, 64); and mirrored for the other view.
    for backend in backends() {
        let mut w = panes(
            TransparencyMode::SortedBackToFront,
            TransparencyMode::SortedBackToFront,
        );
        let image = strict(gpu(backend)).render(&mut w, 64, 32).unwrap();
        for (x, want) in [(16, [128, 0, 64]), (48, [64, 0, 128])] {
            let p = image.get_pixel(x, 16).0;
            for c in 0..3 {
                assert!(
                    p[c].abs_diff(want[c]) <= 1,
                    "{}: pixel ({x}, 16) is {p:?}, want {want:?}",
                    backend.name()
                );
            }
        }
    }
}

#[test]
fn views_match_the_reference() {
    for (case, make) in [
        (
            "cameras-panes-peeling",
            (|| {
                panes(
                    TransparencyMode::SortedBackToFront,
                    TransparencyMode::DepthPeeling { layers: 4 },
                )
            }) as fn() -> World,
        ),
        ("cameras-showcase-hud", || {
            let mut w = split_showcase();
            w.spawn((
                Text::new("P1 3  P2 5").with_size(12.0),
                ScreenPosition::new(Anchor::Top, Vec2::new(0.0, 2.0)),
            ));
            w
        }),
        ("cameras-picture-in-picture", picture_in_picture),
    ] {
        for report in check_against_reference(case, make, 128, 64) {
            assert_eq!(report.off_edge_outliers, 0, "{}", report.case);
        }
    }
}

/// Where the picture-in-picture camera draws.
const PIP: (u32, u32, u32, u32) = (6, 4, 40, 30);

/// The showcase, and a green cube on layer 1 above the spheres that only a second
/// camera, drawing layer 1 into a corner without clearing it, shows.
pub(crate) fn picture_in_picture() -> World {
    let mut w = world(lucent_scene::showcase::SHOWCASE_RON);
    let main = camera_of(&mut w);
    let cube = primitives::cube(0.8).unwrap();
    let cube = w.resource_mut::<Meshes>().add(cube);
    w.spawn((
        cube,
        unlit(Vec3::new(0.1, 0.9, 0.2)),
        Transform::from_translation(Vec3::new(0.0, 1.6, 0.0)),
        RenderLayers::layer(1),
    ));
    let inset = Camera {
        position: Vec3::new(0.0, 1.6, 3.0),
        target: Vec3::new(0.0, 1.6, 0.0),
        ..*w.get::<Camera>(main).unwrap()
    };
    let (x, y, width, height) = PIP;
    w.spawn((
        inset,
        CameraViewport {
            order: 1,
            rect: ViewRect::Pixels {
                x,
                y,
                width,
                height,
            },
            clear: false,
        },
        RenderLayers::layer(1),
    ));
    w
}

#[test]
fn a_picture_in_picture_that_does_not_clear_and_layers_per_camera() {
    let (px, py, pw, ph) = PIP;
    let inside = |x: u32, y: u32| x >= px && x < px + pw && y >= py && y < py + ph;
    for backend in backends() {
        let mut w = picture_in_picture();
        let frame = strict(gpu(backend)).render(&mut w, 128, 64).unwrap();
        let main = cameras_in_order(&w, (128, 64))[0];
        let mut alone = only_camera(picture_in_picture(), main);
        let main_only = strict(gpu(backend)).render(&mut alone, 128, 64).unwrap();
        // The same camera drawing layer 1 too: the cube would show in the main view.
        alone
            .entity_mut(main)
            .insert(RenderLayers::layer(0).with(1));
        let with_cube = strict(gpu(backend)).render(&mut alone, 128, 64).unwrap();
        let (mut outside_diff, mut cube_in_main, mut inset_cube, mut inset_kept) = (0, 0, 0, 0);
        for (x, y, p) in frame.enumerate_pixels() {
            let under = main_only.get_pixel(x, y);
            if inside(x, y) {
                if p == under {
                    inset_kept += 1;
                } else {
                    inset_cube += 1;
                }
            } else {
                outside_diff += (p != under) as usize;
                cube_in_main += (with_cube.get_pixel(x, y) != under) as usize;
            }
        }
        let name = backend.name();
        assert_eq!(
            outside_diff, 0,
            "{name}: outside the inset the frame is the main camera's, without the cube"
        );
        assert!(
            cube_in_main > 20,
            "{name}: the cube lies in the main camera's view ({cube_in_main} pixels) when its layer is drawn"
        );
        assert!(
            inset_cube > 80 && inset_kept > 100,
            "{name}: the inset draws the cube ({inset_cube} pixels) over the main view it keeps ({inset_kept})"
        );
    }
}

#[test]
fn statistics_are_per_view_and_a_still_frame_of_views_uploads_nothing() {
    for backend in backends() {
        let mut renderer = strict(gpu(backend));
        let mut w = split_showcase();
        renderer.render(&mut w, 96, 48).unwrap();
        let first = Renderer::stats(&w);
        assert_eq!(first.views.len(), 2);
        assert_eq!(first.views[0].rect, [0, 0, 48, 48]);
        assert_eq!(first.views[1].rect, [48, 0, 48, 48]);
        let draws: usize = first.views.iter().map(|v| v.stats.draws).sum();
        assert_eq!(first.draws, draws, "the frame's draws are its views'");
        assert!(first.views.iter().all(|v| v.stats.draws >= 4));
        renderer.render(&mut w, 96, 48).unwrap();
        let still = Renderer::stats(&w);
        assert_eq!(still.bytes_uploaded, 0, "{}", backend.name());
        assert!(
            still.views.iter().all(|v| v.stats.bytes_uploaded == 0
                && v.stats.cull_tests == 0
                && !v.stats.transparent_sorted),
            "{}: {:?}",
            backend.name(),
            still.views.iter().map(|v| &v.stats).collect::<Vec<_>>()
        );
    }
}

#[test]
fn view_errors_are_typed_and_forgiven_outside_strict() {
    for backend in backends() {
        // A multisampled view that does not clear: an error under strict…
        let make = || {
            let mut w = picture_in_picture();
            let mut q = w.query::<(&mut Camera, &CameraViewport)>();
            for (mut camera, viewport) in q.iter_mut(&mut w) {
                if !viewport.clear {
                    camera.msaa = 4;
                }
            }
            w
        };
        let error = strict(gpu(backend))
            .render(&mut make(), 64, 48)
            .unwrap_err();
        assert!(
            matches!(error, RenderError::BadCamera { .. }),
            "{}: {error}",
            backend.name()
        );
        // …reported and cleared otherwise: the inset's corner is the clear colour
        // (0.05, 0.05, 0.08) → (13, 13, 20), not the main view's floor.
        let mut renderer = Renderer::new(gpu(backend));
        let mut w = make();
        let image = renderer.render(&mut w, 128, 64).unwrap();
        assert!(
            Renderer::stats(&w)
                .skipped
                .iter()
                .any(|s| s.reason.contains("does not clear")),
            "{}",
            backend.name()
        );
        let corner = image.get_pixel(PIP.0, PIP.1 + PIP.3 - 1).0;
        assert!(
            corner[..3]
                .iter()
                .zip([13u8, 13, 20])
                .all(|(a, b)| a.abs_diff(b) <= 1),
            "{}: {corner:?}",
            backend.name()
        );
        let expected = lucent_reference::render(&w, 128, 64).unwrap();
        assert_eq!(
            expected.rgba.get_pixel(PIP.0, PIP.1 + PIP.3 - 1).0[..3],
            corner[..3]
        );
        // A viewport entirely off the target: no view to draw.
        let mut w = world(lucent_scene::showcase::SHOWCASE_RON);
        let camera = camera_of(&mut w);
        w.entity_mut(camera).insert(CameraViewport {
            rect: ViewRect::Pixels {
                x: 500,
                y: 0,
                width: 10,
                height: 10,
            },
            ..Default::default()
        });
        let mut renderer = Renderer::new(gpu(backend));
        let error = renderer.render(&mut w, 64, 48).unwrap_err();
        assert!(error.to_string().contains("viewport"), "{error}");
        assert!(lucent_reference::render(&w, 64, 48).is_err());
    }
}

#[test]
fn a_screen_layer_over_views_is_drawn_once_over_the_whole_frame() {
    for backend in backends() {
        let mut renderer = strict(gpu(backend));
        let mut w = split_showcase();
        w.spawn((
            lucent_scene::UiRect {
                size: Vec2::new(96.0, 4.0),
                color: Vec4::ONE,
            },
            ScreenPosition::new(Anchor::Bottom, Vec2::ZERO),
        ));
        let image = renderer.render(&mut w, 96, 48).unwrap();
        // A white bar across both views along the bottom.
        for x in 0..96 {
            assert_eq!(image.get_pixel(x, 46).0[..3], [255, 255, 255], "x = {x}");
        }
        let stats = Renderer::stats(&w);
        assert_eq!(stats.ui_quads, 1, "{}", backend.name());
        assert_eq!(
            stats.passes_run.iter().filter(|p| **p == "ui").count(),
            1,
            "{}",
            backend.name()
        );
    }
}
