//! SPEC §9's shadow-map model: the visibility a given [`ShadowSettings`] produces, in
//! `f64`, so a GPU image can be held to SPEC §5 against what its maps should give (and
//! to the exact answer of [`crate::shadow`] for the error).
//!
//! Each map of `lucent_scene::shadow_views` is rasterised at its texel centres: every
//! caster triangle (clipped to the map's depth range) covers the centres inside it, its
//! reversed-Z depth moved away from the light by its slope (the shadow pass's
//! slope-scaled bias), the nearest kept; `Mask` casters cut by their alpha, closed
//! undeformed opaque casters only with their faces turned from the light (as the GPU
//! draws them). Translucent casters give a nearest-depth map and the product of the
//! transmittances of those in front of the opaque depth. A receiver's lookup then
//! follows the shader step by step: the normal offset, the cascade or face, the
//! bilinear PCF taps and the comparisons.
//!
//! What the model cannot decide it says: a comparison whose depths lie within the
//! rounding of each other (or within the latitude graphics APIs give the slope bias,
//! `max(|∂z/∂x|, |∂z/∂y|)` to `|∇z|`), a texel centre within [`COVERAGE_AMBIGUITY`] of
//! a caster's edge, a `Mask` alpha within rounding of its cutoff, a nearest lookup on a
//! texel border, a cascade split or cube-face border: a fragment whose visibility one
//! of these moves is [`ModelVisibility::uncertain`], exempt like a coverage edge.

use crate::lights::LightF64;
use crate::shadow::Casters;
use glam::{DVec2, DVec3};
use lucent_scene::shadow_views::{ShadowLayout, ShadowLayoutKind, ShadowMapView};
use lucent_scene::{ShadowBias, ShadowSettings};

mod raster;

use raster::MapRaster;

/// How close (texels) a texel centre may lie to a caster's edge before its coverage is
/// open: a GPU snaps vertices to a sub-texel grid and rounds in `f32`.
pub const COVERAGE_AMBIGUITY: f64 = 1.0 / 64.0;

/// How much of a fragment's visibility the undecided comparisons may move before the
/// fragment is uncertain.
const VISIBILITY_AMBIGUITY: f64 = 1.0 / 512.0;

/// A fragment's visibility under the model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelVisibility {
    /// `V` (RGB in [0, 1]).
    pub v: DVec3,
    /// Whether rounding may move `V` by more than 1/512.
    pub uncertain: bool,
}

const CERTAIN_LIT: ModelVisibility = ModelVisibility {
    v: DVec3::ONE,
    uncertain: false,
};

/// A stored depth a comparison may read: anywhere in `[lo, hi]` (reversed-Z).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Stored {
    pub(crate) lo: f64,
    pub(crate) hi: f64,
}

/// What one texel of a map holds.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Texel {
    pub(crate) opaque: Stored,
    pub(crate) front: Stored,
    pub(crate) transmittance: DVec3,
    pub(crate) transmittance_sure: bool,
}

/// One shadowed light's maps.
#[derive(Debug)]
struct SlotModel {
    light: LightF64,
    settings: ShadowSettings,
    layout: ShadowLayout,
    maps: Vec<MapRaster>,
}

/// What the model is built from (a snapshot's lights, maps and casters).
#[derive(Clone, Copy, Debug)]
pub struct ShadowScene<'a> {
    /// Every light.
    pub lights: &'a [LightF64],
    /// Per light, its shadow settings.
    pub shadows: &'a [Option<ShadowSettings>],
    /// Per shadow slot, its maps as the GPU fits them.
    pub layouts: &'a [ShadowLayout],
    /// The shadow-casting triangles.
    pub casters: &'a Casters,
    /// The camera's position and unit view axis (cascades are chosen by view depth).
    pub eye: DVec3,
    /// See `eye`.
    pub forward: DVec3,
}

/// Every shadow slot's maps, rasterised once per snapshot.
#[derive(Debug, Default)]
pub struct MapModel {
    slots: Vec<SlotModel>,
    eye: DVec3,
    forward: DVec3,
}

impl MapModel {
    /// The maps of every shadowed light of `s`.
    pub fn new(s: &ShadowScene) -> Self {
        let lights = s.lights.iter().zip(s.shadows);
        let slots = lights
            .filter_map(|(l, settings)| Some((*l, (*settings)?)))
            .zip(s.layouts)
            .take(lucent_scene::MAX_SHADOWED_LIGHTS)
            .map(|((light, settings), layout)| SlotModel {
                light,
                settings,
                layout: layout.clone(),
                maps: layout
                    .views
                    .iter()
                    .map(|view| MapRaster::new(view, settings.resolution as usize, s.casters))
                    .collect(),
            })
            .collect();
        Self {
            slots,
            eye: s.eye,
            forward: s.forward,
        }
    }

    /// `V` of shadow slot `k` at `p` with surface normal `normal` (either side), as the
    /// shader computes it from slot `k`'s maps; lit past the slots the model has.
    pub fn visibility(
        &self,
        casters: &Casters,
        k: usize,
        p: DVec3,
        normal: DVec3,
    ) -> ModelVisibility {
        let Some(slot) = self.slots.get(k) else {
            return CERTAIN_LIT;
        };
        let layout = &slot.layout;
        let mut uncertain = false;
        let (index, to_light) = match slot.light {
            LightF64::Directional { direction, .. } => {
                let depth = (p - self.eye).dot(self.forward);
                let Some(index) = layout.select(p, self.eye, self.forward) else {
                    return CERTAIN_LIT;
                };
                uncertain |= layout
                    .splits
                    .iter()
                    .any(|&split| (depth - split).abs() <= 1e-6 * split.abs().max(1.0));
                (index, -direction)
            }
            LightF64::Point { position, .. } | LightF64::Spot { position, .. } => {
                let d = p - position;
                if d.length_squared() <= 1e-12 {
                    return CERTAIN_LIT;
                }
                let index = layout.select(p, self.eye, self.forward).unwrap_or(0);
                if layout.kind == ShadowLayoutKind::Cube {
                    let mut a = d.abs().to_array();
                    a.sort_by(f64::total_cmp);
                    uncertain |= a[2] - a[1] <= 1e-6 * a[2];
                }
                (index, -d.normalize())
            }
        };
        let view = &layout.views[index];
        let map = &slot.maps[index];
        let texel = view.texel_at(p);
        let mut n = normal.normalize_or_zero();
        if n.dot(to_light) < 0.0 {
            n = -n;
        }
        let r = slot.settings.filter.radius() as f64;
        let q = match slot.settings.bias {
            ShadowBias::Manual { depth, normal } => {
                p + (n * normal as f64 + to_light * depth as f64) * texel
            }
            ShadowBias::Auto => {
                let along = n.dot(view.axis).abs().min(1.0);
                let sine = (1.0 - along * along).max(0.0).sqrt();
                p + n * ((1.4143 * (r + 0.5) * sine + 0.5) * texel)
            }
        };
        let Some((st, z)) = project(view, q, slot.settings.resolution as f64) else {
            return ModelVisibility {
                v: DVec3::ONE,
                uncertain,
            };
        };
        let eps = map.rounding(z);
        let lit = |x: i64, y: i64| -> (f64, f64) {
            match map.texel(casters, x, y) {
                None => (0.0, 1.0),
                Some(t) => compare(t.opaque, z, eps),
            }
        };
        let (mut lo, mut hi) = (0.0, 0.0);
        if r == 0.0 {
            // One comparison at the texel holding st (either, on a border).
            let (mut a, mut b) = (1.0f64, 0.0f64);
            for (x, y) in nearest(st) {
                let (l, h) = lit(x, y);
                a = a.min(l);
                b = b.max(h);
            }
            (lo, hi) = (a, b);
        } else {
            let taps = 2 * r as i64;
            for dy in 0..taps {
                for dx in 0..taps {
                    let at = st + DVec2::new(dx as f64, dy as f64) - DVec2::splat(r - 0.5);
                    // The bilinear comparison: the 2 × 2 texels around `at`.
                    let base = at - DVec2::splat(0.5);
                    let (i, f) = (base.floor(), base - base.floor());
                    for (ox, oy, w) in [
                        (0, 0, (1.0 - f.x) * (1.0 - f.y)),
                        (1, 0, f.x * (1.0 - f.y)),
                        (0, 1, (1.0 - f.x) * f.y),
                        (1, 1, f.x * f.y),
                    ] {
                        if w == 0.0 {
                            continue;
                        }
                        let (a, b) = lit(i.x as i64 + ox, i.y as i64 + oy);
                        lo += w * a;
                        hi += w * b;
                    }
                }
            }
            let count = (taps * taps) as f64;
            lo /= count;
            hi /= count;
        }
        uncertain |= hi - lo > VISIBILITY_AMBIGUITY;
        // Behind the nearest translucent caster at the centre texel: its transmittance.
        let mut through = DVec3::ONE;
        if hi > 0.0 {
            let mut first = true;
            for (x, y) in nearest(st) {
                let Some(t) = map.texel(casters, x, y) else {
                    uncertain = true;
                    continue;
                };
                let (front_lo, front_hi) = compare(t.front, z, eps);
                let value = if front_lo == 1.0 {
                    DVec3::ONE
                } else {
                    t.transmittance
                };
                let open = front_lo != front_hi && t.transmittance != DVec3::ONE;
                if open || (!t.transmittance_sure && front_lo == 0.0) {
                    uncertain = true;
                }
                if first {
                    through = value;
                    first = false;
                } else if value != through {
                    uncertain = true;
                }
            }
        }
        ModelVisibility {
            v: through * (0.5 * (lo + hi)),
            uncertain,
        }
    }
}

/// The texel coordinates (clamped as the shader clamps them) and reversed-Z depth of
/// `q` in `view`; `None` behind the map or outside its depth range (lit).
fn project(view: &ShadowMapView, q: DVec3, res: f64) -> Option<(DVec2, f64)> {
    let c = view.view_projection * q.extend(1.0);
    if c.w <= 0.0 {
        return None;
    }
    let ndc = c.truncate() / c.w;
    if ndc.z > 1.0 || ndc.z < 0.0 {
        return None;
    }
    let st = (DVec2::new(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5) * res)
        .clamp(DVec2::ZERO, DVec2::splat(res - 0.5));
    Some((st, ndc.z))
}

/// The texels a nearest lookup at `st` may read: the one holding it, and its neighbour
/// across a border `st` lies within rounding of.
fn nearest(st: DVec2) -> Vec<(i64, i64)> {
    let near = |v: f64| -> Vec<i64> {
        let i = v.floor();
        let f = v - i;
        let mut out = vec![i as i64];
        if f < 1e-3 {
            out.push(i as i64 - 1);
        } else if f > 1.0 - 1e-3 {
            out.push(i as i64 + 1);
        }
        out
    };
    let (xs, ys) = (near(st.x), near(st.y));
    ys.iter()
        .flat_map(|&y| xs.iter().map(move |&x| (x, y)))
        .collect()
}

/// The comparison `receiver ≥ stored` (1 lit, 0 shadowed) as a range: `(0, 1)` where
/// the stored depth may lie on either side of the receiver's within `eps`.
pub(crate) fn compare(stored: Stored, z: f64, eps: f64) -> (f64, f64) {
    if z >= stored.hi + eps {
        (1.0, 1.0)
    } else if z < stored.lo - eps {
        (0.0, 0.0)
    } else {
        (0.0, 1.0)
    }
}
