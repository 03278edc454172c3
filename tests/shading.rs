//! GPU images checked against the lighting equation of SPEC §2 worked out by hand, on
//! every required backend (Vulkan and GL in CI). No renderer computes the expectations.

use crate::support::{channel_distance, render_each, rgb, to_u8};
use glam::DVec3;

/// A 2×2 quad facing the orthographic camera (4 world units tall over 64 pixels) under
/// one directional light. Every pixel centre inside the quad must get one colour.
fn plane_scene(shading: &str) -> String {
    format!(
        r#"Scene(
            clear_color: (0.0, 0.0, 1.0, 1.0),
            ambient: (0.2, 0.2, 0.2),
            camera: (projection: Orthographic(height: 4.0, near: 0.1, far: 10.0),
                     position: (0.0, 0.0, 5.0), target: (0.0, 0.0, 0.0), up: (0.0, 1.0, 0.0)),
            lights: [Directional(direction: (-1.0, -1.0, -2.0), intensity: (0.9, 0.6, 0.3))],
            entities: [(
                mesh: Quad(width: 2.0, height: 2.0),
                material: (ambient: (0.3, 0.5, 0.7), diffuse: (0.5, 0.8, 1.0),
                           specular: (0.2, 0.2, 0.2), shininess: 4.0, shading: {shading}),
            )],
        )"#
    )
}

#[test]
fn camera_facing_plane_matches_the_equation_by_hand() {
    // ŝ = −normalize(−1, −1, −2) = (1, 1, 2)/√6, m̂ = (0, 0, 1), v̂ = −forward = (0, 0, 1).
    // ŝ·m̂ = 2/√6.   r = −ŝ + 2(ŝ·m̂)m̂ = (−1, −1, 2)/√6, so r̂·v̂ = 2/√6 and
    // (r̂·v̂)^4 = (4/6)² = 4/9.
    // I = I_a ρ_a + I_s ρ_d (2/√6) + I_s ρ_sp (4/9):
    let sm = 2.0 / 6f64.sqrt();
    let spec = 4.0 / 9.0;
    let expected = to_u8([
        0.2 * 0.3 + 0.9 * 0.5 * sm + 0.9 * 0.2 * spec, // 0.5074 → 129
        0.2 * 0.5 + 0.6 * 0.8 * sm + 0.6 * 0.2 * spec, // 0.5453 → 139
        0.2 * 0.7 + 0.3 * 1.0 * sm + 0.3 * 0.2 * spec, // 0.4116 → 105
    ]);
    assert_eq!(expected, [129, 139, 105]);
    for shading in ["Flat", "Gouraud", "Phong"] {
        for (backend, image) in render_each(&plane_scene(shading), 64, 64) {
            // Pixel size 4/64 = 1/16: centres −2 + (i + ½)/16 lie inside [−1, 1] exactly
            // for i in 16..48 (no centre falls on an edge).
            for y in 0..64 {
                for x in 0..64 {
                    let inside = (16..48).contains(&x) && (16..48).contains(&y);
                    let want = if inside { expected } else { [0, 0, 255] };
                    let got = rgb(&image, x, y);
                    assert!(
                        channel_distance(got, want) <= 1,
                        "{shading} on {backend}: pixel ({x}, {y}) is {got:?}, expected {want:?}"
                    );
                }
            }
        }
    }
}

/// Material and light of a one-light test scene, in f64.
struct OneLight {
    ambient_term: DVec3,
    intensity: DVec3,
    diffuse: DVec3,
    specular: DVec3,
    shininess: f64,
}

impl OneLight {
    /// The lecture's equation for one directional light, written out for these tests.
    fn colour(&self, s: DVec3, m: DVec3, v: DVec3) -> DVec3 {
        let sm = s.dot(m);
        let diffuse = (self.intensity * self.diffuse * sm).max(DVec3::ZERO);
        let specular = if sm > 0.0 {
            let rv = (-s + 2.0 * sm * m).normalize().dot(v);
            if rv > 0.0 {
                self.intensity * self.specular * rv.powf(self.shininess)
            } else {
                DVec3::ZERO
            }
        } else {
            DVec3::ZERO
        };
        self.ambient_term + diffuse + specular
    }
}

#[test]
fn phong_sphere_highlight_and_known_normals_match_the_equation() {
    // Unit sphere, orthographic camera on +Z (2.5 units over 100 pixels), light from
    // ŝ = normalize(1, 1, 2). For a pixel centre (x, y) inside the disc the surface
    // point and its normal are (x, y, √(1 − x² − y²)).
    let scene = r#"Scene(
        ambient: (0.1, 0.1, 0.1),
        camera: (projection: Orthographic(height: 2.5, near: 0.1, far: 10.0), position: (0.0, 0.0, 5.0)),
        lights: [Directional(direction: (-1.0, -1.0, -2.0), intensity: (1.0, 1.0, 1.0))],
        entities: [(
            mesh: Sphere(radius: 1.0, sectors: 256, stacks: 128),
            material: (ambient: (1.0, 0.5, 0.2), diffuse: (0.8, 0.4, 0.2),
                       specular: (0.6, 0.6, 0.6), shininess: 32.0, shading: Phong),
        )],
    )"#;
    let (n, height) = (100u32, 2.5f64);
    let s = DVec3::new(1.0, 1.0, 2.0).normalize();
    let v = DVec3::Z;
    let light = OneLight {
        ambient_term: DVec3::new(0.1, 0.05, 0.02),
        intensity: DVec3::ONE,
        diffuse: DVec3::new(0.8, 0.4, 0.2),
        specular: DVec3::splat(0.6),
        shininess: 32.0,
    };
    let colour = |m: DVec3| to_u8(light.colour(s, m, v).to_array());
    let world_of = |px: u32, py: u32| {
        let pixel = height / n as f64;
        (
            -height / 2.0 + (px as f64 + 0.5) * pixel,
            height / 2.0 - (py as f64 + 0.5) * pixel,
        )
    };
    // The highlight is where r̂ = v̂, i.e. m̂ = normalize(ŝ + v̂); take the nearest pixel.
    let h = (s + v).normalize();
    let highlight = ((h.x + height / 2.0) / (height / n as f64) - 0.5).round() as u32;
    let highlight_y = ((height / 2.0 - h.y) / (height / n as f64) - 0.5).round() as u32;
    for (backend, image) in render_each(scene, n, n) {
        let mut checked = 0;
        for py in 0..n {
            for px in 0..n {
                let (x, y) = world_of(px, py);
                let r2 = x * x + y * y;
                // Known normals: every pixel well inside the silhouette.
                if r2 > 0.9 * 0.9 {
                    continue;
                }
                let m = DVec3::new(x, y, (1.0 - r2).sqrt());
                let want = colour(m);
                let got = rgb(&image, px, py);
                assert!(
                    channel_distance(got, want) <= 2,
                    "{backend}: pixel ({px}, {py}) with normal {m:?} is {got:?}, expected {want:?}"
                );
                checked += 1;
            }
        }
        assert!(
            checked > 4000,
            "{backend}: only {checked} pixels inside the disc"
        );
        let (x, y) = world_of(highlight, highlight_y);
        let m = DVec3::new(x, y, (1.0 - x * x - y * y).sqrt());
        let want = colour(m);
        assert!(
            want[0] == 255 && want[1] > 200,
            "the highlight is bright: {want:?}"
        );
        let got = rgb(&image, highlight, highlight_y);
        assert!(
            channel_distance(got, want) <= 2,
            "{backend}: highlight {got:?} vs {want:?}"
        );
    }
}

#[test]
fn gouraud_loses_the_highlight_inside_a_large_triangle_and_phong_keeps_it() {
    // A 2×2 quad (two triangles) under a point light 0.5 above its centre: the lecture's
    // "disappearing highlight".
    let scene = |shading: &str| {
        format!(
            r#"Scene(
            camera: (projection: Orthographic(height: 4.0, near: 0.1, far: 10.0), position: (0.0, 0.0, 5.0)),
            lights: [Point(position: (0.0, 0.0, 0.5), intensity: (1.0, 1.0, 1.0))],
            entities: [(
                mesh: Quad(width: 2.0, height: 2.0),
                material: (ambient: (0.0, 0.0, 0.0), diffuse: (0.2, 0.2, 0.2),
                           specular: (1.0, 1.0, 1.0), shininess: 50.0, shading: {shading}),
            )],
        )"#
        )
    };
    // Gouraud: at every corner (±1, ±1, 0) the light is d = √(1 + 1 + ¼) = 1.5 away and
    // ŝ·m̂ = 0.5/1.5 = ⅓; r̂ = (∓1, ∓1, 1)·(2/3)... has r̂·v̂ = ⅓, and (⅓)^50 ≈ 1.4e-24.
    // So each corner is 0.2 · ⅓ ≈ 0.0667 and so is every interpolated pixel:
    let corner = to_u8([0.2 / 3.0 + (1.0f64 / 3.0).powi(50); 3]);
    assert_eq!(corner, [17, 17, 17]);
    // Phong at the pixel centre (−1/32, 1/32) next to the middle: to the light is
    // (1/32, −1/32, ½), |·| = √(2/1024 + ¼); ŝ·m̂ = ½/|·| = r̂·v̂ (mirror about z).
    let len = (2.0f64 / 1024.0 + 0.25).sqrt();
    let sm = 0.5 / len;
    let phong_middle = to_u8([0.2 * sm + sm.powi(50); 3]);
    assert_eq!(phong_middle, [255, 255, 255], "the highlight saturates");

    for (backend, gouraud) in render_each(&scene("Gouraud"), 64, 64) {
        for y in 16..48 {
            for x in 16..48 {
                let got = rgb(&gouraud, x, y);
                assert!(
                    channel_distance(got, corner) <= 1,
                    "{backend}: Gouraud pixel ({x}, {y}) is {got:?}, expected {corner:?} everywhere"
                );
            }
        }
    }
    for (backend, phong) in render_each(&scene("Phong"), 64, 64) {
        let got = rgb(&phong, 31, 31);
        assert_eq!(got, phong_middle, "{backend}: Phong keeps the highlight");
        // Far from the light Phong falls back to the same diffuse-only value Gouraud has
        // at the corners: pixel (16, 16) has centre (−0.96875, 0.96875).
        let corner_pixel = rgb(&phong, 16, 16);
        let to_light = DVec3::new(0.96875, -0.96875, 0.5);
        let sm = 0.5 / to_light.length();
        let want = to_u8([0.2 * sm + sm.powi(50); 3]);
        assert!(
            channel_distance(corner_pixel, want) <= 1,
            "{backend}: {corner_pixel:?} vs {want:?}"
        );
    }
}

#[test]
fn flat_shading_is_identical_on_vulkan_and_gl() {
    let backends = crate::support::backends();
    assert!(
        backends.len() >= 2,
        "this test compares Vulkan with GL; LUCENT_TEST_BACKENDS names only {backends:?}"
    );
    let mut scene = lucent_scene::showcase::showcase().expect("showcase parses");
    scene.override_shading(lucent_scene::Shading::Flat);
    let images: Vec<_> = backends
        .iter()
        .map(|&b| {
            let mut world = bevy_ecs::world::World::new();
            scene.spawn(&mut world);
            crate::support::render(b, &mut world, 320, 240)
        })
        .collect();
    let (a, b) = (&images[0], &images[1]);
    let mut worst = 0;
    let mut differing = 0;
    for (pa, pb) in a.pixels().zip(b.pixels()) {
        let d = (0..4).map(|i| pa.0[i].abs_diff(pb.0[i])).max().unwrap_or(0);
        worst = worst.max(d);
        differing += usize::from(d > 0);
    }
    // SPEC §5: byte for byte, or within 1/255 where the backends' arithmetic differs.
    assert!(
        worst <= 1,
        "flat Vulkan vs GL: max channel difference {worst}/255 ({differing} pixels differ)"
    );
}
