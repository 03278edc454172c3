//! A frame of several views (SPEC §11): the first view clears the frame's image, a
//! view that does not clear starts from that image under its rectangle, and every view
//! is copied into the image once drawn.

use crate::error::{RenderError, missing};
use crate::gpu::RenderDevice;
use crate::phase::record::FrameEncoder;
use crate::view::frame::PreparedView;
use crate::view::frame::ViewSelect;
use crate::view::select::FrameTarget;
use crate::view::target::Target;
use bevy_ecs::prelude::*;
use lucent_scene::ClearColor;

/// The clear colour as wgpu takes it (linear values; an sRGB target encodes them).
pub(crate) fn clear_color(clear: Option<&ClearColor>) -> wgpu::Color {
    let c = clear.map_or(ClearColor::default().0, |c| c.0);
    wgpu::Color {
        r: c.x as f64,
        g: c.y as f64,
        b: c.z as f64,
        a: c.w as f64,
    }
}

/// A rectangle's origin and extent as wgpu copies take them.
fn copy_of(texture: &wgpu::Texture, x: u32, y: u32) -> wgpu::TexelCopyTextureInfo<'_> {
    wgpu::TexelCopyTextureInfo {
        texture,
        mip_level: 0,
        origin: wgpu::Origin3d { x, y, z: 0 },
        aspect: wgpu::TextureAspect::All,
    }
}

/// Before a view's opaque pass: the first view clears the frame's image to the clear
/// colour; a view that does not clear copies the image under its rectangle into its
/// colour target, which the opaque pass then loads.
pub(crate) fn begin_view(
    select: Option<Res<ViewSelect>>,
    (view, clear): (Res<PreparedView>, Option<Res<ClearColor>>),
    (frame, target): (Res<FrameTarget>, Res<Target>),
    device: Res<RenderDevice>,
    (mut encoder, mut stats): (ResMut<FrameEncoder>, ResMut<crate::stats::FrameStats>),
) -> Result<(), RenderError> {
    let Some(select) = select else {
        return Ok(());
    };
    let image = frame
        .target
        .as_ref()
        .ok_or_else(|| missing("frame image"))?;
    let encoder = encoder.get(&device.0.device);
    if select.first {
        let color = [Some(crate::gpu::texture::color_attachment(
            &image.color_view,
            None,
            wgpu::LoadOp::Clear(clear_color(clear.as_deref())),
        ))];
        drop(encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("clear frame image"),
            color_attachments: &color,
            ..Default::default()
        }));
        stats.passes_run.push("clear frame image");
    }
    if !view.get()?.loads {
        return Ok(());
    }
    let target = target.0.as_ref().ok_or_else(|| missing("target"))?;
    let rect = select.view.rect;
    copy_rect(
        encoder,
        (&image.color, rect.x, rect.y),
        (&target.color, 0, 0),
        rect,
    );
    Ok(())
}

/// Copies `rect`'s size from `from` at its corner to `to` at its corner.
fn copy_rect(
    encoder: &mut wgpu::CommandEncoder,
    (from, fx, fy): (&wgpu::Texture, u32, u32),
    (to, tx, ty): (&wgpu::Texture, u32, u32),
    rect: lucent_scene::PixelRect,
) {
    encoder.copy_texture_to_texture(copy_of(from, fx, fy), copy_of(to, tx, ty), extent(rect));
}

fn extent(rect: lucent_scene::PixelRect) -> wgpu::Extent3d {
    wgpu::Extent3d {
        width: rect.width,
        height: rect.height,
        depth_or_array_layers: 1,
    }
}

/// Copies the drawn view into the frame's image at its rectangle.
pub(crate) fn paste_view(
    select: Option<Res<ViewSelect>>,
    frame: Res<FrameTarget>,
    target: Res<Target>,
    device: Res<RenderDevice>,
    mut encoder: ResMut<FrameEncoder>,
    mut stats: ResMut<crate::stats::FrameStats>,
) -> Result<(), RenderError> {
    let Some(select) = select else {
        return Ok(());
    };
    let image = frame
        .target
        .as_ref()
        .ok_or_else(|| missing("frame image"))?;
    let target = target.0.as_ref().ok_or_else(|| missing("target"))?;
    let rect = select.view.rect;
    let to = (&image.color, rect.x, rect.y);
    copy_rect(
        encoder.get(&device.0.device),
        (&target.color, 0, 0),
        to,
        rect,
    );
    stats.passes_run.push("paste view");
    Ok(())
}
