//! Blinn-Phong and Cook-Torrance held against answers written here from the papers,
//! not against the renderers' own lighting code.
//!
//! The oracle of `analytic.rs`: a unit sphere under an orthographic camera looking down
//! −Z and one directional light, so `v̂ = +Z` and `ŝ` are the same at every pixel and
//! the colour depends on the normal alone; at pixel centre (x, y) the exact normal is
//! `(x, y, √(1 − x² − y²))`. Three light directions — in front, from the side and from
//! behind the sphere (a crescent lit near the rim, where `ĥ·v̂ = 0.30` and Schlick's
//! Fresnel term is 5× its head-on value for a dielectric) — move `ĥ`, and the disc spans
//! `m̂·ĥ` from 1 to 0, so D, G and F are checked off their peaks, not only head-on.
//!
//! The formulas, from the sources, in their own forms:
//! - D: GGX / Trowbridge-Reitz, Walter, Marschner, Li & Torrance, "Microfacet Models for
//!   Refraction through Rough Surfaces" (EGSR 2007), eq. 33:
//!   `D(m) = α² / (π cos⁴θ_m (α² + tan²θ_m)²)`.
//! - G: Smith's separable shadowing-masking with GGX's `G₁`, the same paper, eq. 34:
//!   `G₁(v, m) = 2 / (1 + √(1 + α² tan²θ_v))`, `G = G₁(l) G₁(v)`.
//! - F: Schlick, "An Inexpensive BRDF Model for Physically-based Rendering" (1994):
//!   `F = F₀ + (1 − F₀)(1 − cos θ_d)⁵`, `cos θ_d = ĥ·v̂`.
//! - The microfacet BRDF `D G F / (4 (n·l)(n·v))` (Cook & Torrance 1982, with Walter's
//!   normalisation), times the cosine `n·l`. Lucent's documented parameters: `α =
//!   roughness²`, `F₀ = (1 − metallic) ρ_sp + metallic ρ_d`, diffuse `(1 − metallic)
//!   ρ_d (n·l)`.
//! - Blinn, "Models of Light Reflection for Computer Synthesized Pictures" (1977):
//!   specular `ρ_sp (n·ĥ)^f` with `ĥ = normalize(ŝ + v̂)`, only where `n·l > 0`.
//!
//! The renderers draw a tessellated sphere (128 × 64), whose interpolated normal
//! differs from the exact one by a few 10⁻³ rad at most; each pixel's tolerance is
//! therefore the most the exact answer itself changes when its normal tilts by
//! [`NORMAL_SLACK`] (sampled in eight directions), plus 1.5/255 for the GPU's 8-bit
//! rounding and f32 arithmetic. Where the answer is flat (most of the disc) that is
//! tight; at a sharp highlight's flank it widens, as the geometry dictates. Wrong D, G
//! or F shapes, a missing metallic mix or a wrong exponent move whole regions far
//! beyond it. Each was broken once to watch this fail: in `lucent_reference`'s
//! lighting, GGX with α = roughness instead of roughness², Schlick with power 4, G = 1,
//! F = F₀ and F₀ without the metallic mix; in `shaders/lit.wgsl`, the first three and
//! F₀ without the metallic mix (each fails on the GPU, first reported on Vulkan).

use crate::support::{backends, render, world};
use glam::DVec3;

const N: u32 = 128;
const HEIGHT: f64 = 2.4;
/// As in `analytic.rs`: near the silhouette mesh and disc cover different pixels.
const R_MAX: f64 = 0.95;
/// How far (rad) the tessellated sphere's normal may be from the exact one.
const NORMAL_SLACK: f64 = 4e-3;
const AMBIENT: f64 = 0.05;
const DIFFUSE: DVec3 = DVec3::new(0.9, 0.6, 0.3);
/// Light directions (from the light): in front, from the side, from behind.
const LIGHTS: [DVec3; 3] = [
    DVec3::new(-1.0, -1.0, -2.0),
    DVec3::new(-1.0, -0.2, 0.0),
    DVec3::new(-0.574, 0.0, 0.819),
];

/// A reflection model as the test writes it: the scene-file name and the exact colour
/// for unit normal `m`, direction to the light `s` and to the eye `v`.
struct Model {
    lighting: String,
    specular: DVec3,
    shininess: f64,
    colour: Box<dyn Fn(DVec3, DVec3, DVec3) -> DVec3>,
}

fn scene(model: &Model, light: DVec3) -> String {
    let (d, sp) = (DIFFUSE, model.specular);
    format!(
        r#"Scene(ambient: ({AMBIENT}, {AMBIENT}, {AMBIENT}),
        camera: (projection: Orthographic(height: {HEIGHT}, near: 0.1, far: 10.0), position: (0.0, 0.0, 5.0)),
        lights: [Directional(direction: ({}, {}, {}), intensity: (1.0, 1.0, 1.0))],
        entities: [(mesh: Sphere(radius: 1.0, sectors: 128, stacks: 64),
            material: (ambient: (1.0, 1.0, 1.0), diffuse: ({}, {}, {}), specular: ({}, {}, {}),
                       shininess: {}, shading: Phong, lighting: {}))])"#,
        light.x, light.y, light.z, d.x, d.y, d.z, sp.x, sp.y, sp.z, model.shininess, model.lighting
    )
}

/// `tan²θ` for `cos θ = c` in (0, 1].
fn tan2(c: f64) -> f64 {
    (1.0 - c * c) / (c * c)
}

fn cook_torrance(roughness: f64, metallic: f64) -> Model {
    let specular = DVec3::splat(0.04);
    let alpha = roughness * roughness;
    let a2 = alpha * alpha;
    // Walter et al. eq. 33; at θ_m = 90° (cos → 0) cos⁴θ (α² + tan²θ)² → 1.
    let d = move |cos_m: f64| {
        if cos_m <= 0.0 {
            return a2 / std::f64::consts::PI;
        }
        let c4 = cos_m.powi(4);
        a2 / (std::f64::consts::PI * c4 * (a2 + tan2(cos_m)).powi(2))
    };
    // Walter et al. eq. 34.
    let g1 = move |cos_v: f64| 2.0 / (1.0 + (1.0 + a2 * tan2(cos_v)).sqrt());
    let f0 = (1.0 - metallic) * specular + metallic * DIFFUSE;
    Model {
        lighting: format!("CookTorrance(roughness: {roughness}, metallic: {metallic})"),
        specular,
        shininess: 1.0,
        colour: Box::new(move |m, s, v| {
            let (n_l, n_v) = (m.dot(s), m.dot(v));
            let mut c = DVec3::splat(AMBIENT) + DIFFUSE * (1.0 - metallic) * n_l.max(0.0);
            if n_l > 0.0 && n_v > 0.0 {
                let h = (s + v).normalize();
                let schlick = f0 + (DVec3::ONE - f0) * (1.0 - h.dot(v).clamp(0.0, 1.0)).powi(5);
                let brdf = d(m.dot(h)) * g1(n_l) * g1(n_v) / (4.0 * n_l * n_v);
                c += schlick * brdf * n_l;
            }
            c
        }),
    }
}

fn blinn_phong(exponent: f64) -> Model {
    let specular = DVec3::new(0.5, 0.5, 0.5);
    Model {
        lighting: "BlinnPhong".into(),
        specular,
        shininess: exponent,
        colour: Box::new(move |m, s, v| {
            let n_l = m.dot(s);
            let mut c = DVec3::splat(AMBIENT) + DIFFUSE * n_l.max(0.0);
            if n_l > 0.0 {
                let n_h = m.dot((s + v).normalize());
                if n_h > 0.0 {
                    c += specular * n_h.powf(exponent);
                }
            }
            c
        }),
    }
}

/// The exact normal at pixel (px, py), or `None` outside the disc of radius `R_MAX`.
fn normal(px: u32, py: u32) -> Option<DVec3> {
    let pixel = HEIGHT / N as f64;
    let x = -HEIGHT / 2.0 + (px as f64 + 0.5) * pixel;
    let y = HEIGHT / 2.0 - (py as f64 + 0.5) * pixel;
    let r2 = x * x + y * y;
    (r2 <= R_MAX * R_MAX).then(|| DVec3::new(x, y, (1.0 - r2).sqrt()))
}

/// The exact colour at `m` and how much it moves (per channel, after `map`) when the
/// normal tilts by `NORMAL_SLACK`.
fn answer(model: &Model, m: DVec3, s: DVec3, map: impl Fn(DVec3) -> DVec3) -> (DVec3, DVec3) {
    let v = DVec3::Z;
    let want = map((model.colour)(m, s, v));
    let (t1, t2) = m.any_orthonormal_pair();
    let mut slack = DVec3::ZERO;
    for k in 0..8 {
        let phi = k as f64 * std::f64::consts::FRAC_PI_4;
        let tilt = (t1 * phi.cos() + t2 * phi.sin()) * NORMAL_SLACK.tan();
        let moved = map((model.colour)((m + tilt).normalize(), s, v));
        slack = slack.max((moved - want).abs());
    }
    (want, slack)
}

/// Checks `model` under every light on the reference (its unclamped f64 output) and on
/// every GPU backend (8-bit, against the clamped answer).
fn check(model: &Model) {
    for light in LIGHTS {
        let s = -light.normalize();
        let mut w = world(&scene(model, light));
        let reference = lucent_reference::render(&w, N, N).unwrap_or_else(|e| panic!("{e}"));
        let images: Vec<(String, image::RgbaImage)> = backends()
            .into_iter()
            .map(|b| (b.name().to_owned(), render(b, &mut w, N, N)))
            .collect();
        let (mut worst_reference, mut worst_gpu, mut pixels) = (0.0f64, 0.0f64, 0);
        for py in 0..N {
            for px in 0..N {
                let Some(m) = normal(px, py) else { continue };
                pixels += 1;
                let (want, slack) = answer(model, m, s, |c| c);
                let got = reference.linear[(py * N + px) as usize];
                let got = DVec3::new(got[0], got[1], got[2]);
                let excess = ((got - want).abs() - slack).max_element();
                worst_reference = worst_reference.max(excess);
                assert!(
                    excess <= 1e-6,
                    "{} light {light}: reference pixel ({px}, {py}) = {got}, the papers say \
                     {want} ± {slack}",
                    model.lighting
                );
                let (want, slack) = answer(model, m, s, |c| c.clamp(DVec3::ZERO, DVec3::ONE));
                for (name, image) in &images {
                    let p = image.get_pixel(px, py).0;
                    let got = DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64) / 255.0;
                    let excess = ((got - want).abs() - slack).max_element();
                    worst_gpu = worst_gpu.max(excess);
                    assert!(
                        excess <= 1.5 / 255.0,
                        "{} light {light} on {name}: pixel ({px}, {py}) = {:?}, the papers say \
                         {} ± {} (in 1/255)",
                        model.lighting,
                        p,
                        want * 255.0,
                        slack * 255.0
                    );
                }
            }
        }
        eprintln!(
            "{} light {light}: {pixels} pixels, worst excess over the tolerance: reference \
             {worst_reference:.2e}, GPU {:.2}/255",
            model.lighting,
            worst_gpu * 255.0
        );
    }
}

#[test]
fn cook_torrance_follows_ggx_smith_and_schlick_as_the_papers_write_them() {
    for roughness in [0.1, 0.5, 1.0] {
        for metallic in [0.0, 1.0] {
            check(&cook_torrance(roughness, metallic));
        }
    }
}

#[test]
fn blinn_phong_follows_the_half_vector_formula_at_several_exponents() {
    for exponent in [1.0, 8.0, 64.0, 512.0] {
        check(&blinn_phong(exponent));
    }
}

/// The oracle itself, worked by hand at two points, so a slip in the test's formulas
/// cannot pass by agreeing with a slip in the renderers.
#[test]
fn the_oracle_gives_hand_worked_values() {
    // Head-on (m = s = v = Z): tan θ = 0, so D = 1/(π α²), G = 1, F = F₀, and the
    // specular term is F₀ / (4 π α²). Roughness 0.5, metallic 0: α = 0.25, F₀ = 0.04.
    let model = cook_torrance(0.5, 0.0);
    let c = (model.colour)(DVec3::Z, DVec3::Z, DVec3::Z);
    let specular = 0.04 / (4.0 * std::f64::consts::PI * 0.0625);
    let want = DVec3::splat(AMBIENT) + DIFFUSE + DVec3::splat(specular);
    assert!((c - want).abs().max_element() < 1e-12, "{c} vs {want}");
    // m = v = Z, s at 60° from them: h at 30°, cos θ_h = ĥ·v̂ = √3/2, n·l = ½, n·v = 1.
    // Roughness 1 (α = 1): D = 1 / (π cos⁴θ sec⁴θ) = 1/π at every angle, G₁(n·l) =
    // 2 / (1 + √(1 + 3)) = 2/3, G₁(n·v) = 1; metallic 1: F₀ = ρ_d, no diffuse.
    // Specular: D G F / (4 · ½ · 1) · ½ = F / (6π), F = ρ_d + (1 − ρ_d)(1 − √3/2)⁵.
    let model = cook_torrance(1.0, 1.0);
    let s = DVec3::new(3f64.sqrt() / 2.0, 0.0, 0.5);
    let c = (model.colour)(DVec3::Z, s, DVec3::Z);
    let f = DIFFUSE + (DVec3::ONE - DIFFUSE) * (1.0 - 3f64.sqrt() / 2.0).powi(5);
    let want = DVec3::splat(AMBIENT) + f / (6.0 * std::f64::consts::PI);
    assert!((c - want).abs().max_element() < 1e-12, "{c} vs {want}");
    // Blinn-Phong, s at 90° from v, m halfway: n·h = 1, n·l = cos 45°.
    let model = blinn_phong(64.0);
    let s = DVec3::X;
    let m = (DVec3::X + DVec3::Z).normalize();
    let c = (model.colour)(m, s, DVec3::Z);
    let want = DVec3::splat(AMBIENT) + DIFFUSE * std::f64::consts::FRAC_1_SQRT_2 + 0.5;
    assert!((c - want).abs().max_element() < 1e-12, "{c} vs {want}");
}
