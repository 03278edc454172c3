//! The same low-poly sphere in Gouraud (left) and Phong (right) shading under a light
//! that moves left and right: the Gouraud highlight jumps from vertex to vertex, the
//! Phong one slides.

use bevy_ecs::prelude::*;
use lucent::app::{App, Time, Update};
use lucent::scene::glam::Vec3;
use lucent::scene::{
    Ambient, Camera, Material, Meshes, PointLight, Shading, Transform, primitives,
};

/// Builds the scene and its systems into `app`.
pub fn build(app: &mut App) {
    let world = app.world_mut();
    let sphere = world
        .resource_mut::<Meshes>()
        .add(primitives::sphere(1.0, 12, 8).expect("a sphere"));
    world.insert_resource(Ambient(Vec3::splat(0.1)));
    for (x, shading) in [(-1.25, Shading::Gouraud), (1.25, Shading::Phong)] {
        world.spawn((
            sphere,
            Material::colored(Vec3::new(0.25, 0.45, 0.85), shading).with_specular(Vec3::ONE, 60.0),
            Transform::from_translation(Vec3::new(x, 0.0, 0.0)),
        ));
    }
    world.spawn(PointLight::new(Vec3::new(0.0, 1.5, 3.0), Vec3::ONE));
    world.spawn(Camera {
        position: Vec3::new(0.0, 0.0, 6.0),
        ..Camera::default()
    });
    app.add_systems(Update, sweep_light);
}

/// The light sweeps ±3 units along x, a full swing every 4 s.
fn sweep_light(time: Res<Time>, mut lights: Query<&mut PointLight>) {
    let x = 3.0 * (std::f64::consts::TAU * time.elapsed() / 4.0).sin() as f32;
    for mut light in &mut lights {
        light.position.x = x;
    }
}
