//! The lecture's rotating flat-shaded cube: each face lit once (at its first vertex)
//! and filled with that one colour, turning 40° a second about a tilted axis.

use bevy_ecs::prelude::*;
use lucent::app::{App, Time, Update};
use lucent::scene::glam::{Quat, Vec3};
use lucent::scene::{
    Ambient, Camera, ClearColor, Material, Meshes, PointLight, Shading, Transform, primitives,
};

/// Marks the cube.
#[derive(Component)]
pub struct Spinning;

/// Builds the scene and its systems into `app`.
pub fn build(app: &mut App) {
    let world = app.world_mut();
    let cube = world
        .resource_mut::<Meshes>()
        .add(primitives::cube(1.6).expect("a cube"));
    world.insert_resource(Ambient(Vec3::splat(0.15)));
    world.insert_resource(ClearColor(lucent::scene::glam::Vec4::new(
        0.05, 0.06, 0.1, 1.0,
    )));
    world.spawn((
        cube,
        Material::colored(Vec3::new(0.9, 0.45, 0.2), Shading::Flat),
        Transform::IDENTITY,
        Spinning,
    ));
    world.spawn(PointLight::new(Vec3::new(2.5, 3.0, 4.0), Vec3::ONE));
    world.spawn(Camera {
        position: Vec3::new(0.0, 1.2, 4.5),
        ..Camera::default()
    });
    app.add_systems(Update, spin);
}

fn spin(time: Res<Time>, mut cubes: Query<&mut Transform, With<Spinning>>) {
    let axis = Vec3::new(1.0, 1.0, 0.3).normalize();
    for mut t in &mut cubes {
        t.rotation = Quat::from_axis_angle(axis, (40.0f64.to_radians() * time.elapsed()) as f32);
    }
}
