//! The offscreen colour and depth targets, the buffer the image is read back through,
//! and `prepare_target`, which keeps them at the frame's size, format and samples.

use super::frame::{FrameRequest, PreparedView};
use crate::error::RenderError;
use crate::gpu::formats::DEPTH_FORMAT;
use crate::gpu::readback::{padded_row, read_texture_into};
use crate::gpu::texture::{Attachment, color_attachment, depth_attachment};
use crate::gpu::{GpuContext, RenderDevice};
use crate::pipeline::Pipelines;
use bevy_ecs::prelude::*;
use image::RgbaImage;

pub(crate) struct RenderTarget {
    pub width: u32,
    pub height: u32,
    pub color: wgpu::Texture,
    pub color_view: wgpu::TextureView,
    pub depth_view: wgpu::TextureView,
    pub readback: wgpu::Buffer,
    /// Row pitch of `readback`: `4 · width` rounded up to wgpu's 256-byte copy alignment.
    pub padded_row: u32,
    /// Colour format (linear or sRGB-encoding 8-bit RGBA).
    pub format: wgpu::TextureFormat,
    /// Distinct per target made: what refers to its views (depth peeling's bind
    /// groups) is rebuilt when it changes.
    pub id: u64,
    /// Samples per pixel (1 or 4; `Camera::msaa`).
    pub samples: u32,
    /// With 4 samples: the multisampled colour the passes draw into, resolved into
    /// `color` by every pass.
    pub msaa_view: Option<wgpu::TextureView>,
}

impl RenderTarget {
    pub fn new(
        device: &wgpu::Device,
        width: u32,
        height: u32,
        format: wgpu::TextureFormat,
        samples: u32,
    ) -> Self {
        use wgpu::TextureUsages as U;
        let size = (width, height);
        // Sampled when a window presents it.
        // Copied into and out of in a frame of several views.
        let color_usage = U::RENDER_ATTACHMENT | U::COPY_SRC | U::COPY_DST | U::TEXTURE_BINDING;
        let color = Attachment::new(device, "color target", size, format, 1, color_usage);
        // Sampled by depth peeling's depth passes (single-sampled targets only:
        // peeling refuses multisampling).
        let depth_usage = if samples > 1 {
            U::RENDER_ATTACHMENT
        } else {
            U::RENDER_ATTACHMENT | U::TEXTURE_BINDING
        };
        let depth = Attachment::new(
            device,
            "depth target",
            size,
            DEPTH_FORMAT,
            samples,
            depth_usage,
        );
        let msaa_view = (samples > 1).then(|| {
            let label = "multisampled colour target";
            Attachment::new(device, label, size, format, samples, U::RENDER_ATTACHMENT).view
        });
        let padded_row = padded_row(width);
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: padded_row as u64 * height as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        Self {
            width,
            height,
            color_view: color.view,
            color: color.texture,
            depth_view: depth.view,
            readback,
            padded_row,
            format,
            samples,
            msaa_view,
            id: {
                static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
                NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
            },
        }
    }

    /// The colour attachment of a pass: the multisampled view resolving into `color`,
    /// or `color` itself.
    pub fn color_attachment(
        &self,
        load: wgpu::LoadOp<wgpu::Color>,
    ) -> wgpu::RenderPassColorAttachment<'_> {
        match &self.msaa_view {
            Some(msaa) => color_attachment(msaa, Some(&self.color_view), load),
            None => color_attachment(&self.color_view, None, load),
        }
    }

    /// The depth attachment of a pass on the frame's depth target.
    pub fn depth_attachment(
        &self,
        load: wgpu::LoadOp<f32>,
    ) -> wgpu::RenderPassDepthStencilAttachment<'_> {
        depth_attachment(&self.depth_view, load)
    }

    /// Copies the colour target of the last frame into an image (RGBA8, row 0 at the
    /// top), waiting for the GPU to finish it.
    pub fn read(&self, gpu: &GpuContext) -> Result<RgbaImage, RenderError> {
        read_texture_into(gpu, &self.color, &self.readback, self.padded_row)
    }
}

/// The frame's target, as a resource of the world being rendered.
#[derive(Resource, Default)]
pub(crate) struct Target(pub Option<RenderTarget>);

/// Keeps the target at the requested size (checked by `prepare_view`) and the view's
/// format and sample count (reused while they hold), and points the pipeline cache at
/// that format.
pub(crate) fn prepare_target(
    request: Res<FrameRequest>,
    select: Option<Res<super::frame::ViewSelect>>,
    device: Res<RenderDevice>,
    view: Res<PreparedView>,
    mut pipelines: ResMut<Pipelines>,
    mut target: ResMut<Target>,
) -> Result<(), RenderError> {
    let (width, height) = super::frame::view_size(&request, select.as_deref());
    let view = view.get()?;
    let (format, samples) = (view.format, view.samples);
    // Draws prepared for another format regroup on their own: the format is part of
    // what the queue stage compares from frame to frame.
    pipelines.0.set_color_format(format, samples);
    let reuse = target.0.as_ref().is_some_and(|t| {
        t.width == width && t.height == height && t.format == format && t.samples == samples
    });
    if !reuse {
        target.0 = Some(RenderTarget::new(
            &device.0.device,
            width,
            height,
            format,
            samples,
        ));
    }
    Ok(())
}
