//! Lights and cameras placed by their entity's transform (SPEC §6): parented to a moving
//! entity, they light and see the scene as the same lights and camera placed by hand,
//! on the GPU (frame after frame, as the carrier moves) and in the reference.

use crate::support::accuracy::check_image;
use crate::support::{backends, gpu};
use bevy_ecs::entity::Entity;
use bevy_ecs::world::World;
use glam::{Quat, Vec3};
use lucent_scene::{
    Ambient, Camera, ChildOf, Material, Meshes, PointLight, Shading, SpotLight, Transform,
    Visibility, primitives,
};

const W: u32 = 128;
const H: u32 = 96;

/// A floor and a sphere in Phong, lit a little by ambient: what the lights fall on.
fn stage() -> World {
    let mut world = World::new();
    let mut meshes = Meshes::default();
    let floor = meshes.add(primitives::plane(6.0).unwrap());
    let ball = meshes.add(primitives::sphere(0.6, 32, 16).unwrap());
    world.insert_resource(meshes);
    world.insert_resource(Ambient(Vec3::splat(0.1)));
    let material = Material::colored(Vec3::new(0.7, 0.6, 0.5), Shading::Phong)
        .with_specular(Vec3::splat(0.3), 16.0);
    world.spawn((floor, material));
    world.spawn((
        ball,
        material,
        Transform::from_translation(Vec3::new(-0.4, 0.6, 0.0)),
    ));
    world
}

/// The hand-placed camera every test but the camera's own looks through.
fn camera() -> Camera {
    Camera {
        position: Vec3::new(0.0, 3.0, 5.0),
        target: Vec3::new(0.0, 0.3, 0.0),
        ..Camera::default()
    }
}

/// The carrier's placement at `x`: at (x, 2, 0.5), turned −90° about X so that its
/// local −Z points down (R_x(θ)·(0, 0, −1) = (0, sin θ, −cos θ) = (0, −1, 0)).
fn carrier_at(x: f32) -> Transform {
    Transform::from_translation(Vec3::new(x, 2.0, 0.5))
        .with_rotation(Quat::from_rotation_x(-std::f32::consts::FRAC_PI_2))
}

fn spot_light() -> SpotLight {
    SpotLight::along_local_z(Vec3::new(0.9, 0.8, 0.6), 35.0)
}

/// The stage with a carrier at `x` holding a point light 0.5 along its local +Z (which
/// the turn maps to world +Y: R_x(−90°)·(0, 0, 0.5) = (0, 0.5, 0)) and a spot light
/// along its local −Z; returns the world and the carrier.
fn parented(x: f32) -> (World, Entity) {
    let mut world = stage();
    world.spawn(camera());
    let carrier = world.spawn(carrier_at(x)).id();
    world.spawn((
        PointLight::new(Vec3::new(0.0, 0.0, 0.5), Vec3::splat(0.5)),
        ChildOf(carrier),
    ));
    world.spawn((spot_light(), ChildOf(carrier)));
    (world, carrier)
}

/// The same lights written in world space by hand: the point light at (x, 2.5, 0.5),
/// the spot at (x, 2, 0.5) shining straight down.
fn by_hand(x: f32) -> World {
    let mut world = stage();
    world.spawn(camera());
    world.spawn(PointLight::new(Vec3::new(x, 2.5, 0.5), Vec3::splat(0.5)));
    world.spawn(SpotLight {
        position: Vec3::new(x, 2.0, 0.5),
        direction: Vec3::NEG_Y,
        ..spot_light()
    });
    world
}

#[test]
fn lights_parented_to_a_moving_entity_light_the_scene_as_the_same_lights_placed_by_hand() {
    for backend in backends() {
        let (mut world, carrier) = parented(-0.8);
        let mut renderer = crate::support::strict(gpu(backend));
        let adapter = renderer.gpu().adapter.name.clone();
        let mut previous = None;
        for (frame, x) in [-0.8f32, 0.9].into_iter().enumerate() {
            world.entity_mut(carrier).insert(carrier_at(x));
            let actual = renderer.render(&mut world, W, H).unwrap();
            assert_ne!(previous.as_ref(), Some(&actual), "the lights did not move");
            previous = Some(actual.clone());
            let expected = lucent_reference::render(&by_hand(x), W, H).unwrap();
            check_image(
                &format!("parented-lights-{frame}-{}", backend.name()),
                &adapter,
                &expected,
                &expected.edge_mask(),
                &actual,
            );
            // The reference places them as by hand too (to rounding in the 8-bit image).
            let reference = lucent_reference::render(&world, W, H).unwrap();
            let most = reference
                .rgba
                .as_raw()
                .iter()
                .zip(expected.rgba.as_raw())
                .map(|(a, b)| a.abs_diff(*b))
                .max();
            assert!(most <= Some(1), "frame {frame}: {most:?}");
        }
        // Hiding the carrier switches its lights off (they inherit its visibility).
        world.entity_mut(carrier).insert(Visibility::Hidden);
        let dark = renderer.render(&mut world, W, H).unwrap();
        let mut unlit = stage();
        unlit.spawn(camera());
        let expected = lucent_reference::render(&unlit, W, H).unwrap();
        check_image(
            &format!("parented-lights-hidden-{}", backend.name()),
            &adapter,
            &expected,
            &expected.edge_mask(),
            &dark,
        );
    }
}

#[test]
fn a_camera_parented_to_a_moving_entity_sees_what_the_same_camera_placed_by_hand_sees() {
    let lit = |world: &mut World| {
        world.spawn(PointLight::new(Vec3::new(2.0, 4.0, 3.0), Vec3::ONE));
    };
    // The rig at (x, 1.5, 4), turned 20° about Y (towards −X); its camera sits 1 above
    // it, looking along the rig's −Z and a little down. By hand: the eye at
    // (x, 2.5, 4), looking along R_y(20°)·(0, −0.3, −1) = (−sin 20°, −0.3, −cos 20°).
    let turn = 20f32.to_radians();
    let rig_at = |x: f32| {
        Transform::from_translation(Vec3::new(x, 1.5, 4.0))
            .with_rotation(Quat::from_rotation_y(turn))
    };
    let local = Camera {
        position: Vec3::new(0.0, 1.0, 0.0),
        target: Vec3::new(0.0, 0.7, -1.0),
        ..Camera::at_entity()
    };
    let hand = |x: f32| {
        let eye = Vec3::new(x, 2.5, 4.0);
        let mut world = stage();
        lit(&mut world);
        world.spawn(Camera {
            position: eye,
            target: eye + Vec3::new(-turn.sin(), -0.3, -turn.cos()),
            ..local
        });
        world
    };
    for backend in backends() {
        let mut world = stage();
        lit(&mut world);
        let rig = world.spawn(rig_at(0.0)).id();
        world.spawn((local, ChildOf(rig)));
        let mut renderer = crate::support::strict(gpu(backend));
        let adapter = renderer.gpu().adapter.name.clone();
        let mut previous = None;
        for (frame, x) in [0.0f32, 1.2].into_iter().enumerate() {
            world.entity_mut(rig).insert(rig_at(x));
            let actual = renderer.render(&mut world, W, H).unwrap();
            assert_ne!(previous.as_ref(), Some(&actual), "the camera did not move");
            previous = Some(actual.clone());
            let expected = lucent_reference::render(&hand(x), W, H).unwrap();
            check_image(
                &format!("parented-camera-{frame}-{}", backend.name()),
                &adapter,
                &expected,
                &expected.edge_mask(),
                &actual,
            );
        }
    }
}

#[test]
fn world_camera_composes_the_chain_and_a_singular_camera_transform_is_an_error() {
    let mut world = stage();
    let rig = world
        .spawn(Transform::from_translation(Vec3::new(1.0, 2.0, 3.0)))
        .id();
    let camera = world.spawn((Camera::at_entity(), ChildOf(rig))).id();
    let placed = lucent_scene::world_camera(&world, camera).unwrap();
    assert_eq!(
        (placed.position, placed.target, placed.up),
        (Vec3::new(1.0, 2.0, 3.0), Vec3::new(1.0, 2.0, 2.0), Vec3::Y)
    );
    // A zero-scale rig collapses the camera: both renderers refuse it with one reason.
    world
        .entity_mut(rig)
        .insert(Transform::IDENTITY.with_scale(Vec3::new(1.0, 0.0, 1.0)));
    let reference = lucent_reference::render(&world, 8, 8)
        .unwrap_err()
        .to_string();
    assert!(
        reference.contains(lucent_scene::BAD_CAMERA_TRANSFORM),
        "{reference}"
    );
    for backend in backends() {
        let error = crate::support::strict(gpu(backend))
            .render(&mut world, 8, 8)
            .unwrap_err()
            .to_string();
        assert!(
            error.contains(lucent_scene::BAD_CAMERA_TRANSFORM),
            "{error}"
        );
    }
}
