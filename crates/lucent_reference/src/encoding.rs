//! The 8-bit colour target: what storing a linear value does to it, per output
//! encoding (SPEC §1, §6). Both the per-draw blending of `raster` and the per-fragment
//! composites of `composite` store through it.

use lucent_scene::{OutputEncoding, linear_to_srgb, srgb_to_linear};

/// `round(255 · clamp(v, 0, 1))`: SPEC §1's 8-bit encoding.
pub fn to_unorm8(v: f64) -> u8 {
    (255.0 * v.clamp(0.0, 1.0)).round() as u8
}

/// What the 8-bit target does with a linear value, per output encoding (SPEC §6).
pub(crate) trait TargetEncoding {
    /// The byte stored for linear `v` (alpha is never sRGB-encoded).
    fn encode(&self, v: f64, alpha: bool) -> u8;
    /// The linear value a later blend reads back after storing `v`.
    fn stored(&self, v: f64, alpha: bool) -> f64;
    /// The linear value a blend (or a view that loads) reads from a stored byte.
    fn decode(&self, byte: u8, alpha: bool) -> f64;
    /// [`TargetEncoding::decode`] of a whole RGBA pixel.
    fn decode_pixel(&self, pixel: [u8; 4]) -> [f64; 4] {
        std::array::from_fn(|c| self.decode(pixel[c], c == 3))
    }
}

impl TargetEncoding for OutputEncoding {
    fn encode(&self, v: f64, alpha: bool) -> u8 {
        match self {
            OutputEncoding::Srgb if !alpha => to_unorm8(linear_to_srgb(v.clamp(0.0, 1.0))),
            _ => to_unorm8(v),
        }
    }

    fn stored(&self, v: f64, alpha: bool) -> f64 {
        self.decode(self.encode(v, alpha), alpha)
    }

    fn decode(&self, byte: u8, alpha: bool) -> f64 {
        let v = byte as f64 / 255.0;
        match self {
            OutputEncoding::Srgb if !alpha => srgb_to_linear(v),
            _ => v,
        }
    }
}
