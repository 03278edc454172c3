//! Image comparison metrics: what `lucent diff` prints and what the accuracy tests
//! assert on.

use image::RgbaImage;
use std::fmt;

/// Metrics of one image against another (`expected` is the reference).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImageDiff {
    /// Width of both images, pixels.
    pub width: u32,
    /// Height of both images, pixels.
    pub height: u32,
    /// Share of pixels (0..=1) whose every channel (RGBA) is within 1/255.
    pub within_1: f64,
    /// Share of pixels whose every channel is within 2/255.
    pub within_2: f64,
    /// Largest difference of any channel of any pixel, in 1/255 steps.
    pub max_channel_diff: u8,
    /// Peak signal-to-noise ratio over RGB in dB; infinite for identical images.
    pub psnr: f64,
    /// Mean of NVIDIA's FLIP error map (0 = identical, 1 = maximally different) at its
    /// default 67 pixels per degree, computed on RGB.
    pub flip_mean: f32,
}

/// Two images cannot be compared.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("image sizes differ: {a_width}×{a_height} and {b_width}×{b_height}")]
pub struct SizeMismatch {
    /// Width of the first (expected) image.
    pub a_width: u32,
    /// Height of the first (expected) image.
    pub a_height: u32,
    /// Width of the second (actual) image.
    pub b_width: u32,
    /// Height of the second (actual) image.
    pub b_height: u32,
}

/// Largest channel difference of each pixel.
pub fn pixel_differences(expected: &RgbaImage, actual: &RgbaImage) -> Vec<u8> {
    expected
        .pixels()
        .zip(actual.pixels())
        .map(|(e, a)| (0..4).map(|c| e.0[c].abs_diff(a.0[c])).max().unwrap_or(0))
        .collect()
}

/// Compares `actual` with `expected`.
pub fn compare(expected: &RgbaImage, actual: &RgbaImage) -> Result<ImageDiff, SizeMismatch> {
    if expected.dimensions() != actual.dimensions() {
        return Err(SizeMismatch {
            a_width: expected.width(),
            a_height: expected.height(),
            b_width: actual.width(),
            b_height: actual.height(),
        });
    }
    let diffs = pixel_differences(expected, actual);
    let n = diffs.len().max(1) as f64;
    let within = |t: u8| diffs.iter().filter(|&&d| d <= t).count() as f64 / n;
    let mut squared = 0.0f64;
    for (e, a) in expected.pixels().zip(actual.pixels()) {
        for c in 0..3 {
            let d = e.0[c] as f64 - a.0[c] as f64;
            squared += d * d;
        }
    }
    let mse = squared / (3.0 * n);
    let psnr = if mse == 0.0 {
        f64::INFINITY
    } else {
        10.0 * (255.0f64 * 255.0 / mse).log10()
    };
    Ok(ImageDiff {
        width: expected.width(),
        height: expected.height(),
        within_1: within(1),
        within_2: within(2),
        max_channel_diff: diffs.iter().copied().max().unwrap_or(0),
        psnr,
        flip_mean: flip_mean(expected, actual),
    })
}

fn rgb_bytes(image: &RgbaImage) -> Vec<u8> {
    image
        .pixels()
        .flat_map(|p| [p.0[0], p.0[1], p.0[2]])
        .collect()
}

/// The mean of NVIDIA's FLIP error map of `actual` against `expected` (RGB, 67 pixels per
/// degree): 0 for identical images, up to 1.
pub fn flip_mean(expected: &RgbaImage, actual: &RgbaImage) -> f32 {
    let map = flip_map(expected, actual);
    if map.is_empty() {
        return 0.0;
    }
    map.iter().sum::<f32>() / map.len() as f32
}

/// NVIDIA's FLIP error per pixel (row-major, 0..=1) of `actual` against `expected`.
pub fn flip_map(expected: &RgbaImage, actual: &RgbaImage) -> Vec<f32> {
    let (w, h) = expected.dimensions();
    if w == 0 || h == 0 {
        return Vec::new();
    }
    let reference = nv_flip::FlipImageRgb8::with_data(w, h, &rgb_bytes(expected));
    let test = nv_flip::FlipImageRgb8::with_data(w, h, &rgb_bytes(actual));
    nv_flip::flip(reference, test, nv_flip::DEFAULT_PIXELS_PER_DEGREE).to_vec()
}

/// A visual difference: black where equal, brighter with the channel difference
/// (×32, saturating), red where it exceeds `highlight_over`.
pub fn difference_image(expected: &RgbaImage, actual: &RgbaImage, highlight_over: u8) -> RgbaImage {
    let mut out = RgbaImage::new(expected.width(), expected.height());
    for ((o, e), a) in out.pixels_mut().zip(expected.pixels()).zip(actual.pixels()) {
        let d = (0..4).map(|c| e.0[c].abs_diff(a.0[c])).max().unwrap_or(0);
        o.0 = if d > highlight_over {
            [255, 0, 0, 255]
        } else {
            let v = d.saturating_mul(32);
            [v, v, v, 255]
        };
    }
    out
}

impl fmt::Display for ImageDiff {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}×{}: within 1/255 {:.3}%, within 2/255 {:.3}%, max channel diff {}/255, PSNR {:.2} dB, FLIP mean {:.5}",
            self.width,
            self.height,
            self.within_1 * 100.0,
            self.within_2 * 100.0,
            self.max_channel_diff,
            self.psnr,
            self.flip_mean
        )
    }
}

/// Limits for [`ImageDiff`]; `None` means unchecked.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Thresholds {
    /// Largest allowed channel difference, in 1/255 steps.
    pub max_channel_diff: Option<u8>,
    /// Minimum share (0..=1) of pixels within 2/255.
    pub min_within_2: Option<f64>,
    /// Largest allowed FLIP mean.
    pub max_flip_mean: Option<f32>,
}

impl Thresholds {
    /// SPEC §5's share: at least 99.9 % of pixels within 2/255.
    pub const SPEC: Thresholds = Thresholds {
        max_channel_diff: None,
        min_within_2: Some(0.999),
        max_flip_mean: None,
    };

    /// Every limit `diff` breaks, in words; empty when it passes.
    pub fn violations(&self, diff: &ImageDiff) -> Vec<String> {
        let mut out = Vec::new();
        if let Some(max) = self.max_channel_diff
            && diff.max_channel_diff > max
        {
            out.push(format!(
                "max channel diff {}/255 > {max}/255",
                diff.max_channel_diff
            ));
        }
        if let Some(min) = self.min_within_2
            && diff.within_2 < min
        {
            out.push(format!(
                "{:.3}% of pixels within 2/255 < {:.3}%",
                diff.within_2 * 100.0,
                min * 100.0
            ));
        }
        if let Some(max) = self.max_flip_mean
            && diff.flip_mean > max
        {
            out.push(format!("FLIP mean {:.5} > {max}", diff.flip_mean));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identical_images_are_perfect() {
        let a = RgbaImage::from_pixel(8, 8, image::Rgba([10, 20, 30, 255]));
        let d = compare(&a, &a).unwrap();
        assert_eq!((d.within_1, d.within_2, d.max_channel_diff), (1.0, 1.0, 0));
        assert!(d.psnr.is_infinite());
        assert_eq!(d.flip_mean, 0.0);
        assert!(Thresholds::SPEC.violations(&d).is_empty());
    }

    #[test]
    fn metrics_count_what_they_say() {
        let a = RgbaImage::from_pixel(10, 10, image::Rgba([100, 100, 100, 255]));
        let mut b = a.clone();
        b.get_pixel_mut(0, 0).0 = [102, 100, 100, 255]; // within 2, not within 1
        b.get_pixel_mut(1, 0).0 = [100, 110, 100, 255]; // 10 away
        let d = compare(&a, &b).unwrap();
        assert_eq!(d.within_1, 0.98);
        assert_eq!(d.within_2, 0.99);
        assert_eq!(d.max_channel_diff, 10);
        // MSE = (4 + 100) / 300.
        let psnr = 10.0 * (65025.0f64 / (104.0 / 300.0)).log10();
        assert!((d.psnr - psnr).abs() < 1e-9);
        assert!(d.flip_mean > 0.0);
        let t = Thresholds {
            max_channel_diff: Some(8),
            ..Thresholds::SPEC
        };
        assert_eq!(t.violations(&d).len(), 2);
    }

    #[test]
    fn size_mismatch_is_an_error() {
        let a = RgbaImage::new(2, 2);
        let b = RgbaImage::new(3, 2);
        assert!(compare(&a, &b).is_err());
    }
}
