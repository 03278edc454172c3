//! glTF's lights in both renderers (SPEC §6): the range window and the smooth spot cone,
//! against the reference and by hand, and the infinite perspective far plane.

use crate::assets::{add_quad, assert_pixel, ortho_world, unlit};
use crate::support::accuracy::check_against_reference;
use crate::support::to_u8;
use bevy_ecs::world::World;
use glam::Vec3;
use lucent_scene::{
    Ambient, Attenuation, Camera, Material, Meshes, PointLight, Projection, Shading, SpotLight,
    Transform, primitives,
};

#[test]
fn gltf_falloff_and_smooth_cones_match_the_reference() {
    check_against_reference(
        "gltf-lights",
        || {
            let mut w = World::new();
            let mut meshes = Meshes::default();
            let plane = meshes.add(primitives::grid(8.0, 16).unwrap());
            w.insert_resource(meshes);
            w.insert_resource(Ambient(Vec3::splat(0.02)));
            w.spawn(Camera {
                position: Vec3::new(0.0, 6.0, 6.0),
                // Infinite far plane (glTF's default for perspective cameras).
                projection: Projection::Perspective {
                    fov_y_degrees: 50.0,
                    near: 0.1,
                    far: f32::INFINITY,
                },
                ..Camera::default()
            });
            let mut point = PointLight::new(Vec3::new(-2.0, 1.0, 0.0), Vec3::splat(3.0));
            point.attenuation = Attenuation::inverse_square(Some(3.0));
            w.spawn(point);
            w.spawn(SpotLight {
                shadows: None,
                position: Vec3::new(2.0, 2.0, 0.0),
                direction: Vec3::NEG_Y,
                cutoff_degrees: 40.0,
                exponent: 0.0,
                intensity: Vec3::splat(4.0),
                attenuation: Attenuation::inverse_square(None),
                inner_cutoff_degrees: Some(20.0),
            });
            w.spawn((
                plane,
                Material::colored(Vec3::splat(0.8), Shading::Phong),
                Transform::IDENTITY,
            ));
            w
        },
        160,
        120,
    );
}

#[test]
fn gltf_falloff_and_cone_by_hand_and_an_infinite_far_plane_draws_far_away() {
    // A quad at z = 0 facing +Z (ρ_d = 0.8, no ambient), orthographic, 4 units over 64
    // pixels. Point light 1 unit above the centre, I_s = 0.5, range 2: at the centre
    // d = 1, ŝ·m̂ = 1, window (1 − (1/2)⁴)² = (15/16)², so I = 0.8 · 0.5 · (15/16)².
    let quad_under = |light: Box<dyn Fn(&mut World) + Send + Sync>| {
        move || {
            let mut w = ortho_world(4.0);
            let quad = add_quad(&mut w, 4.0, 4.0);
            light(&mut w);
            w.spawn((
                quad,
                Material::colored(Vec3::splat(0.8), Shading::Phong),
                Transform::IDENTITY,
            ));
            w
        }
    };
    let point = quad_under(Box::new(|w: &mut World| {
        let mut light = PointLight::new(Vec3::Z, Vec3::splat(0.5));
        light.attenuation = Attenuation::inverse_square(Some(2.0));
        w.spawn(light);
    }));
    // Pixel (32, 32)'s centre is 1/32 unit off the axis: d² = 1 + 2/32², cos = 1/d.
    let d2 = 1.0 + 2.0 / 1024.0f64;
    let at_pixel = 0.8 * 0.5 * (1.0 - (d2 / 4.0).powi(2)).powi(2) / d2 / d2.sqrt();
    assert_pixel(
        point,
        64,
        32,
        32,
        to_u8([at_pixel; 3]),
        1,
        "windowed point light",
    );
    // Spot 1 unit above, straight down, outer 60°, inner 0°: at the pixel whose centre
    // is x = 1 (θ = 45°): t = (cos 45° − ½)/(1 − ½) = 0.41421, spot = t², att = 1/d² = ½,
    // ŝ·m̂ = cos 45°: I = 0.8 · 1 · ½ · t² · cos 45°. Pixel 48's centre is x = 1.03125.
    let spot = quad_under(Box::new(|w: &mut World| {
        w.spawn(SpotLight {
            shadows: None,
            position: Vec3::Z,
            direction: Vec3::NEG_Z,
            cutoff_degrees: 60.0,
            exponent: 0.0,
            intensity: Vec3::ONE,
            attenuation: Attenuation::inverse_square(None),
            inner_cutoff_degrees: Some(0.0),
        });
    }));
    let (x, y) = (1.03125f64, 0.03125f64);
    let d2 = x * x + y * y + 1.0;
    let cos = 1.0 / d2.sqrt();
    let t = ((cos - 0.5) / 0.5).clamp(0.0, 1.0);
    let lit = 0.8 * t * t / d2 * cos;
    assert_pixel(spot, 64, 48, 31, to_u8([lit; 3]), 1, "smooth spot cone");
    // A perspective camera with an infinite far plane draws a quad 10⁶ units away.
    let far = || {
        let mut w = World::new();
        w.insert_resource(Meshes::default());
        w.spawn(Camera {
            projection: Projection::Perspective {
                fov_y_degrees: 60.0,
                near: 0.1,
                far: f32::INFINITY,
            },
            ..Camera::default()
        });
        let quad = add_quad(&mut w, 2e6, 2e6);
        w.spawn((
            quad,
            unlit(Vec3::new(0.2, 0.4, 0.6)),
            Transform::from_translation(Vec3::new(0.0, 0.0, -1e6)),
        ));
        w
    };
    assert_pixel(far, 16, 8, 8, to_u8([0.2, 0.4, 0.6]), 0, "quad at 10⁶");
}
