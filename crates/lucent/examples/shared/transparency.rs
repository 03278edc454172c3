//! Overlapping transparent panes and a glass sphere over a floor. T toggles between
//! the sorted order (SPEC §4) and the unsorted fudge, so the wrong order shows where
//! the panes overlap; P switches to depth peeling, W to weighted blending.

use bevy_ecs::prelude::*;
use lucent::app::{App, Input, Key, Update};
use lucent::scene::glam::{Quat, Vec3};
use lucent::scene::{
    Ambient, Camera, Material, Meshes, PointLight, Shading, Transform, TransparencyMode, primitives,
};

/// Builds the scene and its systems into `app`.
pub fn build(app: &mut App) {
    let world = app.world_mut();
    let (pane, sphere, floor) = {
        let mut meshes = world.resource_mut::<Meshes>();
        (
            meshes.add(primitives::quad(1.6, 1.6).expect("a quad")),
            meshes.add(primitives::sphere(0.6, 32, 16).expect("a sphere")),
            meshes.add(primitives::plane(8.0).expect("a plane")),
        )
    };
    world.insert_resource(Ambient(Vec3::splat(0.25)));
    world.spawn((
        floor,
        Material::colored(Vec3::new(0.6, 0.6, 0.55), Shading::Phong),
        Transform::from_translation(Vec3::new(0.0, -1.0, 0.0)),
    ));
    // Spawned front to back, so submission order is the wrong one.
    for (i, color) in [
        Vec3::new(0.9, 0.2, 0.2),
        Vec3::new(0.2, 0.8, 0.3),
        Vec3::new(0.2, 0.4, 0.95),
    ]
    .into_iter()
    .enumerate()
    {
        let i = i as f32;
        world.spawn((
            pane,
            Material {
                two_sided: true,
                ..Material::colored(color, Shading::Phong).blended(0.5)
            },
            Transform::from_translation(Vec3::new(-0.9 + 0.45 * i, 0.1 * i, 1.0 - 0.8 * i))
                .with_rotation(Quat::from_rotation_y(0.3)),
        ));
    }
    world.spawn((
        sphere,
        Material {
            two_sided: true,
            ..Material::colored(Vec3::new(0.8, 0.9, 1.0), Shading::Phong)
                .with_specular(Vec3::ONE, 80.0)
                .blended(0.3)
        },
        Transform::from_translation(Vec3::new(1.3, -0.2, 0.4)),
    ));
    world.spawn(PointLight::new(Vec3::new(2.0, 3.0, 4.0), Vec3::ONE));
    world.spawn(Camera {
        position: Vec3::new(0.3, 1.0, 5.0),
        target: Vec3::new(0.2, -0.1, 0.0),
        ..Camera::default()
    });
    app.add_systems(Update, switch_mode);
}

/// T: sorted ↔ unsorted; P: depth peeling (4 layers); W: weighted blending.
pub fn switch_mode(input: Res<Input>, mut cameras: Query<&mut Camera>) {
    for mut camera in &mut cameras {
        let next = if input.just_pressed(Key::T) {
            Some(match camera.transparency {
                TransparencyMode::SortedBackToFront => TransparencyMode::Unsorted,
                _ => TransparencyMode::SortedBackToFront,
            })
        } else if input.just_pressed(Key::P) {
            Some(TransparencyMode::DepthPeeling { layers: 4 })
        } else if input.just_pressed(Key::W) {
            Some(TransparencyMode::WeightedBlended)
        } else {
            None
        };
        if let Some(mode) = next {
            camera.transparency = mode;
        }
    }
}
