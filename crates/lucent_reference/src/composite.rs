//! Per-pixel compositing of collected blended fragments: the exact answer, and the
//! two transparency modes that order per fragment rather than per draw.
//!
//! - **Exact** (`Snapshot::exact`): every fragment, back to front by depth (reversed-Z:
//!   smaller is farther; ties in draw order), each with its alpha mode's equation, in
//!   f64 over the clamped opaque colour, clamped to [0, 1] after each step as the target
//!   would, quantised once at the end. The truth every mode is measured against.
//! - **`DepthPeeling { layers: K }`**: what the GPU's peeling computes — the fragments
//!   at the K nearest distinct depths of the pixel (a layer is every fragment at one
//!   depth), blended back to front (ties in draw order) with each step stored in the
//!   8-bit target, as the GPU blends each layer into it; farther fragments are dropped.
//! - **`WeightedBlended`**: McGuire & Bavoil's equations (see
//!   `lucent_scene::TransparencyMode::WeightedBlended`) over the `Blend` and
//!   `Premultiplied` fragments — `A = Σ w·c̃`, `B = Σ w·α`, `R = Π (1 − α)` with `c̃`
//!   the premultiplied colour and `w = α · max(10⁻², 3·10³ · z³)`, `z` the reversed-Z
//!   depth —, composited once as `dst ← (1 − R)·A/B + R·dst`, the alpha likewise with
//!   `Σ w·α·v` for `A` (`v`: α for `Blend`, 1 for `Premultiplied`, what each equation
//!   blends into the target's alpha), stored (the alpha in two steps, `R·alpha` then
//!   `+ (1 − R)·V/B`, as the GPU's two composite draws store it); then the `Add` and
//!   `Multiply` fragments in draw order, each step stored.

use crate::encoding::TargetEncoding;
use crate::extract::Snapshot;
use lucent_scene::{AlphaMode, TransparencyMode};

/// A blended fragment kept for compositing: its depth, clamped RGBA, equation and draw
/// (the tie-break).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Fragment {
    pub z: f64,
    pub src: [f64; 4],
    pub mode: AlphaMode,
    pub draw: u32,
}

/// `mode`'s equation (see `lucent_scene::AlphaMode`) for one channel (`is_alpha`: the
/// alpha channel, which Multiply keeps); `alpha` is the source's.
pub(crate) fn blend(mode: AlphaMode, alpha: f64, s: f64, d: f64, is_alpha: bool) -> f64 {
    match mode {
        AlphaMode::Premultiplied => s + (1.0 - alpha) * d,
        AlphaMode::Add => alpha * s + d,
        AlphaMode::Multiply if is_alpha => d,
        AlphaMode::Multiply => s * d,
        _ => alpha * s + (1.0 - alpha) * d,
    }
}

/// McGuire & Bavoil's depth weight (their eq. 10) of a fragment at reversed-Z depth `z`
/// with alpha `alpha`.
pub fn weight(z: f64, alpha: f64) -> f64 {
    alpha * (3e3 * z * z * z).max(1e-2)
}

/// The colour of a pixel whose opaque colour is `opaque` once its `fragments` are
/// composited as the snapshot's mode (or the exact answer) says.
pub(crate) fn resolve(s: &Snapshot, fragments: &mut [Fragment], opaque: [f64; 4]) -> [f64; 4] {
    // Back to front; ties in draw order (a stable sort keeps rasterisation order
    // within a draw).
    fragments.sort_by(|a, b| a.z.total_cmp(&b.z).then(a.draw.cmp(&b.draw)));
    let stored = |c: usize, v: f64| s.output.stored(v, c == 3);
    let over = |f: &Fragment, dst: [f64; 4]| -> [f64; 4] {
        std::array::from_fn(|c| blend(f.mode, f.src[3], f.src[c], dst[c], c == 3))
    };
    if s.exact {
        // The target holds the clamped opaque result (SPEC §1).
        let mut color = opaque.map(|v| v.clamp(0.0, 1.0));
        for f in fragments.iter() {
            color = over(f, color).map(|v| v.clamp(0.0, 1.0));
        }
        return color;
    }
    let mut color: [f64; 4] = std::array::from_fn(|c| stored(c, opaque[c]));
    match s.transparency {
        TransparencyMode::DepthPeeling { layers } => {
            // The depth of the K-th nearest distinct depth: fragments at or nearer it.
            let mut depths: Vec<f64> = fragments.iter().map(|f| f.z).collect();
            depths.dedup();
            let keep = depths.len().saturating_sub(layers as usize);
            let cutoff = depths.get(keep).copied().unwrap_or(f64::INFINITY);
            for f in fragments.iter().filter(|f| f.z >= cutoff) {
                let next = over(f, color);
                color = std::array::from_fn(|c| stored(c, next[c]));
            }
        }
        TransparencyMode::WeightedBlended => {
            // A: Σ w·c̃ per channel, with Σ w·α·v as its alpha (v: what the equation
            // blends into the target's alpha); B = Σ w·α; R = Π (1 − α).
            let (mut a, mut b, mut r) = ([0.0f64; 4], 0.0f64, 1.0f64);
            let mut any = false;
            for f in fragments.iter().filter(|f| f.mode.is_order_dependent()) {
                let alpha = f.src[3];
                let premultiplied = match f.mode {
                    AlphaMode::Premultiplied => [f.src[0], f.src[1], f.src[2], 1.0],
                    _ => [f.src[0] * alpha, f.src[1] * alpha, f.src[2] * alpha, alpha],
                };
                let w = weight(f.z, alpha);
                for c in 0..3 {
                    a[c] += w * premultiplied[c];
                }
                a[3] += w * alpha * premultiplied[3];
                b += w * alpha;
                r *= 1.0 - alpha;
                any = true;
            }
            if any && r < 1.0 {
                let coverage = 1.0 - r;
                let alpha_before = color[3];
                color = std::array::from_fn(|c| {
                    stored(c, coverage * a[c] / b.max(1e-5) + r * color[c])
                });
                // The GPU writes the alpha in two draws, `R·alpha` then `+ (1 − R)·V/B`,
                // each stored in the target.
                let scaled = stored(3, r * alpha_before);
                color[3] = stored(3, scaled + coverage * a[3] / b.max(1e-5));
            }
            // Order independent themselves: drawn after, in draw order.
            let mut rest: Vec<&Fragment> = fragments
                .iter()
                .filter(|f| !f.mode.is_order_dependent())
                .collect();
            rest.sort_by_key(|f| f.draw);
            for f in rest {
                let next = over(f, color);
                color = std::array::from_fn(|c| stored(c, next[c]));
            }
        }
        // Only the two modes above collect fragments without `exact`.
        _ => {}
    }
    color
}
