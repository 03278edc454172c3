//! Lights and materials beyond the basics: spot lights, attenuation, many lights,
//! two-sided lighting, Blinn-Phong, Cook-Torrance and unlit — each against the CPU
//! reference (SPEC §5) on every backend, plus pixels worked out by hand.

use crate::support::accuracy::{
    MAX_EDGE_SHARE, check_against_reference, check_against_reference_with, check_all_shadings,
};
use crate::support::{channel_distance, render_each, rgb, to_u8};
use bevy_ecs::world::World;
use glam::{DVec3, Vec3};
use lucent_scene::{
    Ambient, Camera, Material, Meshes, PointLight, Projection, SceneFile, Shading, Transform,
    primitives,
};

const W: u32 = 160;
const H: u32 = 120;

fn parse(text: &str) -> SceneFile {
    SceneFile::parse(text, "lights scene").unwrap_or_else(|e| panic!("{e}"))
}

/// A 4×4 quad facing the orthographic camera on +Z (4 units over 64 pixels), lit by
/// `light` only, with ρ_a = 0.1 under I_a = 1, ρ_d = 0.8 and no specular.
fn quad_under(light: &str) -> String {
    format!(
        r#"Scene(ambient: (1.0, 1.0, 1.0),
        camera: (projection: Orthographic(height: 4.0, near: 0.1, far: 20.0), position: (0.0, 0.0, 5.0)),
        lights: [{light}],
        entities: [(mesh: Quad(width: 4.0, height: 4.0),
            material: (ambient: (0.1, 0.1, 0.1), diffuse: (0.8, 0.8, 0.8), specular: (0.0, 0.0, 0.0)))])"#
    )
}

/// World point of pixel `(px, py)` of a 64×64 image of that quad.
fn quad_point(px: u32, py: u32) -> DVec3 {
    DVec3::new(
        -2.0 + (px as f64 + 0.5) / 16.0,
        2.0 - (py as f64 + 0.5) / 16.0,
        0.0,
    )
}

#[test]
fn spot_cutoff_inside_and_just_outside_by_hand() {
    // Spot at (0, 0, 2) shining down −Z, cutoff 30°, exponent 2. At (x, y, 0) the light
    // is d = √(r² + 4) away with −ŝ·axis = 2/d = ŝ·m̂; inside iff r ≤ 2·tan 30° = 1.1547.
    let scene = quad_under(
        "Spot(position: (0.0, 0.0, 2.0), direction: (0.0, 0.0, -1.0), cutoff_degrees: 30.0, exponent: 2.0, intensity: (1.0, 1.0, 1.0))",
    );
    let inside = quad_point(49, 31); // r = 1.0942
    let outside = quad_point(51, 31); // r = 1.2192
    let edge = 2.0 * 30f64.to_radians().tan();
    assert!(inside.length() < edge && outside.length() > edge);
    let cos = 2.0 / (inside.length_squared() + 4.0).sqrt();
    // I = I_a ρ_a + spot · I_s ρ_d (ŝ·m̂) = 0.1 + cos² · 0.8 · cos.
    let lit = to_u8([0.1 + cos.powi(2) * 0.8 * cos; 3]);
    let dark = to_u8([0.1; 3]);
    for shading in ["Phong", "Gouraud"] {
        let text = scene.replace(
            "specular: (0.0, 0.0, 0.0))",
            &format!("specular: (0.0, 0.0, 0.0), shading: {shading})"),
        );
        for (backend, image) in render_each(&text, 64, 64) {
            if shading == "Phong" {
                assert!(
                    channel_distance(rgb(&image, 49, 31), lit) <= 1,
                    "{backend}: inside {:?} vs {lit:?}",
                    rgb(&image, 49, 31)
                );
                assert!(
                    channel_distance(rgb(&image, 51, 31), dark) <= 1,
                    "{backend}: outside {:?}",
                    rgb(&image, 51, 31)
                );
            } else {
                // Gouraud only sees the quad's corners, all outside the cone.
                assert!(
                    channel_distance(rgb(&image, 32, 32), dark) <= 1,
                    "{backend}: Gouraud misses the cone"
                );
            }
        }
    }
    check_all_shadings(
        "spot-cone",
        &parse(&scene.replace(
            "Quad(width: 4.0, height: 4.0)",
            "Sphere(radius: 1.5, sectors: 48, stacks: 24)",
        )),
        W,
        H,
    );
    // The cone edge on a finely tessellated plane, seen in perspective.
    check_all_shadings(
        "spot-plane",
        &parse(
            r#"Scene(ambient: (0.05, 0.05, 0.05),
            camera: (projection: Perspective(fov_y_degrees: 50.0), position: (0.0, 4.0, 5.0)),
            lights: [Spot(position: (0.5, 2.0, 0.0), direction: (0.0, -1.0, -0.3), cutoff_degrees: 25.0, exponent: 8.0,
                          intensity: (1.0, 0.9, 0.7), attenuation: (1.0, 0.1, 0.02))],
            entities: [(mesh: Plane(size: 8.0),
                material: (diffuse: (0.8, 0.8, 0.8), specular: (0.4, 0.4, 0.4), shininess: 16.0))])"#,
        ),
        W,
        H,
    );
}

#[test]
fn attenuation_at_a_known_distance_by_hand_for_each_term() {
    // Point light 1.5 above the quad. At pixel (31, 31), centre (−1/32, 1/32, 0):
    // d = √(2/1024 + 2.25), ŝ·m̂ = 1.5/d, I = 0.1 + att · 0.8 · 1.5/d.
    let p = quad_point(31, 31);
    let d = (DVec3::new(0.0, 0.0, 1.5) - p).length();
    for (terms, att) in [
        ((2.0, 0.0, 0.0), 1.0 / 2.0),
        ((0.0, 0.5, 0.0), 1.0 / (0.5 * d)),
        ((0.0, 0.0, 0.25), 1.0 / (0.25 * d * d)),
    ] {
        let light = format!(
            "Point(position: (0.0, 0.0, 1.5), intensity: (1.0, 1.0, 1.0), attenuation: {terms:?})"
        );
        let want = to_u8([0.1 + att * 0.8 * 1.5 / d; 3]);
        for (backend, image) in render_each(&quad_under(&light), 64, 64) {
            let got = rgb(&image, 31, 31);
            assert!(
                channel_distance(got, want) <= 1,
                "{terms:?} on {backend}: {got:?} vs {want:?}"
            );
        }
        check_all_shadings(
            &format!("attenuation-{}-{}-{}", terms.0, terms.1, terms.2),
            &parse(&format!(
                r#"Scene(ambient: (0.05, 0.05, 0.05),
                camera: (projection: Perspective(fov_y_degrees: 45.0), position: (0.0, 1.0, 5.0)),
                lights: [Point(position: (0.5, 1.5, 1.5), intensity: (1.5, 1.5, 1.5), attenuation: {terms:?})],
                entities: [
                  (mesh: Sphere(radius: 1.0, sectors: 40, stacks: 20),
                   material: (diffuse: (0.7, 0.6, 0.5), specular: (0.5, 0.5, 0.5), shininess: 20.0)),
                  (mesh: Plane(size: 6.0), transform: (translation: (0.0, -1.0, 0.0))),
                ])"#
            )),
            W,
            H,
        );
    }
}

#[test]
fn sixty_four_point_lights_at_once() {
    let mut state = 7u64;
    let mut next = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 40) as f32 / (1u64 << 24) as f32
    };
    let lights: Vec<PointLight> = (0..64)
        .map(|_| {
            let position = Vec3::new(next() * 8.0 - 4.0, next() * 8.0 - 4.0, next() * 4.0 + 1.0);
            let intensity = Vec3::new(next(), next(), next()) * 0.06;
            PointLight::new(position, intensity)
        })
        .collect();
    for shading in Shading::ALL {
        let lights = lights.clone();
        let make = move || {
            let mut world = World::new();
            world.insert_resource(Ambient(Vec3::splat(0.05)));
            world.spawn(Camera {
                projection: Projection::Perspective {
                    fov_y_degrees: 40.0,
                    near: 0.1,
                    far: 50.0,
                },
                position: Vec3::new(0.0, 0.0, 6.0),
                ..Camera::default()
            });
            for light in &lights {
                world.spawn(*light);
            }
            let mut meshes = Meshes::default();
            let sphere = meshes.add(primitives::sphere(1.2, 48, 24).expect("valid sphere"));
            let cube = meshes.add(primitives::cube(1.0).expect("valid cube"));
            world.insert_resource(meshes);
            let material = Material::colored(Vec3::new(0.9, 0.9, 0.9), shading)
                .with_specular(Vec3::splat(0.5), 24.0);
            world.spawn((
                sphere,
                Transform::from_translation(Vec3::new(-1.0, 0.0, 0.0)),
                material,
            ));
            world.spawn((
                cube,
                Transform::from_translation(Vec3::new(1.5, 0.0, 0.0))
                    .with_rotation(Transform::from_euler_degrees(Vec3::new(20.0, 30.0, 0.0))),
                material,
            ));
            world
        };
        check_against_reference(&format!("64-lights-{}", shading.name()), make, W, H);
    }
}

/// The lower half of a unit sphere: an open bowl.
fn bowl_world(shading: Shading, two_sided: bool) -> World {
    let sphere = primitives::sphere(1.0, 32, 16).expect("valid sphere");
    let mut indices = Vec::new();
    for tri in sphere.indices().chunks_exact(3) {
        let centroid: Vec3 = tri
            .iter()
            .map(|&i| sphere.positions()[i as usize])
            .sum::<Vec3>()
            / 3.0;
        if centroid.y < 0.0 {
            indices.extend_from_slice(tri);
        }
    }
    let bowl = lucent_scene::Mesh::new(
        "bowl",
        sphere.positions().to_vec(),
        sphere.normals().to_vec(),
        indices,
    )
    .expect("valid bowl");
    let mut world = World::new();
    world.insert_resource(Ambient(Vec3::splat(0.1)));
    world.spawn(Camera {
        projection: Projection::Perspective {
            fov_y_degrees: 50.0,
            near: 0.1,
            far: 50.0,
        },
        position: Vec3::new(0.0, 2.2, 1.6),
        ..Camera::default()
    });
    world.spawn(PointLight::new(Vec3::new(0.3, 2.0, 0.5), Vec3::splat(0.9)));
    let mut meshes = Meshes::default();
    let handle = meshes.add(bowl);
    world.insert_resource(meshes);
    let material = Material {
        two_sided,
        ..Material::colored(Vec3::new(0.8, 0.5, 0.3), shading).with_specular(Vec3::splat(0.6), 30.0)
    };
    world.spawn((handle, Transform::IDENTITY, material));
    world
}

#[test]
fn two_sided_and_one_sided_open_mesh_seen_from_inside() {
    for shading in Shading::ALL {
        for two_sided in [false, true] {
            let case = format!(
                "bowl-{}-{}",
                if two_sided { "two-sided" } else { "one-sided" },
                shading.name()
            );
            // SPEC §5 on every backend (the harness panics otherwise). Seen from inside,
            // the one-sided bowl shows only a sliver of its rim (about 100 pixels, all of
            // them edge at any size), so its edge cap is lifted; the two-sided one is
            // held to the cap.
            let cap = if two_sided { MAX_EDGE_SHARE } else { 1.0 };
            check_against_reference_with(&case, || bowl_world(shading, two_sided), W, H, cap);
        }
        // Looking into the bowl: one-sided shows the background through the inside
        // (back faces culled), two-sided shows the lit inside.
        let one = lucent_reference::render(&bowl_world(shading, false), W, H).expect("renders");
        let two = lucent_reference::render(&bowl_world(shading, true), W, H).expect("renders");
        let centre = (W / 2, H / 2 + 10);
        assert_eq!(rgb(&one.rgba, centre.0, centre.1), [0, 0, 0]);
        assert!(rgb(&two.rgba, centre.0, centre.1)[0] > 40);
    }
}

#[test]
fn blinn_phong_and_cook_torrance_spheres() {
    for (name, lighting) in [
        ("blinn-phong", "BlinnPhong"),
        (
            "cook-torrance-rough",
            "CookTorrance(roughness: 0.6, metallic: 0.0)",
        ),
        (
            "cook-torrance-metal",
            "CookTorrance(roughness: 0.25, metallic: 1.0)",
        ),
    ] {
        check_all_shadings(
            name,
            &parse(&format!(
                r#"Scene(ambient: (0.05, 0.05, 0.05),
                camera: (projection: Perspective(fov_y_degrees: 35.0), position: (0.0, 0.5, 6.0)),
                lights: [Point(position: (3.0, 3.0, 4.0), intensity: (1.0, 1.0, 1.0)),
                         Directional(direction: (1.0, -0.5, -1.0), intensity: (0.4, 0.4, 0.4)),
                         Spot(position: (-3.0, 2.0, 3.0), direction: (1.0, -0.6, -1.0), cutoff_degrees: 20.0, exponent: 4.0,
                              intensity: (0.6, 0.6, 0.9))],
                entities: [
                  (mesh: Sphere(radius: 1.0, sectors: 64, stacks: 32), transform: (translation: (-1.1, 0.0, 0.0)),
                   material: (ambient: (0.9, 0.6, 0.2), diffuse: (0.9, 0.6, 0.2), specular: (0.9, 0.9, 0.9), shininess: 40.0, lighting: {lighting})),
                  (mesh: Cube(size: 1.3), transform: (translation: (1.2, 0.0, 0.0), rotation_degrees: (20.0, 35.0, 0.0)),
                   material: (ambient: (0.3, 0.5, 0.9), diffuse: (0.3, 0.5, 0.9), specular: (0.6, 0.6, 0.6), shininess: 12.0, lighting: {lighting})),
                ])"#
            )),
            W,
            H,
        );
    }
}

#[test]
fn blinn_phong_with_the_light_exactly_opposite_the_viewer_has_no_nan() {
    // Orthographic camera on +Z (v̂ = +Z everywhere) and a light travelling +Z, so
    // ŝ = −v̂ exactly at every point; two-sided so back faces (normals flipped) are lit.
    let text = r#"Scene(ambient: (0.2, 0.2, 0.2),
        camera: (projection: Orthographic(height: 3.0, near: 0.1, far: 20.0), position: (0.0, 0.0, 5.0)),
        lights: [Directional(direction: (0.0, 0.0, 1.0), intensity: (1.0, 1.0, 1.0))],
        entities: [(mesh: Sphere(radius: 1.0, sectors: 32, stacks: 16),
            material: (ambient: (0.5, 0.5, 0.5), diffuse: (0.8, 0.8, 0.8), specular: (1.0, 1.0, 1.0), shininess: 10.0,
                       lighting: BlinnPhong, two_sided: true))])"#;
    check_all_shadings("blinn-opposite", &parse(text), W, H);
    // The front of the sphere faces away from the light: ambient only, 0.2 · 0.5 = 0.1.
    for (backend, image) in render_each(text, 48, 48) {
        assert_eq!(rgb(&image, 24, 24), to_u8([0.1; 3]), "{backend}");
    }
}

#[test]
fn unlit_shows_the_diffuse_colour() {
    let text = r#"Scene(ambient: (0.5, 0.5, 0.5),
        camera: (projection: Perspective(fov_y_degrees: 40.0), position: (0.0, 0.0, 5.0)),
        lights: [Point(position: (2.0, 2.0, 2.0), intensity: (1.0, 1.0, 1.0))],
        entities: [(mesh: Sphere(radius: 1.0, sectors: 24, stacks: 12),
            material: (ambient: (1.0, 0.0, 0.0), diffuse: (0.2, 0.4, 0.6), specular: (1.0, 1.0, 1.0), shininess: 8.0, unlit: true))])"#;
    check_all_shadings("unlit", &parse(text), W, H);
    for (backend, image) in render_each(text, 48, 48) {
        assert_eq!(rgb(&image, 24, 24), to_u8([0.2, 0.4, 0.6]), "{backend}");
    }
}
