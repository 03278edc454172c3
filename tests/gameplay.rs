//! Gameplay queries in `lucent_scene` (no GPU in them): a ray from the camera through a
//! pixel's centre hits what both renderers draw at that pixel.

use crate::support::{backends, render, rgb};
use bevy_ecs::world::World;
use glam::{Vec2, Vec3};
use lucent_scene::{Aabb, Camera, Material, Meshes, Projection, Transform, primitives};

const W: u32 = 96;
const H: u32 = 64;

/// Two unlit axis-aligned cubes (their world boxes are their geometry), one in front of
/// the other, under a camera looking down at them from the side.
fn scene() -> (World, Camera, Vec<(Aabb, [u8; 3])>) {
    let mut world = World::new();
    world.insert_resource(Meshes::default());
    let camera = Camera {
        projection: Projection::Perspective {
            fov_y_degrees: 50.0,
            near: 0.1,
            far: 50.0,
        },
        position: Vec3::new(1.6, 1.3, 2.6),
        target: Vec3::new(0.0, 0.0, -0.5),
        ..Camera::default()
    };
    world.spawn(camera);
    let cube = world
        .resource_mut::<Meshes>()
        .add(primitives::cube(1.0).unwrap());
    let mut boxes = Vec::new();
    for (at, colour) in [
        (Vec3::new(0.0, 0.0, 0.0), [255u8, 64, 0]),
        (Vec3::new(-0.8, 0.3, -2.0), [0, 128, 255]),
    ] {
        let c = Vec3::from(colour.map(|v| v as f32 / 255.0));
        world.spawn((
            cube,
            Material {
                diffuse: c,
                unlit: true,
                ..Material::default()
            },
            Transform::from_translation(at),
        ));
        boxes.push((
            Aabb {
                min: at - Vec3::splat(0.5),
                max: at + Vec3::splat(0.5),
            },
            colour,
        ));
    }
    (world, camera, boxes)
}

#[test]
fn a_ray_through_a_pixel_centre_hits_what_the_renderers_draw_there() {
    let (world, camera, boxes) = scene();
    let reference = lucent_reference::render(&world, W, H).unwrap();
    let edges = reference.edge_mask();
    // What the ray says each pixel shows: the nearest box it enters, or nothing.
    let mut expected = Vec::new();
    for y in 0..H {
        for x in 0..W {
            let i = (y * W + x) as usize;
            if edges[i] {
                continue;
            }
            let ray = camera
                .ray_from_screen(Vec2::new(x as f32 + 0.5, y as f32 + 0.5), (W, H))
                .unwrap();
            let hit = boxes
                .iter()
                .filter_map(|(b, colour)| b.ray_distance(&ray).map(|t| (t, *colour)))
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .map(|(_, colour)| colour)
                .unwrap_or([0, 0, 0]);
            expected.push((x, y, hit));
        }
    }
    let hits = expected.iter().filter(|e| e.2 != [0, 0, 0]).count();
    assert!(hits > 400 && hits < expected.len() - 400, "{hits} hits");
    for &(x, y, want) in &expected {
        assert_eq!(rgb(&reference.rgba, x, y), want, "reference at ({x}, {y})");
    }
    for backend in backends() {
        let mut w = scene().0;
        let image = render(backend, &mut w, W, H);
        for &(x, y, want) in &expected {
            assert_eq!(rgb(&image, x, y), want, "{} at ({x}, {y})", backend.name());
        }
    }
}

#[test]
fn hidden_entities_vanish_with_their_inheriting_children_and_return_uploading_nothing_meanwhile() {
    use crate::support::accuracy::check_image;
    use crate::support::gpu;
    use lucent_render::Renderer;
    use lucent_scene::{ChildOf, Visibility};
    for backend in backends() {
        let (mut world, _, _) = scene();
        let cubes: Vec<bevy_ecs::entity::Entity> = world
            .query_filtered::<bevy_ecs::entity::Entity, bevy_ecs::query::With<Material>>()
            .iter(&world)
            .collect();
        // A child of the first cube (inherits) and one that is Visible whatever its
        // parent says.
        let cube_mesh = *world.get::<lucent_scene::MeshHandle>(cubes[0]).unwrap();
        let child = world
            .spawn((
                cube_mesh,
                Material::default(),
                Transform::from_translation(Vec3::new(0.0, 1.2, 0.0)).with_scale(Vec3::splat(0.4)),
                ChildOf(cubes[0]),
            ))
            .id();
        let shown = world
            .spawn((
                cube_mesh,
                Material::default(),
                Transform::from_translation(Vec3::new(0.9, 0.0, 0.3)).with_scale(Vec3::splat(0.3)),
                ChildOf(cubes[0]),
                Visibility::Visible,
            ))
            .id();
        let mut renderer = crate::support::strict(gpu(backend));
        let adapter = renderer.gpu().adapter.name.clone();
        let all = renderer.render(&mut world, W, H).unwrap();
        let expected = lucent_reference::render(&world, W, H).unwrap();
        check_image(
            &format!("visibility-all-{}", backend.name()),
            &adapter,
            &expected,
            &expected.edge_mask(),
            &all,
        );
        world.entity_mut(cubes[0]).insert(Visibility::Hidden);
        let hidden = renderer.render(&mut world, W, H).unwrap();
        let expected_hidden = lucent_reference::render(&world, W, H).unwrap();
        assert!(
            !lucent_scene::is_visible(&world, child) && lucent_scene::is_visible(&world, shown)
        );
        check_image(
            &format!("visibility-hidden-{}", backend.name()),
            &adapter,
            &expected_hidden,
            &expected_hidden.edge_mask(),
            &hidden,
        );
        assert_ne!(all, hidden, "hiding changed nothing");
        let stats = Renderer::stats(&world);
        assert_eq!(
            stats.instances, 2,
            "the other cube and the Visible child: {stats:?}"
        );
        // While hidden, moving and recolouring the hidden child uploads nothing (a
        // visible entity changed so would upload its instance; moving the hidden parent
        // would move its Visible child, which rightly uploads).
        world.get_mut::<Transform>(child).unwrap().translation.x += 0.25;
        world.get_mut::<Material>(child).unwrap().diffuse = Vec3::new(0.1, 0.9, 0.1);
        renderer.render(&mut world, W, H).unwrap();
        let stats = Renderer::stats(&world);
        assert_eq!(stats.bytes_uploaded, 0, "{stats:?}");
        // Shown again, put back and recoloured back: the first image returns.
        world.get_mut::<Transform>(child).unwrap().translation.x -= 0.25;
        world.get_mut::<Material>(child).unwrap().diffuse = Material::default().diffuse;
        world.entity_mut(cubes[0]).insert(Visibility::Inherited);
        let back = renderer.render(&mut world, W, H).unwrap();
        assert_eq!(back, all, "{}", backend.name());
    }
}

#[test]
fn an_entity_with_only_a_mesh_is_drawn_with_the_default_transform_and_material() {
    use crate::support::accuracy::check_against_reference;
    let make = || {
        let mut world = World::new();
        world.insert_resource(Meshes::default());
        world.insert_resource(lucent_scene::Ambient(Vec3::splat(1.0)));
        world.spawn(Camera {
            position: Vec3::new(1.5, 1.2, 3.0),
            ..Camera::default()
        });
        let cube = world
            .resource_mut::<Meshes>()
            .add(primitives::cube(1.0).unwrap());
        world.spawn(cube);
        world
    };
    let mut world = make();
    let (transform, material) = world
        .query::<(&Transform, &Material)>()
        .single(&world)
        .expect("the required components");
    assert_eq!(
        (*transform, *material),
        (Transform::IDENTITY, Material::default())
    );
    // Ambient only: ρ_a · I_a = 0.2 where the cube is, black around it.
    let image = lucent_reference::render(&world, W, H).unwrap();
    assert_eq!(rgb(&image.rgba, W / 2, H / 2), [51, 51, 51]);
    check_against_reference("mesh-only-entity", make, W, H);
}

#[test]
fn churn_without_a_camera_move_culls_and_draws_as_a_fresh_renderer_does() {
    // Culling re-tests only what changed while the camera keeps still: after spawning,
    // despawning and moving cubes into and out of the view, frame after frame, the
    // image and the visible and culled counts equal those of a new renderer drawing a
    // new world brought to the same state without frames in between.
    use lucent_render::Renderer;
    type Step = fn(&mut World, [bevy_ecs::entity::Entity; 2]);
    fn spawn(world: &mut World, x: f32, blended: bool) -> bevy_ecs::entity::Entity {
        let cube = lucent_scene::MeshHandle(world.resource::<Meshes>().len() as u32 - 1);
        let material = Material::default();
        let material = if blended {
            material.blended(0.5)
        } else {
            material
        };
        world
            .spawn((
                cube,
                material,
                Transform::from_translation(Vec3::new(x, 0.8, 0.5)),
            ))
            .id()
    }
    // Two cubes of their own: in view (x near 0) and out of it (x = 40).
    let start = || {
        let (mut world, _, _) = scene();
        world
            .resource_mut::<Meshes>()
            .add(primitives::cube(0.3).unwrap());
        let inside = spawn(&mut world, -0.6, false);
        let outside = spawn(&mut world, 40.0, true);
        (world, [inside, outside])
    };
    let steps: [Step; 3] = [
        |w, [inside, outside]| {
            // Into the view, out of it, and a new blended cube.
            w.get_mut::<Transform>(outside).unwrap().translation.x = 0.6;
            w.get_mut::<Transform>(inside).unwrap().translation.x = -40.0;
            spawn(w, 0.0, true);
        },
        |w, [_, outside]| {
            w.despawn(outside);
            spawn(w, 0.3, false);
            spawn(w, 50.0, false);
        },
        |w, [inside, _]| {
            w.get_mut::<Transform>(inside).unwrap().translation.x = -0.2;
        },
    ];
    for backend in backends() {
        let (mut world, cubes) = start();
        let mut renderer = crate::support::strict(crate::support::gpu(backend));
        renderer.render(&mut world, W, H).unwrap();
        for (i, step) in steps.iter().enumerate() {
            step(&mut world, cubes);
            let churned = renderer.render(&mut world, W, H).unwrap();
            let stats = Renderer::stats(&world);
            let (mut fresh_world, fresh_cubes) = start();
            for earlier in &steps[..=i] {
                earlier(&mut fresh_world, fresh_cubes);
            }
            let fresh = crate::support::strict(crate::support::gpu(backend))
                .render(&mut fresh_world, W, H)
                .unwrap();
            let fresh_stats = Renderer::stats(&fresh_world);
            assert_eq!(fresh_stats.frame, 0, "a first frame");
            let differing = churned
                .pixels()
                .zip(fresh.pixels())
                .filter(|(a, b)| a != b)
                .count();
            assert_eq!(
                differing,
                0,
                "step {i} on {}: pixels differ",
                backend.name()
            );
            assert_eq!(
                (stats.entities_visible, stats.entities_culled),
                (fresh_stats.entities_visible, fresh_stats.entities_culled),
                "step {i}"
            );
            assert!(stats.entities_culled > 0, "step {i}: {stats:?}");
            // The still camera's frames tested only what changed; the new renderer all.
            assert!(
                stats.cull_tests > 0 && stats.cull_tests <= 3,
                "step {i}: {}",
                stats.cull_tests
            );
            assert_eq!(
                fresh_stats.cull_tests,
                fresh_stats.entities_visible + fresh_stats.entities_culled
            );
        }
    }
}

#[test]
fn a_gltf_level_loaded_and_unloaded_a_hundred_times_leaves_the_stores_and_gpu_flat() {
    // Each round imports BoxTextured afresh (a new model: its mesh and texture are added
    // again), spawns it, draws a frame, despawns it and removes the unused assets.
    use lucent_scene::{Meshes, Textures};
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/gltf-samples/BoxTextured.gltf");
    for backend in backends() {
        let mut world = World::new();
        world.spawn(Camera {
            position: Vec3::new(1.5, 1.5, 3.0),
            ..Camera::default()
        });
        let mut renderer = crate::support::strict(crate::support::gpu(backend));
        let mut after = Vec::new();
        for _ in 0..100 {
            let model =
                lucent::gltf::Model::load(&path, &lucent::gltf::ImportOptions::default()).unwrap();
            let level = model.spawn(&mut world, None).root;
            renderer.render(&mut world, 32, 32).unwrap();
            let loaded = lucent_render::Renderer::asset_memory(&world);
            assert_eq!((loaded.meshes, loaded.textures), (1, 1), "{loaded:?}");
            world.entity_mut(level).despawn();
            let removed = lucent_scene::remove_unused_assets(&mut world);
            assert_eq!((removed.meshes, removed.textures), (1, 1));
            renderer.render(&mut world, 32, 32).unwrap();
            after.push((
                world.resource::<Meshes>().len(),
                world.resource::<Textures>().len(),
                world.iter_entities().count(),
                lucent_render::Renderer::asset_memory(&world),
            ));
        }
        // Unloaded, nothing of the level is left: not in the stores, not on the GPU.
        assert!(after.iter().all(|a| *a == after[0]), "{:?}", after.last());
        assert_eq!(after[0].3, lucent_render::AssetMemory::default());
        assert_eq!((after[0].0, after[0].1), (0, 0));
    }
}
