//! Forgiving frames: an entity that cannot be drawn is left out, named (by its `Name`)
//! in `FrameStats::skipped`, and the rest of the frame is drawn as the reference draws
//! the world without it; strict mode fails the frame as before; a fixed entity returns.

use crate::support::accuracy::check_image;
use crate::support::{backends, gpu};
use bevy_ecs::name::Name;
use bevy_ecs::world::World;
use glam::Vec3;
use lucent_render::{RenderError, Renderer};
use lucent_scene::{
    Ambient, Camera, Material, MeshHandle, Meshes, PointLight, Shading, Transform, primitives,
};

const W: u32 = 96;
const H: u32 = 72;

/// Two good cubes under a good light; with `bad`, also a NaN-placed cube `ball`, a cube
/// with a negative shininess `bad paint`, an unnamed cube of an unknown mesh and a light
/// `lamp` with a NaN intensity.
fn scene(bad: bool) -> World {
    let mut world = World::new();
    let mut meshes = Meshes::default();
    let cube = meshes.add(primitives::cube(0.8).unwrap());
    world.insert_resource(meshes);
    world.insert_resource(Ambient(Vec3::splat(0.15)));
    world.spawn(Camera {
        position: Vec3::new(0.0, 1.5, 4.0),
        ..Camera::default()
    });
    world.spawn(PointLight::new(Vec3::new(2.0, 3.0, 3.0), Vec3::ONE));
    let material = Material::colored(Vec3::new(0.8, 0.5, 0.3), Shading::Phong);
    for x in [-0.7, 0.7] {
        world.spawn((
            cube,
            material,
            Transform::from_translation(Vec3::new(x, 0.0, 0.0)),
        ));
    }
    if bad {
        world.spawn((
            cube,
            material,
            Transform::from_translation(Vec3::new(0.0, f32::NAN, 0.0)),
            Name::new("ball"),
        ));
        world.spawn((
            cube,
            Material {
                shininess: -1.0,
                ..material
            },
            Name::new("bad paint"),
        ));
        world.spawn((MeshHandle(99), material));
        world.spawn((
            PointLight::new(Vec3::Y, Vec3::splat(f32::NAN)),
            Name::new("lamp"),
        ));
    }
    world
}

#[test]
fn bad_entities_are_left_out_and_named_and_the_rest_is_drawn() {
    let expected = lucent_reference::render(&scene(false), W, H).unwrap();
    for backend in backends() {
        let mut world = scene(true);
        let mut renderer = Renderer::new(gpu(backend));
        let adapter = renderer.gpu().adapter.name.clone();
        for frame in 0..2 {
            // Gameplay code writes the NaN again every frame: the ball is both changed
            // and still waiting from the last frame, and is listed once.
            for (mut t, name) in world
                .query::<(&mut Transform, &Name)>()
                .iter_mut(&mut world)
            {
                if name.as_str() == "ball" {
                    t.translation.y = f32::NAN;
                }
            }
            let image = renderer.render(&mut world, W, H).unwrap();
            check_image(
                &format!("forgiving-{frame}-{}", backend.name()),
                &adapter,
                &expected,
                &expected.edge_mask(),
                &image,
            );
            // Listed every frame while broken, each by name when it has one.
            let skipped = Renderer::stats(&world).skipped;
            let names: Vec<&str> = skipped.iter().map(|s| s.entity.as_str()).collect();
            assert_eq!(skipped.len(), 4, "{skipped:?}");
            for (needle, why) in [
                ("`ball`", "finite"),
                ("`bad paint`", "shininess"),
                ("`lamp`", "intensity"),
            ] {
                let entry = skipped
                    .iter()
                    .find(|s| s.entity.starts_with(needle))
                    .unwrap_or_else(|| panic!("{needle} missing in {names:?}"));
                assert!(entry.reason.contains(why), "{entry:?}");
            }
            assert!(
                skipped.iter().any(|s| s.reason.contains("mesh 99")),
                "{skipped:?}"
            );
        }
        // Fixed, the ball is drawn again and no longer listed.
        let ball = world
            .query::<(bevy_ecs::entity::Entity, &Name)>()
            .iter(&world)
            .find(|(_, n)| n.as_str() == "ball")
            .map(|(e, _)| e)
            .unwrap();
        world.get_mut::<Transform>(ball).unwrap().translation = Vec3::new(0.0, 1.0, -0.5);
        let image = renderer.render(&mut world, W, H).unwrap();
        let skipped = Renderer::stats(&world).skipped;
        assert_eq!(skipped.len(), 3, "{skipped:?}");
        assert!(!skipped.iter().any(|s| s.entity.contains("ball")));
        let mut fixed = scene(false);
        let cube = *fixed.query::<&MeshHandle>().iter(&fixed).next().unwrap();
        let material = *fixed.query::<&Material>().iter(&fixed).next().unwrap();
        fixed.spawn((
            cube,
            material,
            Transform::from_translation(Vec3::new(0.0, 1.0, -0.5)),
        ));
        let expected_fixed = lucent_reference::render(&fixed, W, H).unwrap();
        check_image(
            &format!("forgiving-fixed-{}", backend.name()),
            &adapter,
            &expected_fixed,
            &expected_fixed.edge_mask(),
            &image,
        );
    }
}

#[test]
fn strict_mode_fails_the_frame_naming_the_entity_and_the_reference_names_it_too() {
    let mut world = scene(false);
    let cube = *world.query::<&MeshHandle>().iter(&world).next().unwrap();
    world.spawn((
        cube,
        Transform::from_translation(Vec3::new(0.0, f32::INFINITY, 0.0)),
        Name::new("ball"),
    ));
    for backend in backends() {
        match crate::support::strict(gpu(backend)).render(&mut world, W, H) {
            Err(RenderError::InvalidComponent { entity, reason }) => {
                assert!(entity.starts_with("`ball` ("), "{entity}");
                assert!(reason.contains("finite"), "{reason}");
            }
            other => panic!("{}: expected an error, got {other:?}", backend.name()),
        }
    }
    // The reference is always strict, and names the entity the same way.
    let error = lucent_reference::render(&world, W, H)
        .unwrap_err()
        .to_string();
    assert!(error.contains("`ball` ("), "{error}");
}

#[test]
fn a_mesh_removed_from_under_a_drawn_entity_and_a_broken_camera_do_not_end_the_frame() {
    for backend in backends() {
        let mut world = scene(false);
        let mut renderer = Renderer::new(gpu(backend));
        let first = renderer.render(&mut world, W, H).unwrap();
        // The camera's transform breaks (a NaN from gameplay code): the frame is drawn
        // from the last good view, and the camera is reported.
        let camera = world
            .query_filtered::<bevy_ecs::entity::Entity, bevy_ecs::query::With<Camera>>()
            .single(&world)
            .unwrap();
        world.entity_mut(camera).insert(Name::new("eye"));
        world.get_mut::<Transform>(camera).unwrap().translation.x = f32::NAN;
        let held = renderer.render(&mut world, W, H).unwrap();
        assert_eq!(held, first, "{}", backend.name());
        let skipped = Renderer::stats(&world).skipped;
        assert!(skipped[0].entity.starts_with("`eye`"), "{skipped:?}");
        // Strict mode refuses the broken camera instead.
        let error = crate::support::strict(gpu(backend))
            .render(&mut world, W, H)
            .unwrap_err();
        assert!(matches!(error, RenderError::BadCamera { .. }), "{error}");
        world.get_mut::<Transform>(camera).unwrap().translation.x = 0.0;
        // The cubes' mesh is removed from the store without the checked removal: the
        // entities drawing it are left out (named), the frame goes on without them.
        let cube = *world.query::<&MeshHandle>().iter(&world).next().unwrap();
        world.resource_mut::<Meshes>().remove(cube).unwrap();
        renderer.render(&mut world, W, H).unwrap();
        let skipped = Renderer::stats(&world).skipped;
        assert_eq!(skipped.len(), 2, "{skipped:?}");
        assert!(
            skipped
                .iter()
                .all(|s| s.reason.contains("not in the mesh store"))
        );
        let empty = {
            let mut w = scene(false);
            let cubes: Vec<_> = w
                .query_filtered::<bevy_ecs::entity::Entity, bevy_ecs::query::With<MeshHandle>>()
                .iter(&w)
                .collect();
            for e in cubes {
                w.despawn(e);
            }
            lucent_reference::render(&w, W, H).unwrap()
        };
        let image = renderer.read_image(&mut world).unwrap();
        assert_eq!(image, empty.rgba, "{}", backend.name());
    }
}

#[test]
fn a_light_under_a_collapsed_parent_is_refused_alike_by_both_renderers() {
    let mut world = scene(false);
    let parent = world
        .spawn(Transform::IDENTITY.with_scale(Vec3::new(1.0, 0.0, 1.0)))
        .id();
    world.spawn((
        PointLight::new(Vec3::Y, Vec3::ONE),
        bevy_ecs::hierarchy::ChildOf(parent),
        Name::new("lamp"),
    ));
    let reference = lucent_reference::render(&world, W, H)
        .unwrap_err()
        .to_string();
    assert!(reference.contains("`lamp`"), "{reference}");
    for backend in backends() {
        match crate::support::strict(gpu(backend)).render(&mut world, W, H) {
            Err(RenderError::InvalidComponent { entity, .. }) => {
                assert!(entity.starts_with("`lamp`"), "{entity}")
            }
            other => panic!("{}: {other:?}", backend.name()),
        }
    }
}
