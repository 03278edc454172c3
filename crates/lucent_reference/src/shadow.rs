//! SPEC §9's exact visibility `V_i(p)`: the open segment from the shaded point to the
//! light (for a directional light, the ray against its direction) is cast in `f64`
//! against every triangle of every draw that casts shadows, front and back faces alike,
//! and the transmittances of the surfaces it crosses multiply: `0` for `Opaque`, `Mask`
//! by its cutoff (`0` where the alpha is at or above it, else `1`), `1 − α` for `Blend`
//! and `Premultiplied`, the surface colour for `Multiply`, `1` for `Add`. The alpha and
//! colour of a crossed surface are its material's times its vertices' (interpolated at
//! the hit) times its diffuse texture's, sampled at level 0 — the rule the GPU's shadow
//! pass follows.

use crate::draws::DrawF64;
use crate::lights::LightF64;
use crate::sampling::{LodRule, sample};
use glam::{DVec2, DVec3};
use lucent_scene::{AlphaMode, TextureSlot};

/// What one crossed surface lets through.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Transmit {
    Opaque,
    /// `(material α, cutoff)`.
    Mask(f64, f64),
    /// `1 − α` with the material's `α` (times vertex and texture alpha).
    Over(f64),
    /// The surface's colour.
    Multiply,
}

/// One shadow-casting draw in world space.
#[derive(Debug)]
pub(crate) struct Caster {
    pub(crate) transmit: Transmit,
    /// World-space box of its vertices.
    min: DVec3,
    max: DVec3,
    pub(crate) draw: DrawF64,
}

/// The triangles rays are cast against, built once per snapshot from its draws.
#[derive(Debug, Default)]
pub struct Casters {
    pub(crate) casters: Vec<Caster>,
}

/// Hits closer than this fraction of `1 + |p|` to the segment's ends are the receiver
/// itself (or the light): `p` lies on its own triangle up to `f64` rounding.
const SELF_HIT: f64 = 1e-9;

impl Casters {
    /// The draws that cast shadows (`casts_shadows`, and not `Add`: it transmits all).
    pub fn new(draws: &[DrawF64]) -> Self {
        let casters = draws
            .iter()
            .filter(|d| d.casts_shadows && !d.positions.is_empty())
            .filter_map(|d| {
                let transmit = match (d.material.mask, d.material.blend) {
                    (Some((alpha, cutoff)), _) => Transmit::Mask(alpha, cutoff),
                    (None, Some((_, AlphaMode::Add))) => return None,
                    (None, Some((_, AlphaMode::Multiply))) => Transmit::Multiply,
                    (None, Some((alpha, _))) => Transmit::Over(alpha),
                    (None, None) => Transmit::Opaque,
                };
                let min = d.positions.iter().fold(DVec3::INFINITY, |m, p| m.min(*p));
                let max = d
                    .positions
                    .iter()
                    .fold(DVec3::NEG_INFINITY, |m, p| m.max(*p));
                Some(Caster {
                    transmit,
                    min,
                    max,
                    draw: d.clone(),
                })
            })
            .collect();
        Self { casters }
    }

    /// Whether no draw casts a shadow.
    pub fn is_empty(&self) -> bool {
        self.casters.is_empty()
    }

    /// `V(p)` of `light` (RGB in [0, 1]).
    pub fn visibility(&self, p: DVec3, light: &LightF64) -> DVec3 {
        let eps = SELF_HIT * (1.0 + p.length());
        let (direction, t_max) = match *light {
            LightF64::Directional { direction, .. } => (-direction, f64::INFINITY),
            LightF64::Point { position, .. } | LightF64::Spot { position, .. } => {
                let d = position - p;
                let length = d.length();
                if length <= 2.0 * eps {
                    return DVec3::ONE;
                }
                (d / length, length - eps)
            }
        };
        let mut v = DVec3::ONE;
        for caster in &self.casters {
            if !slab(p, direction, caster.min, caster.max, t_max) {
                continue;
            }
            let d = &caster.draw;
            for tri in d.indices.chunks_exact(3) {
                let idx = [tri[0], tri[1], tri[2]].map(|i| i as usize);
                let Some((t, b1, b2)) = intersect(p, direction, idx.map(|i| d.positions[i])) else {
                    continue;
                };
                if t <= eps || t >= t_max {
                    continue;
                }
                v *= transmittance(caster, idx, [1.0 - b1 - b2, b1, b2]);
                if v == DVec3::ZERO {
                    return v;
                }
            }
        }
        v
    }
}

/// Whether the ray `p + t·d`, `0 ≤ t ≤ t_max`, meets the box (slab test, inclusive).
fn slab(p: DVec3, d: DVec3, min: DVec3, max: DVec3, t_max: f64) -> bool {
    let (mut lo, mut hi) = (0.0f64, t_max);
    for axis in 0..3 {
        let (o, dir) = (p[axis], d[axis]);
        if dir == 0.0 {
            if o < min[axis] || o > max[axis] {
                return false;
            }
            continue;
        }
        let (a, b) = ((min[axis] - o) / dir, (max[axis] - o) / dir);
        lo = lo.max(a.min(b));
        hi = hi.min(a.max(b));
        if lo > hi {
            return false;
        }
    }
    true
}

/// Möller–Trumbore, both faces: `(t, b1, b2)` with the hit at `p + t·d` and barycentric
/// weights `(1 − b1 − b2, b1, b2)` of the corners; `None` when the ray misses or is
/// parallel to the plane.
fn intersect(p: DVec3, d: DVec3, [a, b, c]: [DVec3; 3]) -> Option<(f64, f64, f64)> {
    let (e1, e2) = (b - a, c - a);
    let q = d.cross(e2);
    let det = e1.dot(q);
    if det == 0.0 {
        return None;
    }
    let inv = 1.0 / det;
    let s = p - a;
    let b1 = s.dot(q) * inv;
    if !(0.0..=1.0).contains(&b1) {
        return None;
    }
    let r = s.cross(e1);
    let b2 = d.dot(r) * inv;
    if b2 < 0.0 || b1 + b2 > 1.0 {
        return None;
    }
    Some((e2.dot(r) * inv, b1, b2))
}

/// The diffuse texel of `caster`'s triangle `idx` at barycentric weights `w` (white
/// without a texture), at level 0.
fn texel_at(caster: &Caster, idx: [usize; 3], w: [f64; 3]) -> glam::DVec4 {
    let d = &caster.draw;
    match &d.material.texture {
        None => glam::DVec4::ONE,
        Some(texture) => {
            let transform = d.material.maps.uv(TextureSlot::Diffuse);
            let set = if transform.set == 1 { &d.uvs1 } else { &d.uvs };
            let uv: DVec2 = w[0] * set[idx[0]] + w[1] * set[idx[1]] + w[2] * set[idx[2]];
            sample(
                texture,
                transform.point(uv),
                DVec2::ZERO,
                DVec2::ZERO,
                LodRule::Log2,
            )
        }
    }
}

/// The alpha of `caster`'s triangle `idx` at barycentric weights `w`: the material's
/// (`material_alpha`) times the vertices' times the diffuse texture's.
pub(crate) fn alpha_at(caster: &Caster, idx: [usize; 3], w: [f64; 3], material_alpha: f64) -> f64 {
    let d = &caster.draw;
    let vertex = w[0] * d.alphas[idx[0]] + w[1] * d.alphas[idx[1]] + w[2] * d.alphas[idx[2]];
    material_alpha * vertex * texel_at(caster, idx, w).w
}

/// The transmittance of `caster`'s triangle `idx` at barycentric weights `w`.
pub(crate) fn transmittance(caster: &Caster, idx: [usize; 3], w: [f64; 3]) -> DVec3 {
    let d = &caster.draw;
    match caster.transmit {
        Transmit::Opaque => DVec3::ZERO,
        Transmit::Mask(material_alpha, cutoff) => {
            if alpha_at(caster, idx, w, material_alpha) >= cutoff {
                DVec3::ZERO
            } else {
                DVec3::ONE
            }
        }
        Transmit::Over(material_alpha) => {
            DVec3::splat(1.0 - alpha_at(caster, idx, w, material_alpha).clamp(0.0, 1.0))
        }
        Transmit::Multiply => {
            let tint = w[0] * d.colors[idx[0]] + w[1] * d.colors[idx[1]] + w[2] * d.colors[idx[2]];
            (d.material.diffuse * tint * texel_at(caster, idx, w).truncate())
                .clamp(DVec3::ZERO, DVec3::ONE)
        }
    }
}

/// A pixel's exact shadow state (2 bits per shadow slot: 0 lit, 1 shadowed, 2 in
/// between) and the radius in pixels of SPEC §9's band its fragments need.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadowMark {
    /// The states of every slot (of the last opaque fragment, mixed with the blended
    /// ones over it).
    pub state: u32,
    /// How far (pixels, Chebyshev) from an edge of the exact state a shadow map may put
    /// it: 0 where no shadowed light reaches.
    pub radius: f32,
    /// The shadow-map model ([`crate::shadow_map`]) cannot decide a fragment's
    /// visibility: the pixel is in the band whatever its neighbours.
    pub undecided: bool,
}

/// What a pixel without shadowed light carries: lit, no band.
pub const UNSHADOWED: ShadowMark = ShadowMark {
    state: 0,
    radius: 0.0,
    undecided: false,
};

/// The widest band, in pixels.
pub const MAX_BAND: f64 = 64.0;

impl ShadowMark {
    /// This pixel's mark with a blended fragment's over it.
    pub fn layered(self, over: ShadowMark) -> ShadowMark {
        ShadowMark {
            state: self
                .state
                .wrapping_mul(0x9E37_79B9)
                .wrapping_add(over.state),
            radius: self.radius.max(over.radius),
            undecided: self.undecided || over.undecided,
        }
    }
}

/// A visibility's state: 0 lit, 1 shadowed, 2 in between.
pub(crate) fn quantise(v: DVec3) -> u32 {
    if v.min_element() >= 1.0 - 1e-9 {
        0
    } else if v.max_element() <= 1e-9 {
        1
    } else {
        2
    }
}

/// Pixels within their radius (Chebyshev, in pixels) of a pixel whose 8-neighbour has
/// another shadow state, and the undecided ones.
pub fn band(marks: &[ShadowMark], width: usize, height: usize) -> Vec<bool> {
    let far = u32::MAX / 2;
    let mut d = vec![far; marks.len()];
    if marks.iter().all(|m| m.radius == 0.0) {
        return marks.iter().map(|m| m.undecided).collect();
    }
    for y in 0..height {
        for x in 0..width {
            let i = y * width + x;
            let differs = (-1i64..=1).any(|dy| {
                (-1i64..=1).any(|dx| {
                    let (nx, ny) = (x as i64 + dx, y as i64 + dy);
                    nx >= 0
                        && ny >= 0
                        && (nx as usize) < width
                        && (ny as usize) < height
                        && marks[ny as usize * width + nx as usize].state != marks[i].state
                })
            });
            if differs {
                d[i] = 0;
            }
        }
    }
    // Chebyshev distance transform: a forward and a backward pass over 8-neighbours.
    let at = |x: usize, y: usize| y * width + x;
    for y in 0..height {
        for x in 0..width {
            let mut best = d[at(x, y)];
            if x > 0 {
                best = best.min(d[at(x - 1, y)] + 1);
            }
            if y > 0 {
                best = best.min(d[at(x, y - 1)] + 1);
                if x > 0 {
                    best = best.min(d[at(x - 1, y - 1)] + 1);
                }
                if x + 1 < width {
                    best = best.min(d[at(x + 1, y - 1)] + 1);
                }
            }
            d[at(x, y)] = best;
        }
    }
    for y in (0..height).rev() {
        for x in (0..width).rev() {
            let mut best = d[at(x, y)];
            if x + 1 < width {
                best = best.min(d[at(x + 1, y)] + 1);
            }
            if y + 1 < height {
                best = best.min(d[at(x, y + 1)] + 1);
                if x + 1 < width {
                    best = best.min(d[at(x + 1, y + 1)] + 1);
                }
                if x > 0 {
                    best = best.min(d[at(x - 1, y + 1)] + 1);
                }
            }
            d[at(x, y)] = best;
        }
    }
    marks
        .iter()
        .zip(&d)
        .map(|(m, &dist)| m.undecided || (m.radius > 0.0 && dist as f32 <= m.radius))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ray_meets_a_triangle_from_either_side_and_misses_beside_it() {
        let tri = [DVec3::ZERO, DVec3::X, DVec3::Y];
        let hit = intersect(DVec3::new(0.25, 0.25, 1.0), DVec3::NEG_Z, tri).unwrap();
        assert!((hit.0 - 1.0).abs() < 1e-15 && (hit.1 - 0.25).abs() < 1e-15);
        let back = intersect(DVec3::new(0.25, 0.25, -2.0), DVec3::Z, tri).unwrap();
        assert!((back.0 - 2.0).abs() < 1e-15);
        assert!(intersect(DVec3::new(0.75, 0.75, 1.0), DVec3::NEG_Z, tri).is_none());
        assert!(intersect(DVec3::new(0.25, 0.25, 1.0), DVec3::X, tri).is_none());
    }

    #[test]
    fn the_band_reaches_its_radius_from_a_state_edge() {
        // A 9 × 1 strip: lit on the left, shadowed from x = 5; radius 2 everywhere.
        let marks: Vec<ShadowMark> = (0..9)
            .map(|x| ShadowMark {
                state: u32::from(x >= 5),
                radius: 2.0,
                undecided: false,
            })
            .collect();
        let band = band(&marks, 9, 1);
        // Pixels 4 and 5 differ from a neighbour (distance 0); 2..=7 lie within 2.
        let want = [false, false, true, true, true, true, true, true, false];
        assert_eq!(band, want);
    }

    #[test]
    fn the_slab_test_bounds_the_segment() {
        let (min, max) = (DVec3::splat(-1.0), DVec3::splat(1.0));
        assert!(slab(
            DVec3::new(0.0, 0.0, 5.0),
            DVec3::NEG_Z,
            min,
            max,
            10.0
        ));
        assert!(!slab(
            DVec3::new(0.0, 0.0, 5.0),
            DVec3::NEG_Z,
            min,
            max,
            3.0
        ));
        assert!(!slab(DVec3::new(0.0, 0.0, 5.0), DVec3::Z, min, max, 10.0));
        assert!(!slab(
            DVec3::new(2.0, 0.0, 5.0),
            DVec3::NEG_Z,
            min,
            max,
            10.0
        ));
    }
}
