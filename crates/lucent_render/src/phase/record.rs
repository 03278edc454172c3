//! Draw recording: the one function that turns phase items into draw calls
//! ([`record_draws`]), the [`DrawRecorder`] every pass records through (its bind groups,
//! caches, statistics and timer, and [`DrawRecorder::begin_pass`], which times each
//! pass), and [`PassContext`], what a pass system asks the world for.

use super::items::{DrawItem, DrawList, TransparentPhase};
use crate::assets::meshes::{GpuMeshes, MeshStream};
use crate::assets::textures::GpuTextures;
use crate::assets::{MeshBuffers, TextureBindings};
use crate::error::{RenderError, missing};
use crate::gpu::RenderDevice;
use crate::gpu::timing::GpuTimer;
use crate::pipeline::{DrawVariant, PipelineCache, PipelineKey, Pipelines};
use crate::stats::FrameStats;
use crate::view::lights::FrameBindings;
use crate::view::target::{RenderTarget, Target};
use bevy_ecs::prelude::*;
use bevy_ecs::system::SystemParam;
use lucent_scene::MeshHandle;

/// What recording a list of draws did.
#[derive(Default)]
pub(crate) struct DrawCounts {
    draws: usize,
    switches: usize,
    instances: usize,
    /// Triangles submitted.
    triangles: u64,
    culled: super::items::Culled,
}

impl DrawCounts {
    /// Adds one recorded pass of `draws` draws to the frame's statistics; a shadow map's
    /// draws count as `shadow_casters_drawn`, not as the camera's draws.
    fn add_to(self, stats: &mut FrameStats, label: &'static str, camera: bool) {
        stats.passes_run.push(label);
        stats.pipeline_switches += self.switches;
        if !camera {
            return;
        }
        stats.draws += self.draws;
        stats.instances += self.instances;
        stats.triangles_submitted += self.triangles;
        stats.triangles += self.triangles + self.culled.triangles;
        stats.clusters_culled_backface += self.culled.clusters;
    }
}

/// Records `items` into `pass` (their instance ranges offset by `base` in the draw
/// list) with each key's pipeline as `variant`, setting the pipeline, texture and
/// vertex buffers only when they change.
pub(crate) fn record_draws(
    pass: &mut wgpu::RenderPass<'_>,
    items: &[DrawItem],
    base: u32,
    variant: DrawVariant,
    pipelines: &PipelineCache,
    meshes: &GpuMeshes,
    textures: &GpuTextures,
) -> Result<DrawCounts, RenderError> {
    let mut bound: Option<PipelineKey> = None;
    let mut bound_texture = None;
    let mut bound_mesh: Option<(MeshHandle, bool)> = None;
    let mut bound_deform: Option<MeshHandle> = None;
    let mut bound_extra: Option<(MeshHandle, bool)> = None;
    let mut recorded = DrawCounts::default();
    for item in items {
        recorded.culled += item.culled;
        if item.submits_nothing() {
            continue;
        }
        recorded.draws += 1;
        let key = item.key.in_variant(variant);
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
        if key.maps && bound_extra != Some((item.mesh, flat)) {
            let extra = meshes
                .extra(item.mesh, item.key.shading)
                .ok_or_else(|| missing("mesh maps stream"))?;
            pass.set_vertex_buffer(1, extra.slice(..));
            bound_extra = Some((item.mesh, flat));
        }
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

/// How a main pass starts its colour and depth targets.
#[derive(Clone, Copy, Debug)]
pub(crate) enum MainLoad {
    /// Colour cleared to this value, depth to 0 (the far plane under reversed-Z).
    Clear(wgpu::Color),
    /// Colour kept (what earlier views left), depth cleared to 0.
    ClearDepth,
    /// Both kept: what earlier passes of the view drew.
    Load,
}

/// The command encoder the passes of this frame record into.
#[derive(Resource, Default)]
pub(crate) struct FrameEncoder(pub Option<wgpu::CommandEncoder>);

impl FrameEncoder {
    /// The frame's encoder, made on first use.
    pub fn get(&mut self, device: &wgpu::Device) -> &mut wgpu::CommandEncoder {
        self.0.get_or_insert_with(|| {
            device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame"),
            })
        })
    }
}

/// What every pass reads: targets, pipelines, GPU meshes and textures, the bind
/// groups, the draw list and the frame's encoder.
#[derive(SystemParam)]
pub(crate) struct PassContext<'w> {
    device: Res<'w, RenderDevice>,
    target: Res<'w, Target>,
    pipelines: Res<'w, Pipelines>,
    mesh_buffers: Res<'w, MeshBuffers>,
    textures: Res<'w, TextureBindings>,
    frame: Res<'w, FrameBindings>,
    pub list: Res<'w, DrawList>,
    encoder: ResMut<'w, FrameEncoder>,
    pub stats: ResMut<'w, FrameStats>,
    timer: Option<ResMut<'w, GpuTimer>>,
}

/// What recording a pass needs besides the encoder, borrowed from a [`PassContext`].
pub(crate) struct DrawRecorder<'a> {
    pub target: &'a RenderTarget,
    frame_group: &'a wgpu::BindGroup,
    instance_group: &'a wgpu::BindGroup,
    pipelines: &'a PipelineCache,
    meshes: &'a GpuMeshes,
    textures: &'a GpuTextures,
    pub stats: &'a mut FrameStats,
    timer: Option<&'a mut GpuTimer>,
}

/// The attachments of a pass besides its label and timing.
#[derive(Default)]
pub(crate) struct PassTargets<'a> {
    pub color: &'a [Option<wgpu::RenderPassColorAttachment<'a>>],
    pub depth: Option<wgpu::RenderPassDepthStencilAttachment<'a>>,
    pub occlusion: Option<&'a wgpu::QuerySet>,
}

impl DrawRecorder<'_> {
    /// Begins a render pass labelled `label` on `targets`, its GPU time counted under
    /// `timed_as` (several passes may share one name: their times add up).
    pub(crate) fn begin_pass<'e>(
        &mut self,
        encoder: &'e mut wgpu::CommandEncoder,
        label: &str,
        timed_as: &'static str,
        targets: PassTargets<'_>,
    ) -> wgpu::RenderPass<'e> {
        self.begin_pass_reserving(encoder, label, timed_as, targets, 0)
    }

    /// [`DrawRecorder::begin_pass`] timed only while `reserve` timestamp pairs stay free
    /// for the passes after it (the shadow maps: many, and before the camera's).
    pub(crate) fn begin_pass_reserving<'e>(
        &mut self,
        encoder: &'e mut wgpu::CommandEncoder,
        label: &str,
        timed_as: &'static str,
        targets: PassTargets<'_>,
        reserve: u32,
    ) -> wgpu::RenderPass<'e> {
        let room = self
            .timer
            .as_ref()
            .is_some_and(|t| t.free_passes() > reserve);
        let timestamp_writes = if room {
            self.timer.as_mut().and_then(|t| t.pass_writes(timed_as))
        } else {
            None
        };
        encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(label),
            color_attachments: targets.color,
            depth_stencil_attachment: targets.depth,
            timestamp_writes,
            occlusion_query_set: targets.occlusion,
            multiview_mask: None,
        })
    }

    /// Records `items` as `variant` into `pass` (groups 0 and 1 set here) and adds what
    /// it drew to the statistics under `label`.
    pub(crate) fn draw(
        &mut self,
        pass: &mut wgpu::RenderPass<'_>,
        label: &'static str,
        items: &[DrawItem],
        base: u32,
        variant: DrawVariant,
    ) -> Result<(), RenderError> {
        let groups = (self.frame_group, self.instance_group);
        self.draw_with(pass, label, items, (base, variant), groups)
    }

    /// [`DrawRecorder::draw`] with groups 0 and 1 of the caller's (the shadow pass:
    /// a map's frame and its own draw list).
    pub(crate) fn draw_with(
        &mut self,
        pass: &mut wgpu::RenderPass<'_>,
        label: &'static str,
        items: &[DrawItem],
        (base, variant): (u32, DrawVariant),
        (frame, instances): (&wgpu::BindGroup, &wgpu::BindGroup),
    ) -> Result<(), RenderError> {
        pass.set_bind_group(0, frame, &[]);
        pass.set_bind_group(1, instances, &[]);
        let counts = record_draws(
            pass,
            items,
            base,
            variant,
            self.pipelines,
            self.meshes,
            self.textures,
        )?;
        let camera = !matches!(variant, DrawVariant::Shadow | DrawVariant::ShadowTransmit);
        counts.add_to(self.stats, label, camera);
        Ok(())
    }
}

impl PassContext<'_> {
    /// The device and its queue.
    pub(crate) fn device(&self) -> &crate::gpu::GpuContext {
        &self.device.0
    }

    /// Hands the commands recorded so far to the GPU (a mid-frame readback: occlusion
    /// culling); later passes record into a new encoder.
    pub(crate) fn submit_now(&mut self) -> Result<(), RenderError> {
        let encoder = self
            .encoder
            .0
            .take()
            .ok_or_else(|| missing("the frame's commands"))?;
        self.device.0.queue.submit([encoder.finish()]);
        // What runs after records into a new one (the frame's submit expects one).
        self.encoder.get(&self.device.0.device);
        Ok(())
    }

    /// Borrows what recording passes needs: a [`DrawRecorder`] and the frame's encoder
    /// (made on first use).
    pub(crate) fn recorder(
        &mut self,
    ) -> Result<(DrawRecorder<'_>, &mut wgpu::CommandEncoder), RenderError> {
        let encoder = self.encoder.get(&self.device.0.device);
        let recorder = DrawRecorder {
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
                .map(|(group, _)| group)
                .ok_or_else(|| missing("instance bind group"))?,
            pipelines: &self.pipelines.0,
            meshes: &self.mesh_buffers.0,
            textures: &self.textures.0,
            stats: &mut self.stats,
            timer: self.timer.as_deref_mut(),
        };
        Ok((recorder, encoder))
    }

    /// Records one pass on the frame's colour and depth targets drawing `items` as
    /// their ordinary variant, each target cleared or loaded as `load` says.
    pub(crate) fn record_main(
        &mut self,
        label: &'static str,
        load: MainLoad,
        items: &[DrawItem],
        base: u32,
    ) -> Result<(), RenderError> {
        let (color_load, depth_load) = match load {
            MainLoad::Clear(color) => (wgpu::LoadOp::Clear(color), wgpu::LoadOp::Clear(0.0)),
            MainLoad::ClearDepth => (wgpu::LoadOp::Load, wgpu::LoadOp::Clear(0.0)),
            MainLoad::Load => (wgpu::LoadOp::Load, wgpu::LoadOp::Load),
        };
        let (mut recorder, encoder) = self.recorder()?;
        let target = recorder.target;
        let color = [Some(target.color_attachment(color_load))];
        let targets = PassTargets {
            color: &color,
            depth: Some(target.depth_attachment(depth_load)),
            occlusion: None,
        };
        let mut pass = recorder.begin_pass(encoder, label, label, targets);
        recorder.draw(&mut pass, label, items, base, DrawVariant::Main)
    }

    /// Whether the transparent phase has nothing to draw this frame; if so, the reason
    /// is recorded in `FrameStats::passes_skipped` (`blended`: blended entities in the
    /// scene, visible or not).
    pub(crate) fn skip_empty(&mut self, phase: &TransparentPhase, blended: usize) -> bool {
        // (Draws without instances or triangles carry only what culling left out.)
        if phase.0.iter().any(|d| !d.submits_nothing()) {
            return false;
        }
        let reason = if blended > 0 {
            "transparent: nothing blended in view"
        } else {
            "transparent: nothing blended"
        };
        self.stats.passes_skipped.push(reason.to_owned());
        true
    }
}
