//! Several cameras over several frames (SPEC §11): a lone camera that does not clear,
//! linear and sRGB views mixed, cameras that change order or leave the target and
//! come back, and world labels (SPEC §10) placed through a camera's view (GPU, both
//! backends).

use crate::cameras::{
    camera_of, cameras_in_order, grow, pasted_singles, picture_in_picture, split_showcase,
};
use crate::support::accuracy::{check_against_reference, check_image};
use crate::support::{backends, gpu, strict, world};
use bevy_ecs::prelude::*;
use glam::{Vec2, Vec3, Vec4};
use lucent_render::Renderer;
use lucent_scene::{Camera, CameraViewport, Text, Transform, ViewRect};

/// Renders `make()`, applies `change`, renders again and holds the second frame to
/// SPEC §5 against the reference's image of the changed world.
fn check_second_frame(case: &str, make: fn() -> World, change: fn(&mut World), size: (u32, u32)) {
    for backend in backends() {
        let mut renderer = strict(gpu(backend));
        let mut w = make();
        renderer.render(&mut w, size.0, size.1).unwrap();
        change(&mut w);
        let image = renderer.render(&mut w, size.0, size.1).unwrap();
        let expected = lucent_reference::render(&w, size.0, size.1).unwrap();
        let label = format!("{case}-{}", backend.name());
        let report = check_image(
            &label,
            backend.name(),
            &expected,
            &expected.edge_mask(),
            &image,
        );
        assert_eq!(report.off_edge_outliers, 0, "{label}");
    }
}

/// Lifts every drawable entity of `w` a little.
fn lift(w: &mut World) {
    let mut q = w.query_filtered::<&mut Transform, With<lucent_scene::MeshHandle>>();
    for mut transform in q.iter_mut(w) {
        transform.translation.y += 0.25;
    }
}

#[test]
fn a_lone_camera_that_does_not_clear_starts_from_the_clear_colour_every_frame() {
    // The first view clears the frame's image itself: no trail of the last frame.
    check_second_frame(
        "cameras-no-clear-alone",
        || {
            let mut w = world(lucent_scene::showcase::SHOWCASE_RON);
            let camera = camera_of(&mut w);
            w.entity_mut(camera).insert(CameraViewport {
                clear: false,
                ..Default::default()
            });
            w
        },
        lift,
        (96, 64),
    );
}

#[test]
fn views_in_mixed_encodings_match_the_reference() {
    // A linear main view with an sRGB inset that does not clear (it decodes the
    // linear bytes under it), and a split screen whose right half is sRGB.
    let srgb_inset = || {
        let mut w = picture_in_picture();
        let mut q = w.query::<(&mut Camera, &CameraViewport)>();
        for (mut camera, viewport) in q.iter_mut(&mut w) {
            if !viewport.clear {
                camera.output = lucent_scene::OutputEncoding::Srgb;
            }
        }
        w
    };
    let srgb_right = || {
        let mut w = split_showcase();
        let mut q = w.query::<(&mut Camera, &CameraViewport)>();
        for (mut camera, viewport) in q.iter_mut(&mut w) {
            if viewport.order == 1 {
                camera.output = lucent_scene::OutputEncoding::Srgb;
            }
        }
        w
    };
    for (case, make) in [
        ("cameras-srgb-inset", srgb_inset as fn() -> World),
        ("cameras-srgb-right", srgb_right),
    ] {
        for report in check_against_reference(case, make, 128, 64) {
            assert_eq!(report.off_edge_outliers, 0, "{}", report.case);
        }
    }
}

#[test]
fn cameras_that_change_order_keep_their_views_current() {
    // The camera first in order owns the world's copy of the per-view state; swapping
    // the order moves it, and each view must still see every change.
    let swap = |w: &mut World| {
        let mut q = w.query::<&mut CameraViewport>();
        for mut viewport in q.iter_mut(w) {
            viewport.order = 1 - viewport.order;
        }
    };
    for backend in backends() {
        let mut renderer = strict(gpu(backend));
        let mut w = split_showcase();
        renderer.render(&mut w, 128, 64).unwrap();
        swap(&mut w);
        lift(&mut w);
        let swapped = renderer.render(&mut w, 128, 64).unwrap();
        swap(&mut w);
        grow(&mut w);
        let back = renderer.render(&mut w, 128, 64).unwrap();
        let lifted = || {
            let mut w = split_showcase();
            lift(&mut w);
            w
        };
        let grown = || {
            let mut w = split_showcase();
            lift(&mut w);
            grow(&mut w);
            w
        };
        // The right camera off the target for a frame (not drawn) while everything
        // moves, then back with the same view: its view must see that move.
        let right = cameras_in_order(&w, (128, 64))[1];
        let on_target = *w.get::<CameraViewport>(right).unwrap();
        w.entity_mut(right).insert(CameraViewport {
            rect: ViewRect::Pixels {
                x: 1000,
                y: 0,
                width: 8,
                height: 8,
            },
            ..on_target
        });
        renderer.render(&mut w, 128, 64).unwrap();
        lift(&mut w);
        renderer.render(&mut w, 128, 64).unwrap();
        w.entity_mut(right).insert(on_target);
        let returned = renderer.render(&mut w, 128, 64).unwrap();
        let lifted_twice = || {
            let mut w = split_showcase();
            lift(&mut w);
            grow(&mut w);
            lift(&mut w);
            w
        };
        for (frame, make, what) in [
            (&swapped, &lifted as &dyn Fn() -> World, "swapped"),
            (&back, &grown, "swapped back and grown"),
            (&returned, &lifted_twice, "back on the target"),
        ] {
            let pasted = pasted_singles(backend, &make, 128, 64);
            let differing = frame
                .pixels()
                .zip(pasted.pixels())
                .filter(|(a, b)| a != b)
                .count();
            assert_eq!(differing, 0, "{} {what}", backend.name());
        }
    }
}

/// A 4 × 4 white square labelling a point 1.4 above the middle sphere, placed by
/// `camera` (or the first camera).
fn labelled(mut w: World, camera: Option<Entity>) -> (World, Entity) {
    let label = w
        .spawn((
            lucent_scene::UiRect {
                size: Vec2::new(4.0, 4.0),
                color: Vec4::ONE,
            },
            lucent_scene::WorldLabel {
                offset: Vec3::new(0.0, 1.4, 0.0),
                camera,
                z: 0,
            },
        ))
        .id();
    (w, label)
}

#[test]
fn a_world_label_sits_on_its_projected_point_and_follows_its_entity() {
    for backend in backends() {
        let mut renderer = strict(gpu(backend));
        let (mut w, label) = labelled(world(lucent_scene::showcase::SHOWCASE_RON), None);
        let main = camera_of(&mut w);
        let camera = *w.get::<Camera>(main).unwrap();
        let (width, height) = (120u32, 80u32);
        for x in [0.0f32, 0.8] {
            w.get_mut::<Transform>(label).unwrap().translation.x = x;
            let image = renderer.render(&mut w, width, height).unwrap();
            // The point through the camera's matrices, by hand: clip = P·V·p, then
            // pixels with y down; the square's bottom centre goes there, its top-left
            // corner 2 left and 4 up, rounded half up.
            let view = camera.view(width as f32 / height as f32);
            let clip = view.view_projection * Vec3::new(x, 1.4, 0.0).extend(1.0);
            let ndc = clip.truncate() / clip.w;
            let px = (ndc.x + 1.0) * 0.5 * width as f32;
            let py = (1.0 - ndc.y) * 0.5 * height as f32;
            let (x0, y0) = (
                (px - 2.0 + 0.5).floor() as u32,
                (py - 4.0 + 0.5).floor() as u32,
            );
            for dy in 0..4 {
                for dx in 0..4 {
                    let p = image.get_pixel(x0 + dx, y0 + dy).0;
                    assert_eq!(
                        p[..3],
                        [255, 255, 255],
                        "{}: x = {x}, ({dx}, {dy})",
                        backend.name()
                    );
                }
            }
            assert_ne!(image.get_pixel(x0 + 4, y0 + 1).0[..3], [255, 255, 255]);
        }
        // Behind the camera: not drawn.
        w.get_mut::<Transform>(label).unwrap().translation = Vec3::new(0.0, 0.0, 20.0);
        renderer.render(&mut w, width, height).unwrap();
        assert_eq!(Renderer::stats(&w).ui_quads, 0, "{}", backend.name());
    }
}

#[test]
fn world_labels_in_views_match_the_reference() {
    // A text label over the sphere in the right-hand (orbited) view of the split
    // showcase, and a square label in the first view.
    let make = || {
        let w = split_showcase();
        let right = cameras_in_order(&w, (128, 64))[1];
        let (mut w, _) = labelled(w, None);
        // The text's entity and the right camera are children of moved parents: both
        // renderers place them in world space.
        let holder = w
            .spawn(Transform::from_translation(Vec3::new(0.4, 0.0, 0.2)))
            .id();
        let rig = w
            .spawn(Transform::from_translation(Vec3::new(0.0, 0.3, 0.0)))
            .id();
        w.entity_mut(right).insert(lucent_scene::ChildOf(rig));
        w.spawn((
            Text::new("ball").with_size(10.0),
            lucent_scene::WorldLabel {
                offset: Vec3::new(0.0, 1.2, 0.0),
                camera: Some(right),
                z: 1,
            },
            lucent_scene::ChildOf(holder),
        ));
        w
    };
    for report in check_against_reference("cameras-world-labels", make, 128, 64) {
        assert_eq!(report.off_edge_outliers, 0, "{}", report.case);
    }
}

#[test]
fn a_split_screen_scene_file_matches_the_reference() {
    // Two cameras, a layer only the right one draws, and a score line, all from RON.
    let make = || {
        world(
            r#"Scene(ambient: (0.2, 0.2, 0.2), clear_color: (0.1, 0.1, 0.15, 1.0),
              camera: (position: (0.0, 1.0, 5.0),
                       viewport: (rect: Fraction(x: 0.0, y: 0.0, width: 0.5, height: 1.0))),
              cameras: [(position: (4.0, 1.0, 3.0), layers: [0, 1],
                         viewport: (order: 1, rect: Fraction(x: 0.5, y: 0.0, width: 0.5, height: 1.0)))],
              lights: [Point(position: (2.0, 3.0, 4.0), intensity: (0.9, 0.9, 0.9))],
              entities: [
                (mesh: Sphere(radius: 1.0, sectors: 16, stacks: 8),
                 material: (diffuse: (0.8, 0.4, 0.2), shading: Gouraud)),
                (mesh: Cube(size: 0.6), transform: (translation: (0.0, 1.5, 0.0)), layers: [1],
                 material: (diffuse: (0.2, 0.8, 0.3), shading: Flat)),
              ],
              ui: [Text(text: "1 : 0", size: 12.0, anchor: Top, offset: (0.0, 2.0))],
            )"#,
        )
    };
    for report in check_against_reference("cameras-scene-file", make, 128, 64) {
        assert_eq!(report.off_edge_outliers, 0, "{}", report.case);
    }
}
