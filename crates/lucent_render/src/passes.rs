//! The pass systems (opaque, transparent), the submit that ends a frame, and the
//! readback that [`crate::Renderer::read_image`] runs on request.

use crate::RenderError;
use crate::mesh_buffers::{GpuMeshes, MeshStream};
use crate::pipeline::{Pass, PipelineCache, PipelineKey};
use crate::queue::DrawList;
use crate::resources::{
    DrawItem, FrameBindings, FrameEncoder, MeshBuffers, OpaquePhase, Pipelines, RenderDevice,
    Target, TextureBindings, TransparentPhase, missing,
};
use crate::stats::FrameStats;
use crate::target::RenderTarget;
use crate::textures::GpuTextures;
use crate::timing::GpuTimer;
use bevy_ecs::prelude::*;
use bevy_ecs::system::SystemParam;
use image::RgbaImage;
use lucent_scene::{ClearColor, MeshHandle};

/// What recording a list of draws did.
#[derive(Default)]
pub(crate) struct Recorded {
    switches: usize,
    instances: usize,
    triangles: u64,
}

/// Records `items` into `pass` (their instance ranges offset by `base` in the draw
/// list), setting the pipeline, texture and vertex buffers only when they change.
/// Records `items` (instances offset by `base` in the draw list) with each key's
/// pipeline for `kind`.
pub(crate) fn record_draws(
    pass: &mut wgpu::RenderPass<'_>,
    items: &[DrawItem],
    base: u32,
    kind: Pass,
    pipelines: &PipelineCache,
    meshes: &GpuMeshes,
    textures: &GpuTextures,
) -> Result<Recorded, RenderError> {
    let mut bound: Option<PipelineKey> = None;
    let mut bound_texture = None;
    let mut bound_mesh: Option<(MeshHandle, bool)> = None;
    let mut bound_deform: Option<MeshHandle> = None;
    let mut recorded = Recorded::default();
    for item in items {
        let key = item.key.in_pass(kind);
        if bound != Some(key) {
            let pipeline = pipelines.built(key).ok_or_else(|| missing("pipeline"))?;
            pass.set_pipeline(pipeline);
            bound = Some(key);
            recorded.switches += 1;
        }
        if bound_texture != Some(item.texture) {
            let group = textures
                .group(item.texture)
                .ok_or_else(|| missing("texture"))?;
            pass.set_bind_group(2, group, &[]);
            bound_texture = Some(item.texture);
        }
        let stream = meshes
            .stream(item.mesh, item.key.shading)
            .ok_or_else(|| missing("mesh stream"))?;
        let flat = matches!(stream, MeshStream::Flat(_));
        let instances = item.instances.start + base..item.instances.end + base;
        let count = item.instances.len();
        recorded.instances += count;
        let vertices = item.triangles.as_ref().map(|t| 3 * t.start..3 * t.end);
        recorded.triangles += match &item.triangles {
            Some(t) => t.len() as u64,
            None => stream.triangles(),
        } * count as u64;
        let rebind = bound_mesh != Some((item.mesh, flat));
        bound_mesh = Some((item.mesh, flat));
        if item.key.deformed() && bound_deform != Some(item.mesh) {
            let group = meshes
                .deform(item.mesh)
                .ok_or_else(|| missing("mesh deformation data"))?;
            pass.set_bind_group(3, group, &[]);
            bound_deform = Some(item.mesh);
        }
        match stream {
            MeshStream::Smooth(b) => {
                if rebind {
                    pass.set_vertex_buffer(0, b.vertices.slice(..));
                    pass.set_index_buffer(b.indices.slice(..), wgpu::IndexFormat::Uint32);
                }
                pass.draw_indexed(vertices.unwrap_or(0..b.index_count), 0, instances);
            }
            MeshStream::Flat(b) => {
                if rebind {
                    pass.set_vertex_buffer(0, b.vertices.slice(..));
                }
                pass.draw(vertices.unwrap_or(0..b.vertex_count), instances);
            }
        }
    }
    Ok(recorded)
}

/// A render pass on the frame's colour and depth targets: cleared to `clear` (colour)
/// and 0 (depth: the far plane under reversed-Z), or loading what earlier passes drew
/// when `clear` is `None`.
fn begin_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    target: &RenderTarget,
    label: &str,
    clear: Option<wgpu::Color>,
    timestamp_writes: Option<wgpu::RenderPassTimestampWrites<'_>>,
) -> wgpu::RenderPass<'e> {
    let (color_load, depth_load) = match clear {
        Some(color) => (wgpu::LoadOp::Clear(color), wgpu::LoadOp::Clear(0.0)),
        None => (wgpu::LoadOp::Load, wgpu::LoadOp::Load),
    };
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(target.color_attachment(color_load))],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: &target.depth_view,
            depth_ops: Some(wgpu::Operations {
                load: depth_load,
                store: wgpu::StoreOp::Store,
            }),
            stencil_ops: None,
        }),
        timestamp_writes,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}

/// What every phase pass reads: targets, pipelines, GPU meshes and textures, the bind
/// groups, and the frame's encoder.
#[derive(SystemParam)]
pub(crate) struct PassResources<'w> {
    pub device: Res<'w, RenderDevice>,
    pub target: Res<'w, Target>,
    pub pipelines: Res<'w, Pipelines>,
    pub mesh_buffers: Res<'w, MeshBuffers>,
    pub textures: Res<'w, TextureBindings>,
    pub frame: Res<'w, FrameBindings>,
    pub list: Res<'w, DrawList>,
    pub encoder: ResMut<'w, FrameEncoder>,
    pub stats: ResMut<'w, FrameStats>,
    pub timer: Option<ResMut<'w, GpuTimer>>,
}

/// Adds one recorded pass to the frame's statistics.
pub(crate) fn account(
    stats: &mut FrameStats,
    label: &'static str,
    draws: usize,
    recorded: Recorded,
) {
    stats.passes_run.push(label);
    stats.draws += draws;
    stats.instances += recorded.instances;
    stats.triangles += recorded.triangles;
    stats.pipeline_switches += recorded.switches;
}

/// What recording a pass needs besides the encoder, borrowed from [`PassResources`]:
/// the target, the frame's bind groups, the caches, the statistics and the timer.
pub(crate) struct PassParts<'a> {
    pub target: &'a RenderTarget,
    pub frame_group: &'a wgpu::BindGroup,
    pub instance_group: &'a wgpu::BindGroup,
    pub pipelines: &'a PipelineCache,
    pub meshes: &'a GpuMeshes,
    pub textures: &'a GpuTextures,
    pub stats: &'a mut FrameStats,
    pub timer: Option<&'a mut GpuTimer>,
}

impl PassParts<'_> {
    /// Records `items` for `kind` into `pass` (groups 0 and 1 set here) and adds what it
    /// drew to the statistics under `label`.
    pub(crate) fn draw(
        &mut self,
        pass: &mut wgpu::RenderPass<'_>,
        label: &'static str,
        items: &[DrawItem],
        base: u32,
        kind: Pass,
    ) -> Result<(), RenderError> {
        pass.set_bind_group(0, self.frame_group, &[]);
        pass.set_bind_group(1, self.instance_group, &[]);
        let recorded = record_draws(
            pass,
            items,
            base,
            kind,
            self.pipelines,
            self.meshes,
            self.textures,
        )?;
        account(self.stats, label, items.len(), recorded);
        Ok(())
    }
}

impl PassResources<'_> {
    /// Borrows what recording passes needs: [`PassParts`] and the frame's encoder (made
    /// on first use).
    pub(crate) fn parts(
        &mut self,
    ) -> Result<(PassParts<'_>, &mut wgpu::CommandEncoder), RenderError> {
        let device = &self.device.0.device;
        let encoder = self.encoder.0.get_or_insert_with(|| {
            device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame"),
            })
        });
        let parts = PassParts {
            target: self.target.0.as_ref().ok_or_else(|| missing("target"))?,
            frame_group: self
                .frame
                .bind_group
                .as_ref()
                .ok_or_else(|| missing("frame bind group"))?,
            instance_group: self
                .list
                .bind_group
                .as_ref()
                .ok_or_else(|| missing("instance bind group"))?,
            pipelines: &self.pipelines.0,
            meshes: &self.mesh_buffers.0,
            textures: &self.textures.0,
            stats: &mut self.stats,
            timer: self.timer.as_deref_mut(),
        };
        Ok((parts, encoder))
    }

    /// Records one pass drawing `items` (cleared to `clear`, or loading earlier passes
    /// when `None`) and adds what it drew to the frame's statistics.
    pub(crate) fn record(
        &mut self,
        label: &'static str,
        clear: Option<wgpu::Color>,
        items: &[DrawItem],
        base: u32,
    ) -> Result<(), RenderError> {
        let (mut parts, encoder) = self.parts()?;
        let writes = parts.timer.as_mut().and_then(|t| t.pass_writes(label));
        let mut pass = begin_pass(encoder, parts.target, label, clear, writes);
        parts.draw(&mut pass, label, items, base, Pass::Main)
    }
}

/// Clears the target and draws the opaque phase (depth `Greater`, reversed-Z, depth
/// writes on). It
/// always runs: with nothing opaque in view it is the frame's clear.
pub(crate) fn opaque_pass(
    clear: Option<Res<ClearColor>>,
    phase: Res<OpaquePhase>,
    mut resources: PassResources,
) -> Result<(), RenderError> {
    let c = clear.map(|c| c.0).unwrap_or(ClearColor::default().0);
    let clear = wgpu::Color {
        r: c.x as f64,
        g: c.y as f64,
        b: c.z as f64,
        a: c.w as f64,
    };
    resources.record("opaque", Some(clear), &phase.0, 0)
}

/// Blends the transparent phase over the opaque image, back to front, testing against
/// the opaque depth without writing it. No pass at all when nothing blended is visible.
pub(crate) fn transparent_pass(
    phase: Res<TransparentPhase>,
    instances: Res<crate::instances::Instances>,
    visibility: Res<crate::queue::Visibility>,
    mut oit: ResMut<crate::oit::OitTargets>,
    mut resources: PassResources,
) -> Result<(), RenderError> {
    if phase.0.is_empty() {
        let reason = if instances.blended > 0 {
            "transparent: nothing blended in view"
        } else {
            "transparent: nothing blended"
        };
        resources.stats.passes_skipped.push(reason.to_owned());
        return Ok(());
    }
    let base = resources.list.opaque.len() as u32;
    match visibility.mode() {
        Some(lucent_scene::TransparencyMode::DepthPeeling { layers }) => {
            crate::oit_passes::peel(&mut resources, &mut oit, &phase.0, base, layers)
        }
        Some(lucent_scene::TransparencyMode::WeightedBlended) => {
            crate::oit_passes::weighted(&mut resources, &oit, base)
        }
        _ => resources.record("transparent", None, &phase.0, base),
    }
}

/// The last submitted frame's GPU work.
#[derive(Resource, Default)]
pub(crate) struct Submitted(pub Option<wgpu::SubmissionIndex>);

/// Hands the frame's command buffer to the GPU without waiting for it.
pub(crate) fn submit(
    device: Res<RenderDevice>,
    stats: Res<FrameStats>,
    mut timer: Option<ResMut<GpuTimer>>,
    mut encoder: ResMut<FrameEncoder>,
    mut submitted: ResMut<Submitted>,
) -> Result<(), RenderError> {
    let mut encoder = encoder
        .0
        .take()
        .ok_or_else(|| missing("the frame's commands"))?;
    if let Some(timer) = timer.as_mut() {
        timer.resolve(&mut encoder, stats.frame);
    }
    submitted.0 = Some(device.0.queue.submit([encoder.finish()]));
    if let Some(timer) = timer.as_mut() {
        timer.request_maps();
    }
    Ok(())
}

/// Copies the colour target of the last frame into an image (RGBA8, row 0 at the top),
/// waiting for the GPU to finish it.
pub(crate) fn read_target(
    gpu: &crate::GpuContext,
    target: &RenderTarget,
) -> Result<RgbaImage, RenderError> {
    read_texture_into(gpu, &target.color, &target.readback, target.padded_row)
}

/// The row pitch a readback of a `width`-pixel, 4-byte-per-pixel texture needs: `4 ·
/// width` rounded up to wgpu's copy alignment.
pub fn padded_row(width: u32) -> u32 {
    let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    (4 * width).div_ceil(align) * align
}

/// Copies an 8-bit RGBA or BGRA `texture` (a render target, a window's surface texture
/// made with `COPY_SRC`) into `buffer` (`MAP_READ | COPY_DST`, `padded_row` ×
/// height bytes; see [`padded_row`]), waits, and returns it as RGBA (BGRA channels
/// swapped). Work submitted before is finished first (one queue).
pub fn read_texture_into(
    gpu: &crate::GpuContext,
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

    let slice = buffer.slice(..);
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
    let bgra = matches!(
        texture.format().remove_srgb_suffix(),
        wgpu::TextureFormat::Bgra8Unorm
    );
    let row = (4 * width) as usize;
    let mut pixels = Vec::with_capacity(row * height as usize);
    {
        let mapped = slice
            .get_mapped_range()
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        for chunk in mapped
            .chunks_exact(padded_row as usize)
            .take(height as usize)
        {
            pixels.extend_from_slice(&chunk[..row]);
        }
    }
    buffer.unmap();
    if bgra {
        for px in pixels.chunks_exact_mut(4) {
            px.swap(0, 2);
        }
    }
    RgbaImage::from_raw(width, height, pixels)
        .ok_or_else(|| RenderError::Readback("pixel count does not match the image size".into()))
}
