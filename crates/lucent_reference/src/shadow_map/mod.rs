//! SPEC §9's shadow-map model: the visibility a given [`ShadowSettings`] produces, in
//! `f64`, so a GPU image can be held to SPEC §5 against what its maps should give (and
//! to the exact answer of [`crate::shadow`] for the error).
//!
//! Each map of `lucent_scene::shadow_views` is rasterised at its texel centres
//! (`raster.rs`): every caster triangle (clipped to the map's depth range) covers the
//! centres inside it, its reversed-Z depth moved away from the light by its slope (the
//! shadow pass's slope-scaled bias), the nearest kept; `Mask` casters cut by their
//! alpha; closed undeformed casters (other than `Mask`) only with their faces turned
//! from the light in the depth maps, as the GPU draws them. Translucent casters give a
//! nearest-depth map and the product of the transmittances (every face) of those in
//! front of the opaque depth. A receiver's lookup then follows the shader step by step:
//! the normal offset, the cascade or face, the bilinear PCF taps and the comparisons.
//!
//! What the model cannot decide it says:
//! - a comparison whose depths lie within the rounding of each other, or within the
//!   latitude graphics APIs give the slope bias (`max(|∂z/∂x|, |∂z/∂y|)` to `|∇z|`);
//! - a texel centre within [`COVERAGE_AMBIGUITY`] of a caster's edge (of a boundary
//!   edge: covered or not; of an inner one: by either side, with its own bias);
//! - a `Mask` alpha within rounding of its cutoff;
//! - a lookup that the GPU's position error (its vertex snapping, its `f32`) could move
//!   across a texel border, a cascade split or a cube-face border, or whose filtered
//!   value it could move by more than 1/255.
//!
//! A fragment whose visibility one of these moves is [`ModelVisibility::uncertain`],
//! exempt like a coverage edge. Not modelled: the transmittance's 8-bit storage (up to
//! ±1/510 per pane, within SPEC §5's 2/255).

use crate::lights::LightF64;
use crate::shadow::Casters;
use crate::view::ViewF64;
use glam::{DVec2, DVec3};
use lucent_scene::shadow_views::{ShadowLayout, ShadowLayoutKind, ShadowMapView};
use lucent_scene::{ShadowBias, ShadowSettings};
use std::sync::Arc;

mod raster;

use raster::MapRaster;

/// How close (texels) a texel centre may lie to a caster's edge before its coverage is
/// open: a GPU snaps vertices to a sub-texel grid and rounds in `f32`.
pub const COVERAGE_AMBIGUITY: f64 = 1.0 / 64.0;

/// How much of a fragment's visibility the undecided comparisons may move before the
/// fragment is uncertain.
const VISIBILITY_AMBIGUITY: f64 = 1.0 / 512.0;

/// How much the filtered comparison may move as the lookup strays by the GPU's position
/// error before the fragment is uncertain (an error within SPEC §5's own 1/255).
const POSITION_AMBIGUITY: f64 = 1.0 / 255.0;

/// A fragment's visibility under the model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelVisibility {
    /// `V` (RGB in [0, 1]).
    pub v: DVec3,
    /// Whether rounding may move `V` by more than 1/512 (by more than 1/255 through
    /// the GPU's position error).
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
pub struct MapInputs<'a> {
    /// Every light.
    pub lights: &'a [LightF64],
    /// Per light, its shadow settings.
    pub shadows: &'a [Option<ShadowSettings>],
    /// Per shadow slot, its maps as the GPU fits them.
    pub layouts: &'a [ShadowLayout],
    /// The shadow-casting triangles.
    pub casters: &'a Arc<Casters>,
    /// The camera: cascades are chosen by view depth, and a pixel's world size bounds
    /// how far a GPU's interpolated position may stray.
    pub view: &'a ViewF64,
    /// The image's height in pixels.
    pub height: f64,
}

/// Every shadow slot's maps, rasterised once per snapshot.
#[derive(Debug)]
pub struct MapModel {
    slots: Vec<SlotModel>,
    casters: Arc<Casters>,
    view: ViewF64,
    height: f64,
}

/// How far (in pixels) a GPU's interpolated fragment position may lie from the exact
/// one: vertices snapped to 1/256 of a pixel move the interpolation plane by up to half
/// that; twice it.
const POSITION_SLACK_PIXELS: f64 = 1.0 / 256.0;

impl MapModel {
    /// The maps of every shadowed light of `s`.
    pub fn new(s: &MapInputs) -> Self {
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
            casters: s.casters.clone(),
            view: *s.view,
            height: s.height,
        }
    }

    /// `V` of shadow slot `k` at `p` with surface normal `normal` (either side), as the
    /// shader computes it from slot `k`'s maps; lit past the slots the model has.
    pub fn visibility(&self, k: usize, p: DVec3, normal: DVec3) -> ModelVisibility {
        let Some(slot) = self.slots.get(k) else {
            return CERTAIN_LIT;
        };
        let (eye, forward) = (self.view.position, self.view.forward);
        // How far the GPU's position may stray: its vertex snapping, and f32 rounding.
        let slack = POSITION_SLACK_PIXELS * self.view.pixel_size(p, self.height)
            + 2e-6 * (p - eye).length()
            + 1e-7;
        let layout = &slot.layout;
        let mut uncertain = false;
        let (index, to_light) = match slot.light {
            LightF64::Directional { direction, .. } => {
                let depth = (p - eye).dot(forward);
                let near_split = |split: f64| (depth - split).abs() <= slack + 1e-6 * split.abs();
                uncertain |= layout.splits.iter().any(|&split| near_split(split));
                let Some(index) = layout.select(p, eye, forward) else {
                    return ModelVisibility {
                        v: DVec3::ONE,
                        uncertain,
                    };
                };
                (index, -direction)
            }
            LightF64::Point { position, .. } | LightF64::Spot { position, .. } => {
                let d = p - position;
                if d.length_squared() <= 1e-12 {
                    return CERTAIN_LIT;
                }
                let index = layout.select(p, eye, forward).unwrap_or(0);
                if layout.kind == ShadowLayoutKind::Cube {
                    let mut a = d.abs().to_array();
                    a.sort_by(f64::total_cmp);
                    uncertain |= a[2] - a[1] <= 2.0 * slack + 1e-6 * a[2];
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
                p + n * (ShadowBias::auto_offset_texels(r, sine) * texel)
            }
        };
        let res = slot.settings.resolution as f64;
        let Some((st, z)) = project(view, q, res) else {
            return ModelVisibility {
                v: DVec3::ONE,
                uncertain,
            };
        };
        // The depth and texel position the GPU may compute instead.
        let along = if view.perspective {
            (q - view.origin).normalize_or_zero()
        } else {
            view.axis
        };
        let moved = project(view, q + along * slack, res).map_or(z, |(_, z)| z);
        let eps = map.rounding(z) + (moved - z).abs();
        let reach = 1e-3 + slack / texel.max(1e-300);
        let casters = &*self.casters;
        let lit = |x: i64, y: i64| -> (f64, f64) {
            match map.texel(casters, x, y) {
                None => (0.0, 1.0),
                Some(t) => compare(t.opaque, z, eps),
            }
        };
        let (lo, hi, moves) = if r == 0.0 {
            // One comparison at the texel holding st (either, on a border).
            let (mut a, mut b) = (1.0f64, 0.0f64);
            for (x, y) in nearest(st, reach) {
                let (l, h) = lit(x, y);
                a = a.min(l);
                b = b.max(h);
            }
            (a, b, 0.0)
        } else {
            pcf(st, r, reach, lit)
        };
        uncertain |= hi - lo > VISIBILITY_AMBIGUITY || moves > POSITION_AMBIGUITY;
        // Behind the nearest translucent caster at the centre texel: its transmittance.
        let mut through = DVec3::ONE;
        if hi > 0.0 {
            let mut first = true;
            for (x, y) in nearest(st, reach) {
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

/// `Pcf(k)`'s filtered comparison at `st`, `r = (k − 1)/2`: `2r × 2r` bilinear taps
/// (each over the 2 × 2 texels around it) one texel apart, as the shader takes
/// them, with `lit(x, y)` each texel's comparison as a range. Returns the range of the
/// average and how much moving `st` by `reach` texels may change it.
fn pcf(st: DVec2, r: f64, reach: f64, lit: impl Fn(i64, i64) -> (f64, f64)) -> (f64, f64, f64) {
    let (mut lo, mut hi, mut slope) = (0.0, 0.0, 0.0);
    let taps = 2 * r as i64;
    for dy in 0..taps {
        for dx in 0..taps {
            let at = st + DVec2::new(dx as f64, dy as f64) - DVec2::splat(r - 0.5);
            let base = at - DVec2::splat(0.5);
            let (i, f) = (base.floor(), base - base.floor());
            let texel = |ox: i64, oy: i64| lit(i.x as i64 + ox, i.y as i64 + oy);
            let [c00, c10, c01, c11] = [texel(0, 0), texel(1, 0), texel(0, 1), texel(1, 1)];
            for (c, w) in [
                (c00, (1.0 - f.x) * (1.0 - f.y)),
                (c10, f.x * (1.0 - f.y)),
                (c01, (1.0 - f.x) * f.y),
                (c11, f.x * f.y),
            ] {
                lo += w * c.0;
                hi += w * c.1;
            }
            // The bilinear value's gradient in st, from the texels' middle readings.
            let m = |c: (f64, f64)| 0.5 * (c.0 + c.1);
            let gx = (1.0 - f.y) * (m(c10) - m(c00)) + f.y * (m(c11) - m(c01));
            let gy = (1.0 - f.x) * (m(c01) - m(c00)) + f.x * (m(c11) - m(c10));
            slope += gx.abs() + gy.abs();
        }
    }
    let count = (taps * taps) as f64;
    (lo / count, hi / count, slope / count * reach)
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

/// The texels a nearest lookup at `st` may read: the one holding it, and its
/// neighbours across a border `st` lies within `reach` (texels) of.
fn nearest(st: DVec2, reach: f64) -> Vec<(i64, i64)> {
    let near = |v: f64| -> Vec<i64> {
        let i = v.floor();
        let f = v - i;
        let mut out = vec![i as i64];
        if f < reach {
            out.push(i as i64 - 1);
        }
        if f > 1.0 - reach {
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
