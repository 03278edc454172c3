//! Images that modulate materials (with their samplers and mipmap chains), and the
//! store that shares them between entities.

use bevy_ecs::resource::Resource;
use std::path::Path;
use thiserror::Error;

/// A texture could not be made.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum TextureError {
    /// The image file could not be read.
    #[error("{path}: cannot read the image: {source}")]
    Io {
        /// The file, as displayed.
        path: String,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// The file's contents could not be decoded as an image.
    #[error("{path}: cannot decode the image: {source}")]
    Decode {
        /// The file, as displayed.
        path: String,
        /// The decoder's error.
        source: image::ImageError,
    },
    /// A dimension is zero, or the byte count is not `4 · width · height`.
    #[error("texture `{name}`: {width}×{height} with {bytes} bytes is not RGBA8 of that size")]
    Size {
        /// Name of the texture.
        name: String,
        /// Width given, in texels.
        width: u32,
        /// Height given, in texels.
        height: u32,
        /// Number of bytes given.
        bytes: usize,
    },
}

/// How texture coordinates outside [0, 1] map onto the image (per axis).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Deserialize)]
pub enum AddressMode {
    /// The image tiles (glTF `REPEAT`, the default).
    #[default]
    Repeat,
    /// The edge texels extend outwards (glTF `CLAMP_TO_EDGE`).
    ClampToEdge,
    /// The image tiles, every other copy mirrored (glTF `MIRRORED_REPEAT`).
    MirroredRepeat,
}

/// How texels are combined within one level, or how levels are combined.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Deserialize)]
pub enum Filter {
    /// The nearest texel (or level).
    Nearest,
    /// Bilinear between texel centres (or linear between levels); the default.
    #[default]
    Linear,
}

/// How a material samples a texture (SPEC §6).
///
/// Both renderers implement exactly this: level `k` has `max(1, w >> k) × max(1, h >> k)`
/// texels; `Nearest` picks the texel containing `(u·w_k, v·h_k)`, `Linear` mixes the
/// four around `(u·w_k − ½, v·h_k − ½)`, each integer texel coordinate mapped through
/// the [`AddressMode`]. The level of detail is `λ = log2 ρ`, where `ρ` is the larger of
/// the lengths, in level-0 texels, of the UV differences across the pixel's 2×2 quad in
/// `x` and in `y` (a GPU's derivatives). `λ ≤ 0` magnifies (level 0, `mag_filter`);
/// otherwise `min_filter` applies: at level 0 without mipmaps, at level `⌈λ + ½⌉ − 1`
/// (λ rounded half down) with `Nearest` mipmaps, or mixed linearly between levels `⌊λ⌋` and `⌊λ⌋ + 1` with `Linear`
/// mipmaps (trilinear), λ clamped to the last level.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Deserialize)]
#[serde(default)]
pub struct Sampler {
    /// Addressing along `u` (default: repeat).
    pub address_u: AddressMode,
    /// Addressing along `v` (default: repeat).
    pub address_v: AddressMode,
    /// Filter when magnified, `λ ≤ 0` (default: linear).
    pub mag_filter: Filter,
    /// Filter within a level when minified (default: linear).
    pub min_filter: Filter,
    /// Filter between mipmap levels; `None` samples level 0 only (default: linear).
    pub mipmap_filter: Option<Filter>,
}

impl Default for Sampler {
    fn default() -> Self {
        Self {
            address_u: AddressMode::Repeat,
            address_v: AddressMode::Repeat,
            mag_filter: Filter::Linear,
            min_filter: Filter::Linear,
            mipmap_filter: Some(Filter::Linear),
        }
    }
}

impl Sampler {
    /// Bilinear and repeating without mipmaps.
    pub const BILINEAR: Sampler = Sampler {
        address_u: AddressMode::Repeat,
        address_v: AddressMode::Repeat,
        mag_filter: Filter::Linear,
        min_filter: Filter::Linear,
        mipmap_filter: None,
    };
}

/// How the texel bytes encode colour (SPEC §6).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Deserialize)]
pub enum ColorSpace {
    /// Bytes divided by 255 are the linear values (the default, SPEC §1).
    #[default]
    Linear,
    /// RGB bytes are sRGB-encoded and decoded to linear per texel before filtering
    /// (glTF base colour and emissive textures); alpha is linear.
    Srgb,
}

/// The sRGB transfer function's inverse: an encoded value in [0, 1] to linear.
pub fn srgb_to_linear(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// The sRGB transfer function: a linear value in [0, 1] to its encoding.
pub fn linear_to_srgb(l: f64) -> f64 {
    if l <= 0.003_130_8 {
        l * 12.92
    } else {
        1.055 * l.powf(1.0 / 2.4) - 0.055
    }
}

/// One level of a texture's mipmap chain: RGBA8 texels, rows top to bottom.
#[derive(Clone, Debug, PartialEq)]
pub struct MipLevel {
    /// Width in texels, at least 1.
    pub width: u32,
    /// Height in texels, at least 1.
    pub height: u32,
    /// `4 · width · height` bytes in the texture's colour space.
    pub rgba: Vec<u8>,
}

/// An RGBA8 image, row 0 at the top, with its sampler, colour space and mipmap chain.
///
/// The chain is made once, at construction, so both renderers sample the very same
/// bytes: each level halves the previous one (`max(1, ⌊w/2⌋)`), every texel the mean of
/// the 2×2 texels above it (indices clamped to the level, so a side of 1 repeats its
/// texel and an odd side drops its last row or column), computed in linear space (sRGB
/// texels are decoded, averaged and encoded again) and rounded to 8 bits. The texture's
/// alpha multiplies the material's alpha (SPEC §6).
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    name: String,
    color_space: ColorSpace,
    sampler: Sampler,
    levels: Vec<MipLevel>,
}

impl Texture {
    /// Wraps RGBA8 bytes (`4 · width · height` of them, rows top to bottom) as a linear
    /// texture with the default (trilinear, repeating) sampler.
    pub fn new(
        name: impl Into<String>,
        width: u32,
        height: u32,
        rgba: Vec<u8>,
    ) -> Result<Self, TextureError> {
        Self::with_color_space(name, width, height, rgba, ColorSpace::Linear)
    }

    /// [`Texture::new`] with the given colour space.
    pub fn with_color_space(
        name: impl Into<String>,
        width: u32,
        height: u32,
        rgba: Vec<u8>,
        color_space: ColorSpace,
    ) -> Result<Self, TextureError> {
        let name = name.into();
        if width == 0 || height == 0 || rgba.len() as u64 != 4 * width as u64 * height as u64 {
            return Err(TextureError::Size {
                name,
                width,
                height,
                bytes: rgba.len(),
            });
        }
        let mut levels = vec![MipLevel {
            width,
            height,
            rgba,
        }];
        while let Some(next) = downsample(levels.last().expect("level 0"), color_space) {
            levels.push(next);
        }
        Ok(Self {
            name,
            color_space,
            sampler: Sampler::default(),
            levels,
        })
    }

    /// The same texture sampled with `sampler`.
    pub fn with_sampler(mut self, sampler: Sampler) -> Self {
        self.sampler = sampler;
        self
    }

    /// Reads and decodes an image file (any format `image` reads, PNG among them) under
    /// [`decode_image`]'s limits, as a linear texture.
    pub fn load(path: &Path) -> Result<Self, TextureError> {
        let shown = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|source| TextureError::Io {
            path: shown.clone(),
            source,
        })?;
        decode_image(&shown, &bytes, ColorSpace::Linear)
    }

    /// The name given at construction (the path, for a loaded file).
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Width in texels, at least 1.
    pub fn width(&self) -> u32 {
        self.levels[0].width
    }
    /// Height in texels (rows), at least 1.
    pub fn height(&self) -> u32 {
        self.levels[0].height
    }
    /// RGBA8 bytes of level 0, rows top to bottom.
    pub fn rgba(&self) -> &[u8] {
        &self.levels[0].rgba
    }
    /// The mipmap chain, level 0 first, down to 1×1.
    pub fn levels(&self) -> &[MipLevel] {
        &self.levels
    }
    /// How the bytes encode colour.
    pub fn color_space(&self) -> ColorSpace {
        self.color_space
    }
    /// How materials sample it.
    pub fn sampler(&self) -> Sampler {
        self.sampler
    }
}

/// The next level of the chain, or `None` after 1×1.
fn downsample(level: &MipLevel, space: ColorSpace) -> Option<MipLevel> {
    if level.width == 1 && level.height == 1 {
        return None;
    }
    let (w, h) = (level.width as usize, level.height as usize);
    let (nw, nh) = ((w / 2).max(1), (h / 2).max(1));
    let decode: [f64; 256] = std::array::from_fn(|b| match space {
        ColorSpace::Linear => b as f64 / 255.0,
        ColorSpace::Srgb => srgb_to_linear(b as f64 / 255.0),
    });
    let mut rgba = vec![0u8; 4 * nw * nh];
    for y in 0..nh {
        let ys = [(2 * y).min(h - 1), (2 * y + 1).min(h - 1)];
        for x in 0..nw {
            let xs = [(2 * x).min(w - 1), (2 * x + 1).min(w - 1)];
            for c in 0..4 {
                let mut sum = 0.0;
                for &sy in &ys {
                    for &sx in &xs {
                        let byte = level.rgba[4 * (sy * w + sx) + c] as usize;
                        sum += if c == 3 {
                            byte as f64 / 255.0
                        } else {
                            decode[byte]
                        };
                    }
                }
                let mean = sum / 4.0;
                let encoded = if c == 3 || space == ColorSpace::Linear {
                    mean
                } else {
                    linear_to_srgb(mean)
                };
                rgba[4 * (y * nw + x) + c] = (255.0 * encoded.clamp(0.0, 1.0)).round() as u8;
            }
        }
    }
    Some(MipLevel {
        width: nw as u32,
        height: nh as u32,
        rgba,
    })
}

/// Largest image side [`decode_image`] accepts, in pixels.
pub const MAX_IMAGE_SIDE: u32 = 16_384;
/// Most memory [`decode_image`] lets a decoder allocate, in bytes (1 GiB).
pub const MAX_IMAGE_ALLOC: u64 = 1 << 30;

/// The pixel size an encoded image declares, read from its header without decoding it
/// (so a budget can refuse it before any texel is allocated).
pub fn image_dimensions(name: &str, bytes: &[u8]) -> Result<(u32, u32), TextureError> {
    image::ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|source| TextureError::Io {
            path: name.to_string(),
            source,
        })?
        .into_dimensions()
        .map_err(|source| TextureError::Decode {
            path: name.to_string(),
            source,
        })
}

/// Decodes an encoded image (PNG, JPEG — baseline or progressive —, WebP — lossy or
/// lossless) under limits: at most [`MAX_IMAGE_SIDE`] pixels a side and
/// [`MAX_IMAGE_ALLOC`] bytes of decoder memory, so a file declaring 100000×100000
/// pixels is an error, not an out-of-memory kill. `name` appears in every error.
/// Grey-scale images are expanded to RGB and CMYK JPEGs converted to RGB by the decoder;
/// images without alpha get alpha 1; 16-bit channels are rounded to 8 bits.
pub fn decode_image(
    name: &str,
    bytes: &[u8],
    color_space: ColorSpace,
) -> Result<Texture, TextureError> {
    let (width, height, rgba) = decode_rgba8(name, bytes)?;
    Texture::with_color_space(name, width, height, rgba, color_space)
}

/// [`decode_image`]'s decoding alone: the width, height and RGBA8 texels (rows top to
/// bottom), under the same limits.
pub fn decode_rgba8(name: &str, bytes: &[u8]) -> Result<(u32, u32, Vec<u8>), TextureError> {
    let mut reader = image::ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|source| TextureError::Io {
            path: name.to_string(),
            source,
        })?;
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_IMAGE_SIDE);
    limits.max_image_height = Some(MAX_IMAGE_SIDE);
    limits.max_alloc = Some(MAX_IMAGE_ALLOC);
    reader.limits(limits);
    let image = reader.decode().map_err(|source| TextureError::Decode {
        path: name.to_string(),
        source,
    })?;
    let rgba = image.to_rgba8();
    let (width, height) = rgba.dimensions();
    Ok((width, height, rgba.into_raw()))
}

/// Which texture of the [`Textures`] store a material samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TextureHandle(pub u32);

/// The texture store: immutable once added, shared by handle (and by reference count,
/// so renderers and importers never copy texels).
#[derive(Resource, Default, Debug)]
pub struct Textures {
    textures: crate::slots::Slots<std::sync::Arc<Texture>>,
}

impl Textures {
    /// Stores `texture` and returns its handle; handles count up from 0.
    pub fn add(&mut self, texture: Texture) -> TextureHandle {
        self.add_shared(std::sync::Arc::new(texture))
    }

    /// Stores a texture shared with its owner (no copy) and returns its handle.
    pub fn add_shared(&mut self, texture: std::sync::Arc<Texture>) -> TextureHandle {
        TextureHandle(self.textures.push(texture))
    }

    /// The texture behind `handle`, or `None` if this store never issued it or it was
    /// removed.
    pub fn get(&self, handle: TextureHandle) -> Option<&Texture> {
        self.textures.get(handle.0).map(|t| &**t)
    }

    /// The texture behind `handle`, shared (a reference count, not a copy).
    pub fn shared(&self, handle: TextureHandle) -> Option<std::sync::Arc<Texture>> {
        self.textures.get(handle.0).cloned()
    }

    /// Removes the texture behind `handle` whether or not a material still reads it;
    /// see [`crate::remove_texture`] for the checked removal. Its handle is never
    /// issued again.
    pub fn remove(&mut self, handle: TextureHandle) -> Option<std::sync::Arc<Texture>> {
        self.textures.remove(handle.0)
    }

    /// Every stored texture's handle.
    pub fn handles(&self) -> impl Iterator<Item = TextureHandle> + '_ {
        self.textures.iter().map(|(i, _)| TextureHandle(i))
    }

    /// How many textures were ever removed: renderers free their copies when it
    /// changes.
    pub fn removals(&self) -> u64 {
        self.textures.removals()
    }

    /// Number of textures stored.
    pub fn len(&self) -> usize {
        self.textures.len()
    }

    /// Whether no texture is stored.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_chain_halves_down_to_one_texel_and_averages_in_linear_space() {
        // 4×2: left half black, right half white.
        let mut rgba = Vec::new();
        for _ in 0..2 {
            for x in 0..4 {
                let v = if x < 2 { 0 } else { 255 };
                rgba.extend([v, v, v, 255]);
            }
        }
        let linear = Texture::new("l", 4, 2, rgba.clone()).unwrap();
        let sizes: Vec<(u32, u32)> = linear
            .levels()
            .iter()
            .map(|l| (l.width, l.height))
            .collect();
        assert_eq!(sizes, vec![(4, 2), (2, 1), (1, 1)]);
        assert_eq!(
            linear.levels()[1].rgba,
            vec![0, 0, 0, 255, 255, 255, 255, 255]
        );
        // The mean of black and white is 0.5, 127.5 → 128 as a byte.
        assert_eq!(linear.levels()[2].rgba, vec![128, 128, 128, 255]);
        // In sRGB, linear 0.5 encodes as 1.055 · 0.5^(1/2.4) − 0.055 = 0.7354 → 188.
        let srgb = Texture::with_color_space("s", 4, 2, rgba, ColorSpace::Srgb).unwrap();
        assert_eq!(srgb.levels()[2].rgba, vec![188, 188, 188, 255]);
    }

    /// Odd and non-square sizes against a box filter written here: each side halves
    /// rounding down (at least 1); texel (x, y) of the next level is the mean of texels
    /// (2x, 2y), (2x + 1, 2y), (2x, 2y + 1), (2x + 1, 2y + 1) of the level above, an
    /// index past the edge taking the last row or column (so a 1-texel side averages
    /// its texel with itself, and an odd side's last texel is not sampled), in linear
    /// values for sRGB textures, alpha always linear, then rounded to 8 bits.
    #[test]
    fn odd_and_non_square_chains_are_the_box_filter_of_each_level() {
        fn next(level: &MipLevel, srgb: bool) -> MipLevel {
            let (w, h) = (level.width as usize, level.height as usize);
            let (nw, nh) = ((w / 2).max(1), (h / 2).max(1));
            let mut rgba = Vec::new();
            for y in 0..nh {
                for x in 0..nw {
                    for c in 0..4 {
                        let mut sum = 0.0;
                        for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                            let (sx, sy) = ((2 * x + dx).min(w - 1), (2 * y + dy).min(h - 1));
                            let v = level.rgba[4 * (sy * w + sx) + c] as f64 / 255.0;
                            sum += if srgb && c < 3 { srgb_to_linear(v) } else { v };
                        }
                        let mean = sum / 4.0;
                        let stored = if srgb && c < 3 {
                            linear_to_srgb(mean)
                        } else {
                            mean
                        };
                        rgba.push((stored * 255.0).round() as u8);
                    }
                }
            }
            MipLevel {
                width: nw as u32,
                height: nh as u32,
                rgba,
            }
        }
        for (w, h) in [(5, 3), (7, 1), (1, 6), (3, 3), (6, 5)] {
            // Distinct bytes per texel and channel, so a swapped or shifted index shows.
            let rgba: Vec<u8> = (0..4 * w * h)
                .map(|i| ((i * 37 + i / 4 * 11) % 256) as u8)
                .collect();
            for space in [ColorSpace::Linear, ColorSpace::Srgb] {
                let t = Texture::with_color_space("t", w, h, rgba.clone(), space).unwrap();
                let levels = t.levels();
                let mut want = vec![MipLevel {
                    width: w,
                    height: h,
                    rgba: rgba.clone(),
                }];
                while want.last().is_some_and(|l| l.width > 1 || l.height > 1) {
                    let level = next(want.last().unwrap(), space == ColorSpace::Srgb);
                    want.push(level);
                }
                let sizes: Vec<(u32, u32)> = levels.iter().map(|l| (l.width, l.height)).collect();
                let want_sizes: Vec<(u32, u32)> =
                    want.iter().map(|l| (l.width, l.height)).collect();
                assert_eq!(sizes, want_sizes, "{w}×{h} {space:?}");
                for (k, (got, want)) in levels.iter().zip(&want).enumerate() {
                    assert_eq!(got.rgba, want.rgba, "{w}×{h} {space:?} level {k}");
                }
            }
        }
    }

    #[test]
    fn transfer_functions_invert_each_other() {
        for i in 0..=255 {
            let c = i as f64 / 255.0;
            assert!((linear_to_srgb(srgb_to_linear(c)) - c).abs() < 1e-12);
        }
    }

    #[test]
    fn an_image_declaring_huge_dimensions_is_an_error_not_an_allocation() {
        // A PNG signature and an IHDR declaring 100000×100000 RGBA8 pixels (40 GB).
        let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
        let mut ihdr = b"IHDR".to_vec();
        ihdr.extend(100_000u32.to_be_bytes());
        ihdr.extend(100_000u32.to_be_bytes());
        ihdr.extend([8, 6, 0, 0, 0]);
        png.extend(13u32.to_be_bytes());
        png.extend(&ihdr);
        png.extend(crc32(&ihdr).to_be_bytes());
        let err = decode_image("huge.png", &png, ColorSpace::Linear).unwrap_err();
        let text = err.to_string();
        assert!(text.contains("huge.png"), "{text}");
    }

    fn crc32(bytes: &[u8]) -> u32 {
        let mut crc = !0u32;
        for &b in bytes {
            crc ^= b as u32;
            for _ in 0..8 {
                crc = if crc & 1 == 1 {
                    (crc >> 1) ^ 0xEDB8_8320
                } else {
                    crc >> 1
                };
            }
        }
        !crc
    }
}
