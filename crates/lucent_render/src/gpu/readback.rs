//! Reading GPU memory back: one map-and-wait ([`read_mapped`]) under every readback —
//! the frame's image, a window's surface, depth peeling's occlusion query.

use crate::error::RenderError;
use image::RgbaImage;

/// The row pitch a readback of a `width`-pixel, 4-byte-per-pixel texture needs: `4 ·
/// width` rounded up to wgpu's copy alignment.
pub fn padded_row(width: u32) -> u32 {
    let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    (4 * width).div_ceil(align) * align
}

/// Maps `buffer` (`MAP_READ`) for reading, waits until the GPU has finished every
/// submitted use of it, passes the mapped bytes to `read` and unmaps it again. A failed
/// wait or map is a [`RenderError::Readback`].
pub fn read_mapped<T>(
    device: &wgpu::Device,
    buffer: &wgpu::Buffer,
    read: impl FnOnce(&[u8]) -> T,
) -> Result<T, RenderError> {
    let slice = buffer.slice(..);
    let (sender, receiver) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |result| {
        let _ = sender.send(result);
    });
    let failed = |e: &dyn std::fmt::Display| RenderError::Readback(e.to_string());
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| failed(&e))?;
    receiver
        .recv()
        .map_err(|e| failed(&e))?
        .map_err(|e| failed(&e))?;
    let value = {
        let mapped = slice.get_mapped_range().map_err(|e| failed(&e))?;
        read(&mapped)
    };
    buffer.unmap();
    Ok(value)
}

/// Copies an 8-bit RGBA or BGRA `texture` (a render target, a window's surface texture
/// made with `COPY_SRC`) into `buffer` (`MAP_READ | COPY_DST`, `padded_row` ×
/// height bytes; see [`padded_row`]), waits, and returns it as RGBA (BGRA channels
/// swapped). Work submitted before is finished first (one queue).
pub fn read_texture_into(
    gpu: &super::GpuContext,
    texture: &wgpu::Texture,
    buffer: &wgpu::Buffer,
    padded_row: u32,
) -> Result<RgbaImage, RenderError> {
    let (width, height) = (texture.width(), texture.height());
    let mut encoder = gpu
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("readback"),
        });
    encoder.copy_texture_to_buffer(
        texture.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded_row),
                rows_per_image: Some(height),
            },
        },
        texture.size(),
    );
    gpu.queue.submit([encoder.finish()]);
    let row = (4 * width) as usize;
    let mut pixels = read_mapped(&gpu.device, buffer, |mapped| {
        let mut pixels = Vec::with_capacity(row * height as usize);
        for chunk in mapped
            .chunks_exact(padded_row as usize)
            .take(height as usize)
        {
            pixels.extend_from_slice(&chunk[..row]);
        }
        pixels
    })?;
    if matches!(
        texture.format().remove_srgb_suffix(),
        wgpu::TextureFormat::Bgra8Unorm
    ) {
        for px in pixels.chunks_exact_mut(4) {
            px.swap(0, 2);
        }
    }
    RgbaImage::from_raw(width, height, pixels)
        .ok_or_else(|| RenderError::Readback("pixel count does not match the image size".into()))
}
