//! An oracle that needs no renderer: a unit sphere under an orthographic camera and a
//! directional light. At the pixel centre (x, y) the ray along −Z meets the sphere at
//! P = (x, y, √(1 − x² − y²)) with normal m̂ = P, and the exact colour follows from the
//! lighting equation. Phong on a finer and finer sphere must converge to it; Gouraud
//! and flat must show the larger errors the lecture predicts. The seed of the
//! run-time-vs-error benchmark.

use crate::support::{backends, render, world};
use glam::DVec3;

const N: u32 = 128;
const HEIGHT: f64 = 2.4;
/// Pixels with r > this are left out: near the silhouette the inscribed mesh and the
/// exact disc cover different pixels, which is coverage, not shading, error.
const R_MAX: f64 = 0.95;

fn scene(sectors: u32, shading: &str) -> String {
    format!(
        r#"Scene(ambient: (0.1, 0.1, 0.1),
        camera: (projection: Orthographic(height: {HEIGHT}, near: 0.1, far: 10.0), position: (0.0, 0.0, 5.0)),
        lights: [Directional(direction: (-1.0, -1.0, -2.0), intensity: (1.0, 1.0, 1.0))],
        entities: [(mesh: Sphere(radius: 1.0, sectors: {sectors}, stacks: {stacks}),
            material: (ambient: (1.0, 1.0, 1.0), diffuse: (0.7, 0.7, 0.7), specular: (0.5, 0.5, 0.5),
                       shininess: 20.0, shading: {shading}))])"#,
        stacks = sectors / 2
    )
}

/// The exact intensity (one channel; the scene is grey) at pixel (px, py), or `None`
/// outside the disc of radius `R_MAX`.
fn exact(px: u32, py: u32) -> Option<f64> {
    let pixel = HEIGHT / N as f64;
    let x = -HEIGHT / 2.0 + (px as f64 + 0.5) * pixel;
    let y = HEIGHT / 2.0 - (py as f64 + 0.5) * pixel;
    let r2 = x * x + y * y;
    if r2 > R_MAX * R_MAX {
        return None;
    }
    let m = DVec3::new(x, y, (1.0 - r2).sqrt());
    let s = DVec3::new(1.0, 1.0, 2.0).normalize();
    let v = DVec3::Z;
    let sm = s.dot(m);
    let mut i = 0.1 * 1.0 + (0.7 * sm).max(0.0);
    if sm > 0.0 {
        let rv = (-s + 2.0 * sm * m).normalize().dot(v);
        if rv > 0.0 {
            i += 0.5 * rv.powf(20.0);
        }
    }
    Some(i)
}

/// Mean and max absolute error of the reference renderer's unclamped f64 output.
fn reference_error(sectors: u32, shading: &str) -> (f64, f64) {
    let w = world(&scene(sectors, shading));
    let image = lucent_reference::render(&w, N, N).unwrap_or_else(|e| panic!("{e}"));
    let (mut sum, mut max, mut count) = (0.0, 0.0f64, 0);
    for py in 0..N {
        for px in 0..N {
            if let Some(want) = exact(px, py) {
                let got = image.linear[(py * N + px) as usize][0];
                let e = (got - want).abs();
                sum += e;
                max = max.max(e);
                count += 1;
            }
        }
    }
    (sum / count as f64, max)
}

#[test]
fn phong_converges_to_the_exact_sphere_and_gouraud_and_flat_do_not_keep_up() {
    let tessellations = [8, 16, 32, 64, 128];
    let mut previous_phong = f64::INFINITY;
    eprintln!("sectors | flat mean/max | gouraud mean/max | phong mean/max (intensity units)");
    for sectors in tessellations {
        let (flat, flat_max) = reference_error(sectors, "Flat");
        let (gouraud, gouraud_max) = reference_error(sectors, "Gouraud");
        let (phong, phong_max) = reference_error(sectors, "Phong");
        eprintln!(
            "{sectors:7} | {flat:.5}/{flat_max:.5} | {gouraud:.5}/{gouraud_max:.5} | {phong:.6}/{phong_max:.6}"
        );
        assert!(
            phong < previous_phong,
            "Phong error must fall with sectors: {phong} at {sectors}"
        );
        previous_phong = phong;
        assert!(
            gouraud > phong,
            "Gouraud {gouraud} ≤ Phong {phong} at {sectors} sectors"
        );
        assert!(
            flat > gouraud,
            "flat {flat} ≤ Gouraud {gouraud} at {sectors} sectors"
        );
    }
    // At 128 sectors Phong is far inside one 8-bit step.
    assert!(
        previous_phong < 0.25 / 255.0,
        "Phong at 128 sectors: {previous_phong}"
    );
}

#[test]
fn gpu_phong_on_a_fine_sphere_matches_the_exact_colours() {
    for backend in backends() {
        let mut w = world(&scene(128, "Phong"));
        let image = render(backend, &mut w, N, N);
        let mut worst = 0.0f64;
        for py in 0..N {
            for px in 0..N {
                if let Some(want) = exact(px, py) {
                    let got = image.get_pixel(px, py).0[0] as f64 / 255.0;
                    worst = worst.max((got - want.clamp(0.0, 1.0)).abs());
                }
            }
        }
        assert!(
            worst <= 1.5 / 255.0,
            "{}: worst {:.2}/255",
            backend.name(),
            worst * 255.0
        );
    }
}
