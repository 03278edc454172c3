//! Occlusion culling (`RenderOptions::cull_occluded`): hidden entities are not drawn,
//! and every image equals the one drawing everything, byte for byte, on every backend —
//! the many-cubes scene at several orbit angles, an entity coming out from behind an
//! occluder between two frames (the second phase), a camera cut (no useful last test),
//! blended entities behind opaque ones, every transparency mode, MSAA.

use crate::support::{assert_identical, backends, gpu, set_cameras};
use bevy_ecs::prelude::*;
use glam::{Vec3, Vec4};
use image::RgbaImage;
use lucent_cli::scale::ScaleScene;
use lucent_render::{FrameStats, RenderOptions, Renderer};
use lucent_scene::{
    Ambient, Camera, ClearColor, DirectionalLight, Material, Meshes, Shading, Transform,
    TransparencyMode, primitives,
};

/// A renderer with occlusion culling `on` (cluster culling as by default).
fn renderer(backend: lucent_render::BackendChoice, on: bool) -> Renderer {
    let mut renderer = crate::support::strict(gpu(backend));
    renderer.set_options(RenderOptions {
        cull_occluded: on,
        ..renderer.options()
    });
    renderer
}

fn render(renderer: &mut Renderer, world: &mut World, size: (u32, u32)) -> (RgbaImage, FrameStats) {
    let image = renderer
        .render(world, size.0, size.1)
        .unwrap_or_else(|e| panic!("{}: {e}", renderer.gpu().adapter));
    (image, Renderer::stats(world))
}

#[test]
fn the_many_cubes_are_the_same_with_hidden_ones_left_out() {
    for backend in backends() {
        let scene = ScaleScene::new(4096, 0.5);
        let (mut culled_world, mut whole_world) = (scene.world(), scene.world());
        let (mut on, mut off) = (renderer(backend, true), renderer(backend, false));
        let mut most = 0;
        // Consecutive frames (the last test is the previous frame's), then jumps.
        for frame in [0, 1, 2, 3, 90, 91, 250, 400, 620] {
            scene.set_frame(&mut culled_world, frame);
            scene.set_frame(&mut whole_world, frame);
            let (a, stats) = render(&mut on, &mut culled_world, (192, 108));
            let (b, whole) = render(&mut off, &mut whole_world, (192, 108));
            assert_identical(&format!("orbit frame {frame}"), &on.gpu().adapter, &a, &b);
            assert_eq!(whole.entities_occluded, 0);
            assert!(stats.passes_run.contains(&"occlusion"), "{stats:?}");
            // Every visible entity is drawn once (first phase, second phase or
            // transparent phase) or counted as occluded.
            assert_eq!(
                stats.instances + stats.entities_occluded,
                whole.instances,
                "{stats:?}"
            );
            most = most.max(stats.entities_occluded);
        }
        // Inside a 16³ grid seen from outside, many cubes are behind others.
        assert!(most > 200, "{}: at most {most} occluded", backend.name());
    }
}

/// A wall in front of the camera, a cube behind it at `x`, a blended cube behind the
/// wall's middle, and light.
fn wall_world(x: f32) -> World {
    let mut world = World::new();
    world.insert_resource(ClearColor(Vec4::new(0.1, 0.1, 0.15, 1.0)));
    world.insert_resource(Ambient(Vec3::splat(0.2)));
    let mut meshes = Meshes::default();
    let cube = meshes.add(primitives::cube(1.0).unwrap());
    world.insert_resource(meshes);
    let wall = Material::colored(Vec3::new(0.6, 0.6, 0.6), Shading::Phong);
    world.spawn((
        cube,
        Transform {
            scale: Vec3::new(4.0, 3.0, 0.2),
            ..Transform::default()
        },
        wall,
    ));
    world.spawn((
        cube,
        Transform::from_translation(Vec3::new(x, 0.0, -3.0)),
        Material::colored(Vec3::new(0.9, 0.3, 0.2), Shading::Phong),
    ));
    world.spawn((
        cube,
        Transform::from_translation(Vec3::new(0.0, 0.0, -2.0)),
        Material::colored(Vec3::new(0.2, 0.4, 0.9), Shading::Phong).blended(0.5),
    ));
    // A row of small cubes along the bottom: occlusion culling waits for the GPU only
    // with 64 entities or more in view.
    let small = Material::colored(Vec3::new(0.3, 0.8, 0.3), Shading::Flat);
    for i in 0..64 {
        let x = -1.6 + i as f32 * 0.05;
        world.spawn((
            cube,
            Transform {
                translation: Vec3::new(x, -1.5, 1.0),
                scale: Vec3::splat(0.03),
                ..Transform::default()
            },
            small,
        ));
    }
    world.spawn(DirectionalLight {
        shadows: None,
        direction: Vec3::new(-0.3, -1.0, -0.6),
        intensity: Vec3::ONE,
    });
    world.spawn(Camera {
        position: Vec3::new(0.0, 0.0, 6.0),
        target: Vec3::ZERO,
        ..Camera::default()
    });
    world
}

fn move_hidden_cube(world: &mut World, x: f32) {
    let mut query = world.query::<&mut Transform>();
    for mut t in query.iter_mut(world) {
        if t.translation.z == -3.0 && t.scale == Vec3::ONE {
            t.translation.x = x;
        }
    }
}

#[test]
fn an_entity_coming_out_from_behind_an_occluder_is_drawn_in_the_frame_it_shows() {
    for backend in backends() {
        let (mut on, mut off) = (renderer(backend, true), renderer(backend, false));
        let (mut culled, mut whole) = (wall_world(0.0), wall_world(0.0));
        let mut revealed_in = None;
        let mut occluded_at_first = 0;
        for (frame, x) in [0.0, 0.0, 1.5, 2.5, 3.5, 4.5, 0.0].into_iter().enumerate() {
            move_hidden_cube(&mut culled, x);
            move_hidden_cube(&mut whole, x);
            let (a, stats) = render(&mut on, &mut culled, (128, 96));
            let (b, drawn) = render(&mut off, &mut whole, (128, 96));
            assert_identical(
                &format!("frame {frame}, cube at x = {x}"),
                &on.gpu().adapter,
                &a,
                &b,
            );
            if frame == 1 {
                // Both cubes behind the wall: the red one and the blended one, left
                // out of every pass.
                occluded_at_first = stats.entities_occluded;
                assert_eq!(stats.instances, drawn.instances - 2, "{stats:?}");
            }
            if revealed_in.is_none() && stats.passes_run.contains(&"opaque: revealed") {
                revealed_in = Some(frame);
            }
        }
        assert_eq!(occluded_at_first, 2, "{}", backend.name());
        // The first frame in which the cube, skipped by the first phase, shows.
        assert!(revealed_in.is_some(), "{}: never revealed", backend.name());
    }
}

#[test]
fn an_occluder_moving_away_under_a_still_camera_shows_what_it_hid() {
    for backend in backends() {
        let (mut on, mut off) = (renderer(backend, true), renderer(backend, false));
        let (mut culled, mut whole) = (wall_world(0.0), wall_world(0.0));
        render(&mut on, &mut culled, (128, 96));
        let (_, before) = render(&mut on, &mut culled, (128, 96));
        assert_eq!(before.entities_occluded, 2);
        // Only the wall moves: up, out of the way of both cubes behind it.
        for world in [&mut culled, &mut whole] {
            let wall = entities(world, |t| t.scale == Vec3::new(4.0, 3.0, 0.2));
            world.get_mut::<Transform>(wall[0]).unwrap().translation.y = 4.0;
        }
        let (a, after) = render(&mut on, &mut culled, (128, 96));
        let (b, _) = render(&mut off, &mut whole, (128, 96));
        assert_identical("the wall moved away", &on.gpu().adapter, &a, &b);
        assert_eq!(after.entities_occluded, 0, "{after:?}");
    }
}

#[test]
fn a_camera_cut_draws_what_the_last_test_hid() {
    for backend in backends() {
        let (mut on, mut off) = (renderer(backend, true), renderer(backend, false));
        let (mut culled, mut whole) = (wall_world(0.0), wall_world(0.0));
        render(&mut on, &mut culled, (128, 96));
        let (_, before) = render(&mut on, &mut culled, (128, 96));
        assert_eq!(before.entities_occluded, 2);
        // Cut to the other side of the wall: what was hidden is now in front.
        for world in [&mut culled, &mut whole] {
            set_cameras(world, |c| c.position = Vec3::new(0.5, 0.3, -8.0));
        }
        let (a, after) = render(&mut on, &mut culled, (128, 96));
        let (b, _) = render(&mut off, &mut whole, (128, 96));
        assert_identical("after the cut", &on.gpu().adapter, &a, &b);
        assert!(after.passes_run.contains(&"opaque: revealed"), "{after:?}");
        // Once the flags settle (the frame after a test that changed them re-tests), a
        // still frame tests nothing and reads nothing back.
        render(&mut on, &mut culled, (128, 96));
        render(&mut on, &mut culled, (128, 96));
        let (c, still) = render(&mut on, &mut culled, (128, 96));
        assert_identical("the still frame after", &on.gpu().adapter, &c, &b);
        assert!(!still.passes_run.contains(&"occlusion"), "{still:?}");
        assert_eq!(still.bytes_uploaded, 0);
        assert_eq!(still.entities_occluded, after.entities_occluded);
    }
}

/// The entities of `world` whose transform passes `pick`.
fn entities(world: &mut World, pick: impl Fn(&Transform) -> bool) -> Vec<Entity> {
    world
        .query::<(Entity, &Transform)>()
        .iter(world)
        .filter(|(_, t)| pick(t))
        .map(|(e, _)| e)
        .collect()
}

#[test]
fn when_it_stops_applying_what_it_left_out_comes_back() {
    for backend in backends() {
        let (mut on, mut off) = (renderer(backend, true), renderer(backend, false));
        let (mut culled, mut whole) = (wall_world(0.0), wall_world(0.0));
        render(&mut on, &mut culled, (128, 96));
        let (_, stats) = render(&mut on, &mut culled, (128, 96));
        assert!(stats.passes_run.contains(&"occlusion"), "{stats:?}");
        assert_eq!(
            stats.entities_occluded, 2,
            "the red cube and the blended one"
        );
        // Once on, it stays on down to 48 entities in view (57 here).
        for world in [&mut culled, &mut whole] {
            let few: Vec<Entity> = entities(world, |t| t.scale == Vec3::splat(0.03));
            for &entity in &few[..10] {
                world.despawn(entity);
            }
        }
        let (a, stats) = render(&mut on, &mut culled, (128, 96));
        let (b, _) = render(&mut off, &mut whole, (128, 96));
        assert!(stats.passes_run.contains(&"occlusion"), "{stats:?}");
        assert_identical("57 in view", &on.gpu().adapter, &a, &b);
        // Fewer than 48 entities in view, and the wall gone: nothing is left out any
        // more, and both cubes behind it show (only the removals changed).
        for world in [&mut culled, &mut whole] {
            let gone = entities(world, |t| {
                t.scale == Vec3::splat(0.03) || t.scale == Vec3::new(4.0, 3.0, 0.2)
            });
            for entity in gone {
                world.despawn(entity);
            }
        }
        let (a, stats) = render(&mut on, &mut culled, (128, 96));
        let (b, _) = render(&mut off, &mut whole, (128, 96));
        assert!(!stats.passes_run.contains(&"occlusion"), "{stats:?}");
        assert_eq!(stats.entities_occluded, 0);
        assert_eq!(stats.instances, 2, "{stats:?}");
        assert_identical("after it stops applying", &on.gpu().adapter, &a, &b);
    }
}

#[test]
fn hidden_blended_entities_leave_every_sorting_mode() {
    let modes = [
        TransparencyMode::SortedBackToFront,
        TransparencyMode::Unsorted,
        TransparencyMode::SortedTriangles,
    ];
    for backend in backends() {
        for mode in modes {
            let (mut on, mut off) = (renderer(backend, true), renderer(backend, false));
            let (mut culled, mut whole) = (wall_world(3.5), wall_world(3.5));
            for world in [&mut culled, &mut whole] {
                set_cameras(world, |c| c.transparency = mode);
            }
            render(&mut on, &mut culled, (128, 96));
            let (a, stats) = render(&mut on, &mut culled, (128, 96));
            let (b, _) = render(&mut off, &mut whole, (128, 96));
            assert_identical(&format!("{mode:?}"), &on.gpu().adapter, &a, &b);
            // Only the blended cube is behind the wall (the red one is beside it), and
            // the transparent pass has nothing left to draw.
            assert_eq!(stats.entities_occluded, 1, "{mode:?}: {stats:?}");
            assert!(
                !stats.passes_run.contains(&"transparent"),
                "{mode:?}: {stats:?}"
            );
        }
    }
}

#[test]
fn every_transparency_mode_and_msaa_are_unchanged() {
    let modes = [
        TransparencyMode::SortedBackToFront,
        TransparencyMode::Unsorted,
        TransparencyMode::SortedTriangles,
        TransparencyMode::DepthPeeling { layers: 4 },
        TransparencyMode::WeightedBlended,
    ];
    for backend in backends() {
        let scene = ScaleScene::new(1000, 0.5).with_shadows(true);
        let (mut culled, mut whole) = (scene.world(), scene.world());
        let (mut on, mut off) = (renderer(backend, true), renderer(backend, false));
        for mode in modes {
            let samples: &[u32] = if mode.is_order_independent() {
                &[1]
            } else {
                &[1, 4]
            };
            for &msaa in samples {
                // Two frames: the second starts from the first's test.
                for frame in [40, 41] {
                    for world in [&mut culled, &mut whole] {
                        scene.set_frame(world, frame);
                        set_cameras(world, |c| {
                            c.transparency = mode;
                            c.msaa = msaa;
                        });
                    }
                    let (a, stats) = render(&mut on, &mut culled, (128, 96));
                    let (b, _) = render(&mut off, &mut whole, (128, 96));
                    let case = format!("{mode:?}, msaa {msaa}, frame {frame}");
                    assert_identical(&case, &on.gpu().adapter, &a, &b);
                    // Multisampled views are not culled (their depth is not read back).
                    let tested = stats.passes_run.contains(&"occlusion");
                    assert_eq!(tested, msaa == 1, "{case}");
                    if msaa == 1 && frame == 41 {
                        assert!(stats.entities_occluded > 0, "{case}: {stats:?}");
                    }
                }
            }
        }
    }
}
