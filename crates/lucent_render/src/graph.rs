//! The render graph: a frame is a fixed sequence of plain ECS systems.
//!
//! ```text
//! RenderSet::Prepare      update_world_bounds, prepare_target, prepare_view, prepare_lights
//! RenderSet::Queue        queue_opaque, queue_transparent, upload_objects
//! RenderSet::Opaque       opaque_pass       (clear; depth Less, writes on)
//! RenderSet::Transparent  transparent_pass  (depth Less, writes off, blend; skipped if empty)
//! RenderSet::Readback     readback          (copy to a buffer, map, un-pad into an image)
//! ```
//!
//! Systems return `Result<(), RenderError>`; [`record_error`] stores the first failure in
//! [`FrameErrors`] and every later system is skipped by the [`frame_ok`] run condition,
//! so one error yields one clear message instead of a cascade.

use crate::RenderError;
use crate::gpu::GpuContext;
use crate::mesh_buffers::GpuMeshes;
use crate::passes::{opaque_pass, readback, transparent_pass};
use crate::pipeline::{PipelineCache, PipelineKey};
use crate::prepare::{prepare_lights, prepare_target, prepare_view};
use crate::queue::{queue_opaque, queue_transparent, upload_objects};
use crate::target::RenderTarget;
use bevy_ecs::prelude::*;
use bevy_ecs::schedule::{ScheduleLabel, SingleThreadedExecutor};
use image::RgbaImage;
use lucent_scene::{MeshHandle, View};

/// The schedule that draws one frame.
#[derive(ScheduleLabel, Debug, Clone, PartialEq, Eq, Hash)]
pub struct RenderFrame;

/// The phases of a frame, run in this order.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RenderSet {
    /// World bounds, targets, camera matrices, light list.
    Prepare,
    /// Per-entity work: mesh uploads, pipelines, object uniforms, sorted draw lists.
    Queue,
    /// The opaque phase.
    Opaque,
    /// The transparent phase, back to front.
    Transparent,
    /// Copy the colour target back to the CPU.
    Readback,
}

/// The GPU device, as a resource of the world being rendered.
#[derive(Resource, Clone)]
pub struct RenderDevice(pub GpuContext);

/// Size of the image the next frame renders.
#[derive(Resource, Clone, Copy, Debug)]
pub struct FrameRequest {
    pub width: u32,
    pub height: u32,
}

/// The first error of the current frame, if any.
#[derive(Resource, Default, Debug)]
pub struct FrameErrors(pub Option<RenderError>);

/// The image the last frame produced.
#[derive(Resource, Default)]
pub struct FrameOutput(pub Option<RgbaImage>);

/// What the last frame did, to show which work was skipped.
#[derive(Resource, Default, Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameStats {
    /// Draw calls of the opaque phase.
    pub opaque_draws: usize,
    /// Draw calls of the transparent phase (a two-sided transparent entity draws twice:
    /// back faces, then front faces).
    pub transparent_draws: usize,
    /// Whether the transparent phase was sorted this frame (false when the camera and
    /// every transparent entity kept still, or when there is nothing to sort).
    pub transparent_sorted: bool,
    /// Pipelines bound (a change of pipeline between consecutive draws counts once).
    pub pipeline_switches: usize,
    /// Pipelines built so far (lazily, on first use).
    pub pipelines_built: usize,
    /// Mesh streams uploaded this frame.
    pub mesh_uploads: usize,
    /// Lights in the frame's light buffer.
    pub lights: usize,
}

#[derive(Resource)]
pub(crate) struct Pipelines(pub PipelineCache);

#[derive(Resource, Default)]
pub(crate) struct MeshBuffers(pub GpuMeshes);

#[derive(Resource)]
pub(crate) struct TextureBindings(pub crate::textures::GpuTextures);

#[derive(Resource, Default)]
pub(crate) struct Target(pub Option<RenderTarget>);

/// The camera of this frame, derived in `prepare_view`.
#[derive(Resource, Clone, Copy, Default)]
pub(crate) struct ExtractedView(pub Option<View>);

/// Which light kinds this frame has (a pipeline-key axis), set by `prepare_lights`.
#[derive(Resource, Clone, Copy, Default)]
pub(crate) struct FrameLightKinds(pub crate::pipeline::LightKinds);

/// Frame uniform, light buffer and their bind group (group 0).
#[derive(Resource, Default)]
pub(crate) struct FrameBindings {
    pub uniform: Option<wgpu::Buffer>,
    pub lights: Option<wgpu::Buffer>,
    pub light_capacity: usize,
    pub bind_group: Option<wgpu::BindGroup>,
}

/// One uniform slot per draw, addressed by dynamic offset (group 1). The queue systems
/// append slots to `staging`; `upload_objects` sends them in one write.
#[derive(Resource, Default)]
pub(crate) struct ObjectBindings {
    pub buffer: Option<wgpu::Buffer>,
    pub capacity: usize,
    pub stride: u64,
    pub bind_group: Option<wgpu::BindGroup>,
    pub staging: Vec<u8>,
}

/// One draw call.
#[derive(Clone, Copy, Debug)]
pub(crate) struct DrawItem {
    pub key: PipelineKey,
    pub mesh: MeshHandle,
    /// The diffuse texture, for `key.textured` draws.
    pub texture: Option<lucent_scene::TextureHandle>,
    /// Slot in the object uniform buffer.
    pub slot: u32,
}

/// Draws of the opaque phase: grouped by pipeline, front to back.
#[derive(Resource, Default)]
pub(crate) struct OpaquePhase(pub Vec<DrawItem>);

/// Draws of the transparent phase, back to front.
#[derive(Resource, Default)]
pub(crate) struct TransparentPhase(pub Vec<DrawItem>);

/// The command encoder the passes of this frame record into.
#[derive(Resource, Default)]
pub(crate) struct FrameEncoder(pub Option<wgpu::CommandEncoder>);

/// An internal ordering bug (a system ran before what it needs), never user error.
pub(crate) fn missing(what: &str) -> RenderError {
    RenderError::Validation(format!(
        "internal: {what} is missing; the render graph ran out of order"
    ))
}

/// Run condition: no system of this frame has failed yet.
pub fn frame_ok(errors: Res<FrameErrors>) -> bool {
    errors.0.is_none()
}

/// Keeps the first error of the frame.
pub fn record_error(In(result): In<Result<(), RenderError>>, mut errors: ResMut<FrameErrors>) {
    if let Err(e) = result
        && errors.0.is_none()
    {
        errors.0 = Some(e);
    }
}

/// Builds the frame schedule.
pub fn build_schedule() -> Schedule {
    let mut schedule = Schedule::new(RenderFrame);
    // wgpu error scopes are thread-local and passes share one encoder: run in order on
    // the calling thread.
    schedule.set_executor(SingleThreadedExecutor::new());
    schedule.configure_sets(
        (
            RenderSet::Prepare,
            RenderSet::Queue,
            RenderSet::Opaque,
            RenderSet::Transparent,
            RenderSet::Readback,
        )
            .chain(),
    );
    schedule.add_systems(
        (
            // Inserts bounds through commands; the chain applies them before queueing.
            lucent_scene::update_world_bounds,
            prepare_target.pipe(record_error),
            prepare_view.pipe(record_error),
            prepare_lights.pipe(record_error),
        )
            .chain()
            .distributive_run_if(frame_ok)
            .in_set(RenderSet::Prepare),
    );
    schedule.add_systems(
        (
            queue_opaque.pipe(record_error),
            queue_transparent.pipe(record_error),
            upload_objects.pipe(record_error),
        )
            .chain()
            .distributive_run_if(frame_ok)
            .in_set(RenderSet::Queue),
    );
    schedule.add_systems(
        opaque_pass
            .pipe(record_error)
            .run_if(frame_ok)
            .in_set(RenderSet::Opaque),
    );
    schedule.add_systems(
        transparent_pass
            .pipe(record_error)
            .run_if(frame_ok)
            .in_set(RenderSet::Transparent),
    );
    schedule.add_systems(
        readback
            .pipe(record_error)
            .run_if(frame_ok)
            .in_set(RenderSet::Readback),
    );
    schedule
}
