//! # lucent_render — Lucent's wgpu renderer
//!
//! Owns everything GPU: the device ([`GpuContext`]), the typed pipeline cache
//! ([`PipelineKey`] → pipeline, built lazily), GPU copies of meshes, the offscreen target
//! and the readback. It reads the scene from a bevy_ecs `World` through the components
//! of `lucent_scene`; the only components it writes are the derived ones its frame
//! keeps current (`Transform`s posed by an `AnimationPlayer`, `GlobalTransform`,
//! `WorldBounds`). When a world moves to a new device, its drawable entities are marked
//! changed so they upload again.
//!
//! A frame is the [`RenderFrame`] schedule: plain systems ordered by [`RenderSet`]
//! (see [`graph`]). Render state lives as resources in the same world (see
//! [`resources`]), so the renderer keeps its caches (pipelines, uploaded meshes, the
//! instance store, targets) from frame to frame and uploads only what changed.
//!
//! Rendering and reading back are separate: [`Renderer::render_frame`] submits a frame
//! without waiting for it (the CPU prepares the next frame while the GPU draws this
//! one), [`Renderer::read_image`] waits and copies the last frame out, and
//! [`Renderer::render`] does both.
//!
//! What it does *not* do: load files (see `lucent_scene::scene_file`), open windows, or
//! define what a pixel should be — that is `docs/SPEC.md`, checked by the CPU reference
//! renderer in `lucent_reference`.

#![warn(missing_docs)]

// The stages, each importing only from those above it in this list (ARCHITECTURE.md).
mod assets;
mod error;
mod frame_views;
mod gpu;
pub mod graph;
mod options;
mod passes;
mod phase;
mod pipeline;
mod queue;
mod schedule;
mod stats;
mod techniques;
mod view;

pub use error::RenderError;
pub use gpu::formats::{COLOR_FORMAT, DEPTH_FORMAT, color_format};
pub use gpu::fullscreen::{fullscreen_pipeline, texture_layout};
pub use gpu::readback::{padded_row, read_mapped, read_texture_into};
pub use gpu::shaders::{LIT_WGSL, OIT_WGSL, UI_WGSL};
pub use gpu::{AdapterSummary, BackendChoice, GpuContext, list_adapters};
pub use graph::{RenderFrame, RenderSet};
pub use options::RenderOptions;
pub use pipeline::{Alpha, DrawVariant, Faces, LightKinds, PipelineCache, PipelineKey};
pub use queue::frustum::Frustum;
pub use queue::sort;
pub use stats::{AssetMemory, FrameStats, MemoryStats, Skipped, Timings, ViewStats};

/// The resources of a rendered world that systems of your own (see
/// [`Renderer::attach`]) may read: the device, the frame's size, its first error and
/// the options in force.
pub mod resources {
    pub use crate::gpu::RenderDevice;
    pub use crate::options::RenderOptions;
    pub use crate::schedule::FrameErrors;
    pub use crate::view::frame::FrameRequest;
}

use assets::{Instances, MeshBuffers, TextureBindings};
use bevy_ecs::prelude::*;
use image::RgbaImage;
use phase::items::{DrawList, OpaquePhase, TransparentPhase};
use phase::record::FrameEncoder;
use pipeline::Pipelines;
use queue::cull::VisibleInstances;
use queue::inputs::QueueInputs;
use queue::opaque::OpaqueGroups;
use queue::transparent::TransparentOrder;
use resources::{FrameErrors, FrameRequest, RenderDevice};
use schedule::FrameClock;
use techniques::TECHNIQUES;
use view::frame::{FrameCount, LastFrameFailed, PreparedView};
use view::lights::{FrameBindings, FrameLightKinds};
use view::target::Target;

/// Renders worlds through one GPU device.
///
/// ```no_run
/// # fn main() -> Result<(), Box<dyn std::error::Error>> {
/// use lucent_render::{BackendChoice, GpuContext, Renderer};
/// let mut world = bevy_ecs::world::World::new();
/// lucent_scene::showcase::showcase()?.spawn(&mut world);
/// let mut renderer = Renderer::new(GpuContext::new(BackendChoice::Auto)?);
/// for _ in 0..10 {
///     renderer.render_frame(&mut world, 800, 600)?; // no readback, no wait
/// }
/// let image = renderer.read_image(&mut world)?; // waits for the last frame
/// image.save("showcase.png")?;
/// # Ok(()) }
/// ```
pub struct Renderer {
    gpu: GpuContext,
    frames_in_flight: usize,
    options: RenderOptions,
    /// Submissions not yet known to be complete, oldest first.
    in_flight: std::collections::VecDeque<wgpu::SubmissionIndex>,
}

impl Renderer {
    /// A renderer on `gpu` with default options and two frames in flight.
    pub fn new(gpu: GpuContext) -> Self {
        Self {
            gpu,
            frames_in_flight: 2,
            options: RenderOptions::default(),
            in_flight: Default::default(),
        }
    }

    /// Installs this renderer's resources and the [`RenderFrame`] schedule into `world`
    /// ([`Renderer::render_frame`] does it on first use). The schedule lives in the
    /// world, as in a Bevy app, so one renderer draws any number of worlds, and systems
    /// of your own join a [`RenderSet`] with
    /// `world.schedule_scope(RenderFrame, |_, s| { s.add_systems(my_system.in_set(RenderSet::Queue)); })`.
    /// They run on the rendering thread with the frame's resources (see [`resources`]);
    /// a wgpu validation error they cause fails the frame with
    /// [`RenderError::Validation`]. Moving a world to another renderer's device replaces
    /// its schedule (and with it such systems).
    pub fn attach(&self, world: &mut World) {
        self.install(world);
    }

    /// The device this renderer draws with.
    pub fn gpu(&self) -> &GpuContext {
        &self.gpu
    }

    /// How draws are recorded (see [`RenderOptions`]); applies from the next frame.
    pub fn set_options(&mut self, options: RenderOptions) {
        self.options = options;
    }

    /// The options in force.
    pub fn options(&self) -> RenderOptions {
        self.options
    }

    /// Makes the next frame of `world` draw every shadow map again instead of reusing
    /// the ones nothing changed in (SPEC §9): what `lucent bench shadows` times.
    pub fn redraw_shadow_maps(&self, world: &mut World) {
        (techniques::shadows::TECHNIQUE.forget)(world);
        frame_views::for_each_stashed(world, |world, _| {
            (techniques::shadows::TECHNIQUE.forget)(world)
        });
    }

    /// How many frames may be queued on the GPU at once (at least 1). With 2, the
    /// default, [`Renderer::render_frame`] returns as soon as the frame is submitted and
    /// the frame before it has finished, so the CPU prepares frame k + 1 while the GPU
    /// draws frame k. With 1 it waits for its own frame.
    pub fn set_frames_in_flight(&mut self, frames: usize) {
        self.frames_in_flight = frames.max(1);
    }

    /// Draws one frame of `world` at `width × height` and submits it, without reading
    /// it back. The world's render caches are created on first use and kept.
    ///
    /// A frame ends like a Bevy app's update: `World::clear_trackers` runs, so change
    /// detection (`Changed`, `Added`, removals) is relative to the previous frame.
    pub fn render_frame(
        &mut self,
        world: &mut World,
        width: u32,
        height: u32,
    ) -> Result<(), RenderError> {
        self.install(world);
        world.insert_resource(FrameRequest { width, height });
        world.insert_resource(FrameErrors::default());
        world.insert_resource(self.options);
        let max_side = self.gpu.device.limits().max_texture_dimension_2d;
        let views = frame_views::plan(world, (width, height), max_side);
        if views.is_none() {
            frame_views::single(world);
        }
        // The scope is thread-local: it catches exactly this frame's validation errors,
        // even while other threads render with the same device.
        let scope = self
            .gpu
            .device
            .push_error_scope(wgpu::ErrorFilter::Validation);
        let planned = match &views {
            None => {
                world.run_schedule(RenderFrame);
                Ok(world.resource_mut::<passes::submit::Submitted>().0.take())
            }
            Some(views) => frame_views::run(world, views, (width, height)),
        };
        let validation = pollster::block_on(scope.pop());
        // Change detection and removal events are per frame, as in a Bevy app.
        world.clear_trackers();
        let failure = match planned {
            Ok(index) => {
                self.in_flight.extend(index);
                None
            }
            Err(error) => Some(error),
        };
        let failure = match (
            failure,
            world.resource_mut::<FrameErrors>().0.take(),
            validation,
        ) {
            (Some(error), _, _) | (None, Some(error), _) => Some(error),
            (None, None, Some(error)) => Some(RenderError::Validation(error.to_string())),
            (None, None, None) => None,
        };
        if let Some(error) = failure {
            // Drop a half-recorded frame, keep the scene changes it did not get to
            // upload, and queue everything afresh next frame.
            world.resource_mut::<FrameEncoder>().0 = None;
            forget_queue_results(world);
            frame_views::for_each_stashed(world, |world, _| forget_queue_results(world));
            world.insert_resource(LastFrameFailed(true));
            if let Some(mut timer) = world.get_resource_mut::<gpu::timing::GpuTimer>() {
                timer.passes.clear();
            }
            return Err(error);
        }
        world.insert_resource(LastFrameFailed(false));
        // The changes this frame reacted to are done with.
        world.resource_mut::<Instances>().clear_changes();
        while self.in_flight.len() >= self.frames_in_flight {
            if let Some(oldest) = self.in_flight.pop_front() {
                self.gpu
                    .device
                    .poll(wgpu::PollType::Wait {
                        submission_index: Some(oldest),
                        timeout: None,
                    })
                    .map_err(|e| RenderError::Validation(format!("waiting for the GPU: {e}")))?;
            }
        }
        self.harvest_timings(world);
        self.gpu.check_errors()
    }

    /// Moves the newest finished frame's GPU pass timings into the frame statistics.
    fn harvest_timings(&self, world: &mut World) {
        let Some(mut timer) = world.get_resource_mut::<gpu::timing::GpuTimer>() else {
            return;
        };
        if let Some((frame, timings)) = timer.harvest() {
            let mut stats = world.resource_mut::<FrameStats>();
            stats.gpu_us = Some(timings);
            stats.gpu_frame = Some(frame);
        }
    }

    /// Waits for the last frame rendered into `world` and returns its image (RGBA8,
    /// row 0 at the top).
    /// Fails when the last frame failed (the target would hold an older frame).
    pub fn read_image(&mut self, world: &mut World) -> Result<RgbaImage, RenderError> {
        if world.get_resource::<LastFrameFailed>().is_some_and(|f| f.0) {
            return Err(RenderError::Readback(
                "the last frame failed, so there is no image to read".into(),
            ));
        }
        let target = frame_image(world)
            .ok_or_else(|| RenderError::Readback("no frame has been rendered yet".into()))?;
        let image = target.read(&self.gpu)?;
        self.in_flight.clear();
        self.harvest_timings(world);
        // The frame is done: what the techniques' GPU work reported can be read, in
        // every view of a frame of views (each view's statistics, then the sums; the
        // first view's own value first, as a second read of a frame reports nothing new).
        let views = world
            .get_resource::<view::select::FrameTarget>()
            .is_some_and(|f| f.active);
        if views {
            let mut stats = world.resource_mut::<FrameStats>();
            stats.peel_overflow = stats.views.first().and_then(|v| v.stats.peel_overflow);
        }
        for technique in &TECHNIQUES {
            (technique.after_readback)(world, &self.gpu)?;
        }
        if views {
            self.read_back_views(world)?;
        }
        self.gpu.check_errors()?;
        Ok(image)
    }

    /// In a frame of views: each stashed view's read-back, and the statistics' views and
    /// sums updated with what it reported.
    fn read_back_views(&self, world: &mut World) -> Result<(), RenderError> {
        let mut reported = Vec::new();
        let mut result = Ok(());
        frame_views::for_each_stashed(world, |world, camera| {
            for technique in &TECHNIQUES {
                if result.is_ok() {
                    result = (technique.after_readback)(world, &self.gpu);
                }
            }
            reported.push((camera, world.resource::<FrameStats>().peel_overflow));
        });
        result?;
        let resident = frame_views::resident(world);
        let mut stats = world.resource_mut::<FrameStats>();
        let first = stats.peel_overflow;
        for view in &mut stats.views {
            if Some(view.entity) == resident {
                view.stats.peel_overflow = first;
            } else if let Some(&(_, overflow)) = reported.iter().find(|(c, _)| *c == view.entity) {
                view.stats.peel_overflow = overflow;
            }
        }
        let any = stats
            .views
            .iter()
            .filter_map(|v| v.stats.peel_overflow)
            .reduce(|a, b| a || b);
        stats.peel_overflow = any;
        Ok(())
    }

    /// Waits until the GPU has finished every submitted frame.
    pub fn wait_idle(&mut self) -> Result<(), RenderError> {
        self.gpu
            .device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| RenderError::Validation(format!("waiting for the GPU: {e}")))?;
        self.in_flight.clear();
        Ok(())
    }

    /// [`Renderer::render_frame`] then [`Renderer::read_image`]: one frame's image.
    pub fn render(
        &mut self,
        world: &mut World,
        width: u32,
        height: u32,
    ) -> Result<RgbaImage, RenderError> {
        self.render_frame(world, width, height)?;
        self.read_image(world)
    }

    /// The colour target of the last frame rendered into `world` (`Rgba8Unorm`, or
    /// `Rgba8UnormSrgb` for an sRGB camera), for presenting it: a window blits it to
    /// its surface. Wait for the frame (or submit after it on the same queue) first.
    pub fn color_target(world: &World) -> Option<&wgpu::Texture> {
        frame_image(world).map(|t| &t.color)
    }

    /// Statistics of the last frame rendered into `world`.
    pub fn stats(world: &World) -> FrameStats {
        world
            .get_resource::<FrameStats>()
            .cloned()
            .unwrap_or_default()
    }

    /// The pipelines built so far for `world`, in key order.
    pub fn pipeline_keys(world: &World) -> Vec<PipelineKey> {
        world
            .get_resource::<Pipelines>()
            .map(|p| p.0.keys())
            .unwrap_or_default()
    }

    /// The floating-point values this renderer computed on the CPU for the last frame of
    /// `world` that are not finite (NaN or ±∞): in the instance and material buffers'
    /// mirrors, the frame uniform, the light buffer and the transparent sort keys.
    /// Validation keeps it at 0; the stress tests check that it does. (In a frame of
    /// several views: the first view's uniform, lights and sort keys.)
    pub fn non_finite_cpu_values(world: &World) -> usize {
        let floats = |bytes: &[u8]| {
            bytes
                .chunks_exact(4)
                .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                .filter(|v| !v.is_finite())
                .count()
        };
        let mut count = 0;
        if let Some(instances) = world.get_resource::<Instances>() {
            // The last 16 bytes of an instance are its material slot (integers).
            for data in instances.data.as_slice() {
                count += floats(bytemuck::cast_slice(&data.model))
                    + floats(bytemuck::cast_slice(&data.normal_matrix));
            }
            count += floats(bytemuck::cast_slice(instances.materials.gpu.as_slice()));
        }
        if let Some(frame) = world.get_resource::<FrameBindings>() {
            // The frame uniform ends with four u32 light counts.
            let uniform = &frame.uniform_contents;
            count += floats(&uniform[..uniform.len().saturating_sub(16)]);
            count += floats(&frame.light_contents);
        }
        if let Some(order) = world.get_resource::<TransparentOrder>() {
            count += order.items.iter().filter(|i| !i.depth.is_finite()).count();
        }
        count
    }

    /// The GPU copies of `world`'s meshes and textures: freed a frame after the meshes
    /// and textures are removed from their stores (`lucent_scene::remove_unused_assets`).
    pub fn asset_memory(world: &World) -> AssetMemory {
        let (meshes, mesh_bytes) = world
            .get_resource::<MeshBuffers>()
            .map_or((0, 0), |m| m.0.memory());
        let (textures, texture_bytes) = world
            .get_resource::<TextureBindings>()
            .map_or((0, 0), |t| t.0.memory());
        AssetMemory {
            meshes,
            mesh_bytes,
            textures,
            texture_bytes,
        }
    }

    /// Memory held for `world`'s entities (instance store, transparent order, draw list;
    /// in a frame of several views, the first view's order and list).
    pub fn memory(world: &World) -> MemoryStats {
        let Some(instances) = world.get_resource::<Instances>() else {
            return MemoryStats::default();
        };
        let (mut cpu, mut gpu) = instances.memory();
        if let Some(list) = world.get_resource::<DrawList>() {
            let (c, g) = list.memory();
            cpu += c;
            gpu += g;
        }
        if let Some(order) = world.get_resource::<TransparentOrder>() {
            cpu += order.memory();
        }
        if let Some(visible) = world.get_resource::<VisibleInstances>() {
            cpu += visible.memory();
        }
        MemoryStats {
            entities: instances.count(),
            cpu_bytes: cpu,
            gpu_bytes: gpu,
        }
    }

    fn install(&self, world: &mut World) {
        let installed = world
            .get_resource::<RenderDevice>()
            .is_some_and(|d| d.0.same_device(&self.gpu));
        if installed {
            return;
        }
        world.insert_resource(RenderDevice(self.gpu.clone()));
        world.add_schedule(graph::build_schedule());
        let pipelines = pipeline::PipelineCache::new(&self.gpu.device);
        let textures = assets::textures::GpuTextures::new(
            &self.gpu.device,
            &self.gpu.queue,
            &pipelines.layouts.texture,
        );
        world.insert_resource(Pipelines(pipelines));
        world.insert_resource(MeshBuffers::default());
        world.insert_resource(assets::SeenRemovals::default());
        world.insert_resource(TextureBindings(textures));
        world.insert_resource(Target::default());
        world.insert_resource(view::select::FrameTarget::default());
        world.insert_resource(frame_views::ViewStashes::default());
        world.insert_resource(PreparedView::default());
        world.insert_resource(FrameLightKinds::default());
        world.insert_resource(view::shadows::ShadowInputs::default());
        world.insert_resource(FrameBindings::default());
        // A new device: every entity is uploaded again.
        world.insert_resource(Instances::default());
        world.insert_resource(QueueInputs::default());
        world.insert_resource(VisibleInstances::default());
        world.insert_resource(OpaqueGroups::default());
        world.insert_resource(DrawList::default());
        world.insert_resource(TransparentOrder::default());
        world.insert_resource(OpaquePhase::default());
        world.insert_resource(TransparentPhase::default());
        world.insert_resource(FrameEncoder::default());
        world.insert_resource(FrameStats::default());
        world.insert_resource(stats::Reported::default());
        world.insert_resource(FrameCount::default());
        match gpu::timing::GpuTimer::new(&self.gpu.device, &self.gpu.queue) {
            Some(timer) => world.insert_resource(timer),
            None => {
                world.remove_resource::<gpu::timing::GpuTimer>();
            }
        }
        world.insert_resource(passes::submit::Submitted::default());
        world.insert_resource(FrameClock(std::time::Instant::now()));
        for technique in &TECHNIQUES {
            (technique.install)(world);
        }
        // Entities that existed before this renderer must be seen as added.
        let entities: Vec<Entity> = world
            .query_filtered::<Entity, (
                With<lucent_scene::MeshHandle>,
                With<lucent_scene::Transform>,
                With<lucent_scene::Material>,
            )>()
            .iter(world)
            .collect();
        for entity in entities {
            if let Some(mut material) = world.get_mut::<lucent_scene::Material>(entity) {
                material.set_changed();
            }
        }
    }
}

/// The target holding the last frame's image: the frame's image of a frame of several
/// views, else the one view's target.
fn frame_image(world: &World) -> Option<&view::target::RenderTarget> {
    match world.get_resource::<view::select::FrameTarget>() {
        Some(frame) if frame.active => frame.target.as_ref(),
        _ => world.get_resource::<Target>().and_then(|t| t.0.as_ref()),
    }
}

/// Makes the next frame cull, group, sort and prepare everything afresh (after a failed
/// frame, whose partial results must not be reused).
fn forget_queue_results(world: &mut World) {
    if let Some(mut inputs) = world.get_resource_mut::<QueueInputs>() {
        inputs.forget();
    }
    if let Some(mut order) = world.get_resource_mut::<TransparentOrder>() {
        order.forget();
    }
    for technique in &TECHNIQUES {
        (technique.forget)(world);
    }
}
