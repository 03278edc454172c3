//! The lighting equation of SPEC §2, literally:
//!
//! ```text
//! I = I_a ρ_a + Σ_lights att · [ max(0, I_s ρ_d (ŝ·m̂)) + g · I_s ρ_sp · pow+(r̂·v̂, f) ]
//! ```
//!
//! with `r = −ŝ + 2(ŝ·m̂)m̂` normalised, `g = 1` iff `ŝ·m̂ > 0`, `pow+` never taking a
//! power of a non-positive base, and the guards: a zero normal, a light at the point or
//! a zero `r` contribute nothing beyond ambient. Point and directional lights have
//! `att = 1` (no attenuation terms exist yet).

use crate::extract::{LightF64, MaterialF64, ViewF64};
use glam::DVec3;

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

/// The unclamped intensity at world point `p` with (not necessarily unit) normal `normal`.
pub fn shade(
    p: DVec3,
    normal: DVec3,
    material: &MaterialF64,
    ambient: DVec3,
    lights: &[LightF64],
    view: &ViewF64,
) -> DVec3 {
    let mut color = ambient * material.ambient;
    let Some(m) = normal.try_normalize() else {
        return color;
    };
    let v = view.view_vector(p);
    for light in lights {
        let (s, intensity) = match *light {
            LightF64::Directional {
                direction,
                intensity,
            } => (-direction, intensity),
            LightF64::Point {
                position,
                intensity,
            } => match (position - p).try_normalize() {
                Some(s) => (s, intensity),
                None => continue,
            },
        };
        let sm = s.dot(m);
        let diffuse = (intensity * material.diffuse * sm).max(DVec3::ZERO);
        let mut specular = DVec3::ZERO;
        if sm > 0.0
            && let Some(r) = (-s + 2.0 * sm * m).try_normalize()
        {
            specular = intensity * material.specular * pow_plus(r.dot(v), material.shininess);
        }
        color += diffuse + specular;
    }
    color
}

#[cfg(test)]
mod tests {
    use super::*;
    use lucent_scene::Shading;

    fn view() -> ViewF64 {
        ViewF64 {
            view_projection: glam::DMat4::IDENTITY,
            position: DVec3::new(0.0, 0.0, 5.0),
            forward: DVec3::NEG_Z,
            orthographic: true,
        }
    }

    fn material() -> MaterialF64 {
        MaterialF64 {
            ambient: DVec3::splat(0.5),
            diffuse: DVec3::ONE,
            specular: DVec3::ONE,
            shininess: 10.0,
            shading: Shading::Phong,
            blend: None,
            two_sided: false,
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
