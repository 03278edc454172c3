//! The texture formats of the frame's targets.

use lucent_scene::OutputEncoding;

/// Colour target format by default: linear 8-bit, no sRGB encoding (SPEC §1).
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// Depth target format: 32-bit float, used reversed-Z (1 at the near plane).
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// Weighted blended OIT's accumulation target: `Σ w·c̃` and `Σ w·α`.
pub const ACCUM_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

/// Weighted blended OIT's alpha-value accumulation target `Σ w·α·v` and its revealage
/// target `Π (1 − α)`.
pub const REVEALAGE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R16Float;

/// The colour target format for a camera's output encoding: `Rgba8Unorm`, or
/// `Rgba8UnormSrgb` for [`OutputEncoding::Srgb`] (blending on linear values, each
/// write encoded with the sRGB transfer function; SPEC §6).
pub fn color_format(output: OutputEncoding) -> wgpu::TextureFormat {
    match output {
        OutputEncoding::Linear => COLOR_FORMAT,
        OutputEncoding::Srgb => wgpu::TextureFormat::Rgba8UnormSrgb,
    }
}
