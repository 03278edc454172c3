//! The lighting equation of SPEC §2, literally:
//!
//! ```text
//! I = I_a ρ_a + Σ_lights att · spot · [ diffuse + g · specular ]
//! ```
//!
//! with the lecture's Phong terms `max(0, I_s ρ_d (ŝ·m̂))` and `I_s ρ_sp pow+(r̂·v̂, f)`,
//! or Blinn-Phong's and Cook-Torrance's (formulas on `lucent_scene::Lighting`);
//! `g = 1` iff `ŝ·m̂ > 0`; `att = 1/(k_c + k_l d + k_q d²)`; `spot = 0` outside the cone,
//! else `max(0, −ŝ·axis)^e`; and the guards: a zero normal, a light at the point, a zero
//! `r` or half vector, or a non-positive attenuation denominator contribute nothing
//! beyond ambient. Unlit materials return `ρ_d`.

use crate::extract::{LightF64, MaterialF64, ViewF64};
use glam::{DVec3, DVec4};
use lucent_scene::Lighting;

/// `pow+(x, f)`: 1 for `f = 0`, 0 for `x ≤ 0`, else `x^f`.
pub fn pow_plus(x: f64, f: f64) -> f64 {
    if f == 0.0 {
        1.0
    } else if x <= 0.0 {
        0.0
    } else {
        x.powf(f)
    }
}

/// Smith's `G₁(x) = 2x / (x + √(α² + (1 − α²) x²))` for GGX.
fn smith_g1(x: f64, a2: f64) -> f64 {
    2.0 * x / (x + (a2 + (1.0 - a2) * x * x).sqrt())
}

/// A lit colour in two parts: `base` (ambient + diffuse) is multiplied by the texture,
/// `specular` is added after (see `lucent_scene::Material`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Lit {
    /// Ambient plus diffuse (RGB, unclamped): the part the texture multiplies.
    pub base: DVec3,
    /// The specular term (RGB, unclamped), added after the texture.
    pub specular: DVec3,
}

impl Lit {
    /// `t · base + specular`, unclamped.
    pub fn with_texture(&self, t: DVec3) -> DVec3 {
        t * self.base + self.specular
    }

    fn add(&mut self, other: Lit, weight: f64) {
        self.base += weight * other.base;
        self.specular += weight * other.specular;
    }
}

/// A lit colour with the contribution of each light that has shadows kept apart (SPEC
/// §9): `shadowed[k]` is the light in shadow slot `k`, multiplied by its visibility
/// `V_k` per fragment ([`LitParts::combine`]); `rest` is ambient and every other light.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LitParts {
    /// Ambient and the lights without shadows.
    pub rest: Lit,
    /// Each shadowed light's diffuse and specular terms, by shadow slot.
    pub shadowed: [Lit; lucent_scene::MAX_SHADOWED_LIGHTS],
}

impl LitParts {
    /// `rest + Σ V_k · shadowed[k]` (each channel of `V_k` multiplies that channel of
    /// both parts).
    pub fn combine(&self, visibility: &[DVec3; lucent_scene::MAX_SHADOWED_LIGHTS]) -> Lit {
        let mut out = self.rest;
        for (part, v) in self.shadowed.iter().zip(visibility) {
            out.base += *v * part.base;
            out.specular += *v * part.specular;
        }
        out
    }

    /// Linear interpolation of every part (Gouraud's varyings).
    pub fn lerp(&self, other: &LitParts, t: f64) -> LitParts {
        let lerp = |a: &Lit, b: &Lit| Lit {
            base: a.base.lerp(b.base, t),
            specular: a.specular.lerp(b.specular, t),
        };
        LitParts {
            rest: lerp(&self.rest, &other.rest),
            shadowed: std::array::from_fn(|k| lerp(&self.shadowed[k], &other.shadowed[k])),
        }
    }

    /// `Σ w_i · parts_i / Σ w_i`: perspective-correct interpolation with weights `w`.
    pub fn mix(parts: [&LitParts; 3], w: [f64; 3]) -> LitParts {
        let q = w[0] + w[1] + w[2];
        let mix = |f: &dyn Fn(&LitParts) -> Lit| {
            let [a, b, c] = parts.map(f);
            Lit {
                base: (a.base * w[0] + b.base * w[1] + c.base * w[2]) / q,
                specular: (a.specular * w[0] + b.specular * w[1] + c.specular * w[2]) / q,
            }
        };
        LitParts {
            rest: mix(&|p| p.rest),
            shadowed: std::array::from_fn(|k| mix(&|p| p.shadowed[k])),
        }
    }
}

/// What a fragment's maps change in the equation (SPEC §6); [`SurfaceF64::PLAIN`]
/// changes nothing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceF64 {
    /// Multiplies `ρ_d` in Cook-Torrance's `F₀`: the diffuse texel under Phong shading.
    pub f0_texel: DVec3,
    /// Replaces Cook-Torrance's (roughness, metallic): the metallic-roughness map's.
    pub roughness_metallic: Option<(f64, f64)>,
    /// Multiplies the ambient term: the occlusion map's `1 + strength · (R − 1)`.
    pub ambient_occlusion: f64,
}

impl SurfaceF64 {
    /// No map.
    pub const PLAIN: SurfaceF64 = SurfaceF64 {
        f0_texel: DVec3::ONE,
        roughness_metallic: None,
        ambient_occlusion: 1.0,
    };
}

/// Diffuse and `g · specular` of one light of intensity `i_s` with unit `s`, `m`, `v`;
/// `rho_d` is the material's `ρ_d` times the vertex colour.
pub fn reflect_light(
    s: DVec3,
    m: DVec3,
    v: DVec3,
    i_s: DVec3,
    rho_d: DVec3,
    material: &MaterialF64,
    surface: &SurfaceF64,
) -> Lit {
    let lit = |base: DVec3, specular: DVec3| Lit { base, specular };
    let sm = s.dot(m);
    match material.lighting {
        Lighting::CookTorrance {
            roughness,
            metallic,
        } => {
            let (roughness, metallic) = surface
                .roughness_metallic
                .unwrap_or((roughness as f64, metallic as f64));
            let diffuse = (i_s * rho_d * (1.0 - metallic) * sm).max(DVec3::ZERO);
            let nv = m.dot(v);
            let Some(h) = (s + v).try_normalize() else {
                return lit(diffuse, DVec3::ZERO);
            };
            if sm <= 0.0 || nv <= 0.0 {
                return lit(diffuse, DVec3::ZERO);
            }
            let a2 = (roughness * roughness).powi(2);
            let nh = m.dot(h).max(0.0);
            let q = nh * nh * (a2 - 1.0) + 1.0;
            let d = a2 / (std::f64::consts::PI * q * q);
            let g = smith_g1(sm, a2) * smith_g1(nv, a2);
            let f0 = material.specular * (1.0 - metallic) + rho_d * surface.f0_texel * metallic;
            let f = f0 + (DVec3::ONE - f0) * (1.0 - h.dot(v).clamp(0.0, 1.0)).powi(5);
            lit(diffuse, i_s * f * (d * g / (4.0 * nv)))
        }
        Lighting::Phong | Lighting::BlinnPhong => {
            let diffuse = (i_s * rho_d * sm).max(DVec3::ZERO);
            if sm <= 0.0 {
                return lit(diffuse, DVec3::ZERO);
            }
            let cosine = if material.lighting == Lighting::BlinnPhong {
                (s + v).try_normalize().map(|h| m.dot(h))
            } else {
                (-s + 2.0 * sm * m).try_normalize().map(|r| r.dot(v))
            };
            match cosine {
                Some(c) => lit(
                    diffuse,
                    i_s * material.specular * pow_plus(c, material.shininess),
                ),
                None => lit(diffuse, DVec3::ZERO),
            }
        }
    }
}

/// `(ŝ, att)` of a light at `position` seen from `p`; `None` when it contributes
/// nothing (at the point, or a non-positive denominator).
fn positional(position: DVec3, attenuation: DVec4, p: DVec3) -> Option<(DVec3, f64)> {
    let to_light = position - p;
    let d = to_light.length();
    let s = to_light.try_normalize()?;
    let denominator = attenuation.x + attenuation.y * d + attenuation.z * d * d;
    // glTF's range window (SPEC §6); w = 0 means no range.
    let window = if attenuation.w > 0.0 {
        (1.0 - (d / attenuation.w).powi(4)).clamp(0.0, 1.0).powi(2)
    } else {
        1.0
    };
    (denominator > 0.0).then(|| (s, window / denominator))
}

/// The unclamped intensity at world point `p` with (not necessarily unit) normal
/// `normal`, with `ρ_a` and `ρ_d` tinted by the vertex colour `tint`, in two parts.
pub fn shade_tinted(
    p: DVec3,
    normal: DVec3,
    tint: DVec3,
    material: &MaterialF64,
    ambient: DVec3,
    lights: &[LightF64],
    view: &ViewF64,
) -> Lit {
    let scene = (ambient, lights, view);
    shade_surface(p, normal, tint, material, &SurfaceF64::PLAIN, scene)
}

/// [`shade_tinted`] with a fragment's maps (`surface`); `scene` is the ambient
/// intensity, the lights and the view.
pub fn shade_surface(
    p: DVec3,
    normal: DVec3,
    tint: DVec3,
    material: &MaterialF64,
    surface: &SurfaceF64,
    scene: (DVec3, &[LightF64], &ViewF64),
) -> Lit {
    shade_parts(p, normal, tint, material, surface, scene, &[]).rest
}

/// [`shade_surface`] with each light that has shadows (`shadows[i]` is `Some`) kept
/// apart in [`LitParts::shadowed`]`[k]`, `k` counting those lights in order (SPEC §9's
/// slots); lights past the end of `shadows` go to `rest`.
pub fn shade_parts(
    p: DVec3,
    normal: DVec3,
    tint: DVec3,
    material: &MaterialF64,
    surface: &SurfaceF64,
    (ambient, lights, view): (DVec3, &[LightF64], &ViewF64),
    shadows: &[Option<lucent_scene::ShadowSettings>],
) -> LitParts {
    let rho_d = tint * material.diffuse;
    let mut parts = LitParts::default();
    // The emissive colour is added per fragment, with its texture (`raster`).
    if material.unlit {
        parts.rest.base = rho_d;
        return parts;
    }
    parts.rest.base = ambient * tint * material.ambient * surface.ambient_occlusion;
    let Some(m) = normal.try_normalize() else {
        return parts;
    };
    let v = view.view_vector(p);
    let mut slot = 0;
    for (i, light) in lights.iter().enumerate() {
        // Past the slots (more lights with shadows than a frame may have, which
        // `extract` refuses): shaded unshadowed.
        let color = match shadows.get(i) {
            Some(Some(_)) if slot < lucent_scene::MAX_SHADOWED_LIGHTS => {
                slot += 1;
                &mut parts.shadowed[slot - 1]
            }
            _ => &mut parts.rest,
        };
        match *light {
            LightF64::Directional {
                direction,
                intensity,
            } => color.add(
                reflect_light(-direction, m, v, intensity, rho_d, material, surface),
                1.0,
            ),
            LightF64::Point {
                position,
                intensity,
                attenuation,
            } => {
                if let Some((s, att)) = positional(position, attenuation, p) {
                    color.add(
                        reflect_light(s, m, v, intensity, rho_d, material, surface),
                        att,
                    );
                }
            }
            LightF64::Spot {
                position,
                direction,
                cos_cutoff,
                exponent,
                cos_inner,
                intensity,
                attenuation,
            } => {
                if let Some((s, att)) = positional(position, attenuation, p) {
                    let cosine = (-s).dot(direction);
                    if cosine >= cos_cutoff {
                        let spot = match cos_inner {
                            // glTF's smooth cone (SPEC §6).
                            Some(cos_inner) => ((cosine - cos_cutoff)
                                / (cos_inner - cos_cutoff).max(1e-3))
                            .clamp(0.0, 1.0)
                            .powi(2),
                            None => pow_plus(cosine.max(0.0), exponent),
                        };
                        color.add(
                            reflect_light(s, m, v, intensity, rho_d, material, surface),
                            att * spot,
                        );
                    }
                }
            }
        }
    }
    parts
}

/// [`shade_tinted`] without vertex colour or texture: the plain equation of SPEC §2.
pub fn shade(
    p: DVec3,
    normal: DVec3,
    material: &MaterialF64,
    ambient: DVec3,
    lights: &[LightF64],
    view: &ViewF64,
) -> DVec3 {
    shade_tinted(p, normal, DVec3::ONE, material, ambient, lights, view).with_texture(DVec3::ONE)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn view() -> ViewF64 {
        ViewF64 {
            view_projection: glam::DMat4::IDENTITY,
            position: DVec3::new(0.0, 0.0, 5.0),
            forward: DVec3::NEG_Z,
            orthographic: true,
            y_scale: 1.0,
        }
    }

    fn material() -> MaterialF64 {
        MaterialF64 {
            ambient: DVec3::splat(0.5),
            diffuse: DVec3::ONE,
            specular: DVec3::ONE,
            shininess: 10.0,
            ..MaterialF64::from(&lucent_scene::Material::default())
        }
    }

    #[test]
    fn pow_plus_follows_the_spec() {
        assert_eq!(pow_plus(-0.5, 3.0), 0.0);
        assert_eq!(pow_plus(0.0, 3.0), 0.0);
        assert_eq!(pow_plus(-0.5, 0.0), 1.0);
        assert_eq!(pow_plus(0.5, 2.0), 0.25);
    }

    #[test]
    fn guards_leave_only_ambient() {
        let lights = [LightF64::Point {
            position: DVec3::ZERO,
            intensity: DVec3::ONE,
            attenuation: DVec4::X,
        }];
        let ambient = DVec3::splat(0.2);
        // Zero normal.
        let c = shade(
            DVec3::X,
            DVec3::ZERO,
            &material(),
            ambient,
            &lights,
            &view(),
        );
        assert_eq!(c, DVec3::splat(0.1));
        // Light at the point.
        let c = shade(
            DVec3::ZERO,
            DVec3::Z,
            &material(),
            ambient,
            &lights,
            &view(),
        );
        assert_eq!(c, DVec3::splat(0.1));
    }

    #[test]
    fn no_highlight_on_the_side_facing_away() {
        let lights = [LightF64::Directional {
            direction: DVec3::Z, // travels +Z, so ŝ = −Z
            intensity: DVec3::ONE,
        }];
        let c = shade(
            DVec3::ZERO,
            DVec3::Z,
            &material(),
            DVec3::ZERO,
            &lights,
            &view(),
        );
        assert_eq!(c, DVec3::ZERO);
    }

    #[test]
    fn head_on_light_gives_full_diffuse_and_specular() {
        let lights = [LightF64::Directional {
            direction: DVec3::NEG_Z,
            intensity: DVec3::splat(0.25),
        }];
        let c = shade(
            DVec3::ZERO,
            DVec3::Z * 3.0,
            &material(),
            DVec3::ZERO,
            &lights,
            &view(),
        );
        assert!((c - DVec3::splat(0.5)).abs().max_element() < 1e-15);
    }
}

#[cfg(test)]
mod model_tests {
    use super::*;

    fn material(lighting: Lighting) -> MaterialF64 {
        MaterialF64 {
            ambient: DVec3::ZERO,
            diffuse: DVec3::splat(0.5),
            specular: DVec3::splat(0.5),
            shininess: 8.0,
            lighting,
            ..MaterialF64::from(&lucent_scene::Material::default())
        }
    }

    #[test]
    fn blinn_phong_with_light_opposite_the_viewer_is_finite() {
        // ŝ = −v̂ exactly: no half vector, so no specular, and nothing non-finite.
        let m = DVec3::Z;
        let v = DVec3::new(0.0, 0.6, 0.8);
        let material = material(Lighting::BlinnPhong);
        let c = reflect_light(
            -v,
            m,
            v,
            DVec3::ONE,
            material.diffuse,
            &material,
            &SurfaceF64::PLAIN,
        );
        assert!(c.base.is_finite() && c.specular.is_finite());
        assert_eq!(c, Lit::default(), "ŝ·m̂ < 0 here, so nothing at all");
        // With the normal flipped towards the light, ŝ·m̂ > 0 but ŝ + v̂ = 0: diffuse only.
        let c = reflect_light(
            -v,
            -v,
            v,
            DVec3::ONE,
            material.diffuse,
            &material,
            &SurfaceF64::PLAIN,
        );
        assert_eq!(c.specular, DVec3::ZERO);
        assert!(c.base.is_finite() && c.base.x > 0.0);
    }

    #[test]
    fn cook_torrance_head_on_matches_the_formulas() {
        // ŝ = v̂ = m̂: n_l = n_v = n_h = 1, so D = 1/(π α²), G = 1, F = F₀.
        let (roughness, metallic) = (0.5f64, 0.25f64);
        let lighting = Lighting::CookTorrance {
            roughness: 0.5,
            metallic: 0.25,
        };
        let material = material(lighting);
        let c = reflect_light(
            DVec3::Z,
            DVec3::Z,
            DVec3::Z,
            DVec3::ONE,
            material.diffuse,
            &material,
            &SurfaceF64::PLAIN,
        );
        let c = c.with_texture(DVec3::ONE);
        let a2 = roughness.powi(4);
        let d = 1.0 / (std::f64::consts::PI * a2);
        let f0 = 0.5; // (1 − m)·0.5 + m·0.5
        let want = 0.5 * (1.0 - metallic) + f0 * d / 4.0;
        assert!((c.x - want).abs() < 1e-12, "{} vs {want}", c.x);
    }
}
