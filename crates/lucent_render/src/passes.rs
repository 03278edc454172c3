//! The pass systems: opaque, transparent, and the readback that ends a frame.

use crate::RenderError;
use crate::graph::{
    DrawItem, FrameBindings, FrameEncoder, FrameOutput, FrameStats, MeshBuffers, ObjectBindings,
    OpaquePhase, Pipelines, RenderDevice, Target, TextureBindings, TransparentPhase, missing,
};
use crate::mesh_buffers::{GpuMeshes, MeshStream};
use crate::pipeline::{PipelineCache, PipelineKey};
use crate::target::RenderTarget;
use crate::textures::GpuTextures;
use bevy_ecs::prelude::*;
use bevy_ecs::system::SystemParam;
use image::RgbaImage;
use lucent_scene::ClearColor;

/// Records `items` into `pass`, switching pipelines only when the key changes.
/// Returns the number of pipeline switches.
fn record_draws(
    pass: &mut wgpu::RenderPass<'_>,
    items: &[DrawItem],
    pipelines: &PipelineCache,
    meshes: &GpuMeshes,
    objects: &ObjectBindings,
    textures: &GpuTextures,
) -> Result<usize, RenderError> {
    let object_group = objects
        .bind_group
        .as_ref()
        .ok_or_else(|| missing("object bind group"))?;
    let mut bound: Option<PipelineKey> = None;
    let mut bound_texture = None;
    let mut switches = 0;
    for item in items {
        if bound != Some(item.key) {
            let pipeline = pipelines
                .built(item.key)
                .ok_or_else(|| missing("pipeline"))?;
            pass.set_pipeline(pipeline);
            bound = Some(item.key);
            switches += 1;
        }
        if bound_texture != Some(item.texture) {
            let group = textures
                .group(item.texture)
                .ok_or_else(|| missing("texture"))?;
            pass.set_bind_group(2, group, &[]);
            bound_texture = Some(item.texture);
        }
        let offset = (item.slot as u64 * objects.stride) as u32;
        pass.set_bind_group(1, object_group, &[offset]);
        match meshes.stream(item.mesh, item.key.shading) {
            Some(MeshStream::Smooth(b)) => {
                pass.set_vertex_buffer(0, b.vertices.slice(..));
                pass.set_index_buffer(b.indices.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..b.index_count, 0, 0..1);
            }
            Some(MeshStream::Flat(b)) => {
                pass.set_vertex_buffer(0, b.vertices.slice(..));
                pass.draw(0..b.vertex_count, 0..1);
            }
            None => return Err(missing("mesh stream")),
        }
    }
    Ok(switches)
}

/// A render pass on the frame's colour and depth targets: cleared to `clear` (colour)
/// and 1 (depth), or loading what earlier passes drew when `clear` is `None`.
fn begin_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    target: &RenderTarget,
    label: &str,
    clear: Option<wgpu::Color>,
) -> wgpu::RenderPass<'e> {
    let (color_load, depth_load) = match clear {
        Some(color) => (wgpu::LoadOp::Clear(color), wgpu::LoadOp::Clear(1.0)),
        None => (wgpu::LoadOp::Load, wgpu::LoadOp::Load),
    };
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: &target.color_view,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load: color_load,
                store: wgpu::StoreOp::Store,
            },
        })],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: &target.depth_view,
            depth_ops: Some(wgpu::Operations {
                load: depth_load,
                store: wgpu::StoreOp::Store,
            }),
            stencil_ops: None,
        }),
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}

/// What every phase pass reads: targets, pipelines, GPU meshes and textures, the bind
/// groups, and the frame's encoder.
#[derive(SystemParam)]
pub(crate) struct PassResources<'w> {
    device: Res<'w, RenderDevice>,
    target: Res<'w, Target>,
    pipelines: Res<'w, Pipelines>,
    mesh_buffers: Res<'w, MeshBuffers>,
    textures: Res<'w, TextureBindings>,
    frame: Res<'w, FrameBindings>,
    objects: Res<'w, ObjectBindings>,
    encoder: ResMut<'w, FrameEncoder>,
}

impl PassResources<'_> {
    /// Records one pass drawing `items` (cleared to `clear`, or loading earlier passes
    /// when `None`); returns the number of pipeline switches.
    fn record(
        &mut self,
        label: &str,
        clear: Option<wgpu::Color>,
        items: &[DrawItem],
    ) -> Result<usize, RenderError> {
        let target = self.target.0.as_ref().ok_or_else(|| missing("target"))?;
        let frame_group = self
            .frame
            .bind_group
            .as_ref()
            .ok_or_else(|| missing("frame bind group"))?;
        let device = &self.device.0.device;
        let encoder = self.encoder.0.get_or_insert_with(|| {
            device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame"),
            })
        });
        let mut pass = begin_pass(encoder, target, label, clear);
        pass.set_bind_group(0, frame_group, &[]);
        record_draws(
            &mut pass,
            items,
            &self.pipelines.0,
            &self.mesh_buffers.0,
            &self.objects,
            &self.textures.0,
        )
    }
}

/// Clears the target and draws the opaque phase (depth `Less`, depth writes on).
pub(crate) fn opaque_pass(
    clear: Option<Res<ClearColor>>,
    phase: Res<OpaquePhase>,
    mut resources: PassResources,
    mut stats: ResMut<FrameStats>,
) -> Result<(), RenderError> {
    let c = clear.map(|c| c.0).unwrap_or(ClearColor::default().0);
    let clear = wgpu::Color {
        r: c.x as f64,
        g: c.y as f64,
        b: c.z as f64,
        a: c.w as f64,
    };
    stats.pipeline_switches = resources.record("opaque", Some(clear), &phase.0)?;
    stats.opaque_draws = phase.0.len();
    Ok(())
}

/// Blends the transparent phase over the opaque image, back to front, testing against
/// the opaque depth without writing it. No pass at all when nothing is transparent.
pub(crate) fn transparent_pass(
    phase: Res<TransparentPhase>,
    mut resources: PassResources,
    mut stats: ResMut<FrameStats>,
) -> Result<(), RenderError> {
    stats.transparent_draws = phase.0.len();
    if !phase.0.is_empty() {
        stats.pipeline_switches += resources.record("transparent", None, &phase.0)?;
    }
    Ok(())
}

pub(crate) fn readback(
    device: Res<RenderDevice>,
    target: Res<Target>,
    mut frame_encoder: ResMut<FrameEncoder>,
    mut output: ResMut<FrameOutput>,
) -> Result<(), RenderError> {
    let gpu = &device.0;
    let target = target
        .0
        .as_ref()
        .ok_or_else(|| RenderError::Readback("no render target".into()))?;
    let mut encoder = frame_encoder.0.take().unwrap_or_else(|| {
        gpu.device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame"),
            })
    });
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture: &target.color,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &target.readback,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(target.padded_row),
                rows_per_image: Some(target.height),
            },
        },
        wgpu::Extent3d {
            width: target.width,
            height: target.height,
            depth_or_array_layers: 1,
        },
    );
    gpu.queue.submit([encoder.finish()]);

    let slice = target.readback.slice(..);
    let (sender, receiver) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |result| {
        let _ = sender.send(result);
    });
    gpu.device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| RenderError::Readback(e.to_string()))?;
    receiver
        .recv()
        .map_err(|e| RenderError::Readback(e.to_string()))?
        .map_err(|e| RenderError::Readback(e.to_string()))?;
    let row = (4 * target.width) as usize;
    let mut pixels = Vec::with_capacity(row * target.height as usize);
    {
        let mapped = slice
            .get_mapped_range()
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        for chunk in mapped.chunks_exact(target.padded_row as usize) {
            pixels.extend_from_slice(&chunk[..row]);
        }
    }
    target.readback.unmap();
    let image = RgbaImage::from_raw(target.width, target.height, pixels)
        .ok_or_else(|| RenderError::Readback("pixel count does not match the image size".into()))?;
    output.0 = Some(image);
    Ok(())
}
