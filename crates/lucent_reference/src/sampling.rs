//! Texture sampling exactly as `lucent_scene::Sampler` defines it: addressing per axis,
//! nearest or bilinear filtering within a level, the level of detail from the UV
//! differences across the pixel's 2×2 quad, nearest or linear mipmap selection, sRGB
//! texels decoded before filtering.

use glam::{DVec2, DVec4};
use lucent_scene::{AddressMode, ColorSpace, Filter, MipLevel, Texture, srgb_to_linear};

/// Maps an integer texel coordinate onto `0..n` by the addressing mode.
fn address(i: i64, n: i64, mode: AddressMode) -> i64 {
    match mode {
        AddressMode::Repeat => i.rem_euclid(n),
        AddressMode::ClampToEdge => i.clamp(0, n - 1),
        AddressMode::MirroredRepeat => {
            let m = i.rem_euclid(2 * n);
            if m < n { m } else { 2 * n - 1 - m }
        }
    }
}

/// One texel of `level`, decoded to linear RGBA (coordinates outside it addressed as
/// the texture's sampler says).
pub(crate) fn texel(texture: &Texture, level: &MipLevel, x: i64, y: i64) -> DVec4 {
    let sampler = texture.sampler();
    let (w, h) = (level.width as i64, level.height as i64);
    let (x, y) = (
        address(x, w, sampler.address_u),
        address(y, h, sampler.address_v),
    );
    let i = 4 * (y * w + x) as usize;
    let p = &level.rgba[i..i + 4];
    let unorm = |b: u8| b as f64 / 255.0;
    let rgb = |b: u8| match texture.color_space() {
        ColorSpace::Linear => unorm(b),
        ColorSpace::Srgb => srgb_to_linear(unorm(b)),
    };
    DVec4::new(rgb(p[0]), rgb(p[1]), rgb(p[2]), unorm(p[3]))
}

/// `level` sampled at `uv` with `filter`.
fn sample_level(texture: &Texture, level: &MipLevel, uv: DVec2, filter: Filter) -> DVec4 {
    let x = uv.x * level.width as f64;
    let y = uv.y * level.height as f64;
    match filter {
        Filter::Nearest => texel(texture, level, x.floor() as i64, y.floor() as i64),
        Filter::Linear => {
            let (x, y) = (x - 0.5, y - 0.5);
            let (x0, y0) = (x.floor(), y.floor());
            let (fx, fy) = (x - x0, y - y0);
            let (x0, y0) = (x0 as i64, y0 as i64);
            let t = |dx, dy| texel(texture, level, x0 + dx, y0 + dy);
            let top = t(0, 0).lerp(t(1, 0), fx);
            let bottom = t(0, 1).lerp(t(1, 1), fx);
            top.lerp(bottom, fy)
        }
    }
}

/// How `λ` is computed from the footprint `ρ`.
///
/// SPEC §6 asks for `log2 ρ`; Vulkan lets an implementation approximate it, and Mesa's
/// software rasterisers (llvmpipe, lavapipe: gallivm) do: they take `½ · fastlog2(ρ²)`
/// with `fastlog2(2^e · m) = e + (m − 1)` for `m ∈ [1, 2)`, a piecewise-linear `log2`
/// that is exact at powers of two and at most `½ · 0.0861 = 0.043` below it in between
/// (measured: `tests/sampling.rs::software_gpus_approximate_log2_for_the_level_of_detail`).
/// On a high-contrast minified texture that is up to 4/255 in a pixel, so the
/// comparison with those GPUs uses their rule; every other GPU is compared with the
/// exact one.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum LodRule {
    /// `λ = log2 ρ` (SPEC §6).
    #[default]
    Log2,
    /// Mesa gallivm's `λ = ½ · fastlog2(ρ²)`.
    MesaFastLog2,
}

impl LodRule {
    /// The rule a GPU adapter follows, from its name: `MesaFastLog2` for Mesa's
    /// llvmpipe and lavapipe (both report "llvmpipe"), `Log2` otherwise.
    pub fn for_adapter(name: &str) -> LodRule {
        if name.contains("llvmpipe") {
            LodRule::MesaFastLog2
        } else {
            LodRule::Log2
        }
    }

    /// `λ` for a footprint of `ρ` texels (`-∞` for `ρ = 0`).
    pub fn lambda(self, rho: f64) -> f64 {
        match self {
            LodRule::Log2 => rho.log2(),
            LodRule::MesaFastLog2 => {
                let squared = rho * rho;
                if !(squared > 0.0 && squared.is_finite()) {
                    return squared.log2() * 0.5;
                }
                let e = squared.log2().floor();
                let m = squared / e.exp2();
                // Rounding can leave m a hair outside [1, 2); fold it back.
                let (e, m) = if m >= 2.0 {
                    (e + 1.0, m / 2.0)
                } else if m < 1.0 {
                    (e - 1.0, m * 2.0)
                } else {
                    (e, m)
                };
                0.5 * (e + m - 1.0)
            }
        }
    }
}

/// The level of detail for UV differences `ddx`, `ddy` across a pixel's quad under
/// `rule` (`-∞` when the footprint is a point).
pub fn level_of_detail(texture: &Texture, ddx: DVec2, ddy: DVec2, rule: LodRule) -> f64 {
    let size = DVec2::new(texture.width() as f64, texture.height() as f64);
    let rho = (ddx * size).length().max((ddy * size).length());
    rule.lambda(rho)
}

/// Linear RGBA of `texture` at `uv` (`(0, 0)` top-left) for a pixel whose quad spans
/// UV differences `ddx` (one pixel right) and `ddy` (one pixel down).
pub fn sample(texture: &Texture, uv: DVec2, ddx: DVec2, ddy: DVec2, rule: LodRule) -> DVec4 {
    let sampler = texture.sampler();
    let levels = texture.levels();
    let lambda = level_of_detail(texture, ddx, ddy, rule);
    // NaN (a degenerate footprint) counts as magnification too.
    if lambda.is_nan() || lambda <= 0.0 {
        return sample_level(texture, &levels[0], uv, sampler.mag_filter);
    }
    let last = (levels.len() - 1) as f64;
    let filter = sampler.min_filter;
    match sampler.mipmap_filter {
        None => sample_level(texture, &levels[0], uv, filter),
        Some(Filter::Nearest) => {
            // Vulkan's nearest level: ⌈λ + ½⌉ − 1, i.e. round half down.
            let level = ((lambda + 0.5).ceil() - 1.0).clamp(0.0, last) as usize;
            sample_level(texture, &levels[level], uv, filter)
        }
        Some(Filter::Linear) => {
            let lambda = lambda.min(last);
            let lo = lambda.floor();
            let hi = (lo + 1.0).min(last);
            let a = sample_level(texture, &levels[lo as usize], uv, filter);
            let b = sample_level(texture, &levels[hi as usize], uv, filter);
            a.lerp(b, lambda - lo)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec2Swizzles;
    use lucent_scene::{Filter, Sampler};

    fn bilinear(texture: Texture) -> Texture {
        texture.with_sampler(Sampler::BILINEAR)
    }

    /// SPEC §6's level of detail held on the reference alone, against levels worked by
    /// hand (the GPU comparisons on Mesa's software GPUs use `MesaFastLog2`, so CI's
    /// adapters never meet the exact rule). A 4×4 texture whose only white texel is
    /// (0, 0): its chain holds, at texel (0, 0), 255, then the 2×2 box mean ¼ stored as
    /// 64, then the 1×1 mean of that level, 64 / 4 = 16. Sampling texel (0, 0)'s centre
    /// with nearest filtering in a level and linear filtering between levels gives
    /// `level(⌊λ⌋) + (level(⌊λ⌋ + 1) − level(⌊λ⌋)) · fract(λ)` with `λ = log2 ρ`.
    #[test]
    fn the_level_of_detail_is_log2_of_the_footprint_by_hand() {
        let mut rgba = vec![0u8; 64];
        rgba[..4].copy_from_slice(&[255; 4]);
        let sampler = Sampler {
            min_filter: Filter::Nearest,
            mag_filter: Filter::Nearest,
            mipmap_filter: Some(Filter::Linear),
            ..Sampler::default()
        };
        let t = Texture::new("dot", 4, 4, rgba)
            .unwrap()
            .with_sampler(sampler);
        let levels: Vec<f64> = t
            .levels()
            .iter()
            .map(|l| l.rgba[0] as f64 / 255.0)
            .collect();
        assert_eq!(levels, [1.0, 64.0 / 255.0, 16.0 / 255.0]);
        let uv = DVec2::splat(0.125);
        // A footprint of ρ texels: one pixel spans ρ/4 in UV along x (and y).
        let at = |rho: f64, rule| {
            let d = rho / 4.0;
            sample(&t, uv, DVec2::new(d, 0.0), DVec2::new(0.0, d), rule).x
        };
        // ρ = 2.5: λ = log2 2.5 = 1.3219…, between levels 1 and 2.
        let lambda = 2.5f64.log2();
        let want = levels[1] + (levels[2] - levels[1]) * (lambda - 1.0);
        assert!((at(2.5, LodRule::Log2) - want).abs() < 1e-12);
        // ρ = 1.5: λ = 0.585…, between levels 0 and 1.
        let lambda = 1.5f64.log2();
        let want = levels[0] + (levels[1] - levels[0]) * lambda;
        assert!((at(1.5, LodRule::Log2) - want).abs() < 1e-12);
        // ρ ≤ 1: magnification, level 0 only.
        assert_eq!(at(0.8, LodRule::Log2), 1.0);
        // An anisotropic footprint takes the larger side: 2.5 texels across, 1.5 down.
        let (dx, dy) = (DVec2::new(2.5 / 4.0, 0.0), DVec2::new(0.0, 1.5 / 4.0));
        let lambda = 2.5f64.log2();
        let want = levels[1] + (levels[2] - levels[1]) * (lambda - 1.0);
        assert!((sample(&t, uv, dx, dy, LodRule::Log2).x - want).abs() < 1e-12);
        // Mesa's rule differs where ρ² is no power of two: ½ · fastlog2(6.25) =
        // ½ · (2 + 0.5625) = 1.28125, not 1.3219…
        let want = levels[1] + (levels[2] - levels[1]) * 0.28125;
        assert!((at(2.5, LodRule::MesaFastLog2) - want).abs() < 1e-12);
    }

    #[test]
    fn texel_centres_return_texels_and_midpoints_mix_them() {
        // 2×1: black, white.
        let t = bilinear(Texture::new("t", 2, 1, vec![0, 0, 0, 255, 255, 255, 255, 255]).unwrap());
        let at = |u: f64, v: f64| {
            sample(
                &t,
                DVec2::new(u, v),
                DVec2::ZERO,
                DVec2::ZERO,
                LodRule::Log2,
            )
            .x
        };
        assert_eq!(at(0.25, 0.5), 0.0);
        assert_eq!(at(0.75, 0.5), 1.0);
        assert_eq!(at(0.5, 0.5), 0.5);
        // Repeat: u = 0 lies halfway between the last and the first texel.
        assert_eq!(at(0.0, 0.5), 0.5);
        assert_eq!(at(1.25, -3.5), 0.0);
    }

    #[test]
    fn addressing_modes_fold_coordinates_as_documented() {
        assert_eq!(address(-1, 4, AddressMode::Repeat), 3);
        assert_eq!(address(-1, 4, AddressMode::ClampToEdge), 0);
        assert_eq!(address(9, 4, AddressMode::ClampToEdge), 3);
        // Mirrored: 0 1 2 3 | 3 2 1 0 | 0 1 …, and −1 mirrors to 0.
        let mirrored: Vec<i64> = (-2..10)
            .map(|i| address(i, 4, AddressMode::MirroredRepeat))
            .collect();
        assert_eq!(mirrored, vec![1, 0, 0, 1, 2, 3, 3, 2, 1, 0, 0, 1]);
    }

    #[test]
    fn minification_walks_down_the_chain() {
        // 4×4 checker of black and white texels: level 0 alternates, level 2 is grey.
        let rgba: Vec<u8> = (0..16)
            .flat_map(|i| {
                let v = if (i % 4 + i / 4) % 2 == 0 { 0 } else { 255 };
                [v, v, v, 255]
            })
            .collect();
        let t = Texture::new("checker", 4, 4, rgba).unwrap();
        let uv = DVec2::new(0.125, 0.125); // centre of texel (0, 0): black
        // Footprint of one texel: λ = 0, magnified.
        let one = DVec2::new(0.25, 0.0);
        assert_eq!(sample(&t, uv, one, one.yx(), LodRule::Log2).x, 0.0);
        // Four texels per pixel: λ = 2, the 1×1 level, mid grey (128/255).
        let four = DVec2::new(1.0, 0.0);
        assert_eq!(
            sample(&t, uv, four, four.yx(), LodRule::Log2).x,
            128.0 / 255.0
        );
        // λ = 1.5: halfway between level 1 (2×2 of 128s) and level 2 (128).
        let level1 = t.levels()[1].rgba[0] as f64 / 255.0;
        let s = sample(
            &t,
            uv,
            DVec2::new(2f64.powf(1.5) / 4.0, 0.0),
            DVec2::ZERO,
            LodRule::Log2,
        )
        .x;
        assert!((s - (level1 + 128.0 / 255.0) / 2.0).abs() < 1e-12);
    }

    #[test]
    fn the_mesa_rule_is_exact_at_powers_of_two_and_at_most_0_043_below_log2() {
        let mut worst: f64 = 0.0;
        for i in 0..=4000 {
            let rho = 0.25 * (64f64).powf(i as f64 / 4000.0);
            let d = LodRule::Log2.lambda(rho) - LodRule::MesaFastLog2.lambda(rho);
            assert!(d >= -1e-12, "ρ = {rho}: above log2 by {}", -d);
            worst = worst.max(d);
        }
        // max over m of log2(m) − (m − 1) is at m = 1/ln 2: 0.0861, halved.
        assert!((worst - 0.5 * 0.086_071).abs() < 1e-4, "{worst}");
        for k in -2..6 {
            let rho = 2f64.powi(k);
            assert_eq!(LodRule::MesaFastLog2.lambda(rho), k as f64);
        }
    }

    #[test]
    fn srgb_texels_are_decoded_before_filtering() {
        let t = bilinear(
            Texture::with_color_space(
                "s",
                2,
                1,
                vec![0, 0, 0, 255, 188, 188, 188, 255],
                ColorSpace::Srgb,
            )
            .unwrap(),
        );
        let mid = sample(
            &t,
            DVec2::new(0.5, 0.5),
            DVec2::ZERO,
            DVec2::ZERO,
            LodRule::Log2,
        )
        .x;
        assert!((mid - srgb_to_linear(188.0 / 255.0) / 2.0).abs() < 1e-12);
    }
}
