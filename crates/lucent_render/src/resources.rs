//! The frame's resources: what the render systems share, read and keep between frames.
//!
//! Everything here lives as a bevy_ecs resource in the world being rendered, installed
//! by [`crate::Renderer`] on first use. The systems of `prepare`, `instances`, `queue`
//! and `passes` read and write these; [`crate::graph`] only orders the systems.

use crate::RenderError;
use crate::gpu::GpuContext;
use crate::mesh_buffers::GpuMeshes;
use crate::pipeline::{LightKinds, PipelineCache, PipelineKey};
use crate::target::RenderTarget;
use crate::textures::GpuTextures;
use bevy_ecs::prelude::*;
use lucent_scene::{MeshHandle, View};

/// The GPU device, as a resource of the world being rendered.
#[derive(Resource, Clone)]
pub struct RenderDevice(pub GpuContext);

/// Size of the image the next frame renders.
#[derive(Resource, Clone, Copy, Debug)]
pub struct FrameRequest {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

/// When the last `lap` of the frame schedule ended (see [`crate::graph`]).
#[derive(Resource)]
pub(crate) struct FrameClock(pub std::time::Instant);

/// Whether the last `render_frame` into this world failed (then there is no image to
/// read back: the target holds an older frame).
#[derive(Resource, Clone, Copy, Default, Debug)]
pub(crate) struct LastFrameFailed(pub bool);

/// Frames rendered into this world so far.
#[derive(Resource, Clone, Copy, Default, Debug)]
pub(crate) struct FrameCount(pub u64);

/// The first error of the current frame, if any.
#[derive(Resource, Default, Debug)]
pub struct FrameErrors(pub Option<RenderError>);

/// How the renderer records draws.
#[derive(Resource, Clone, Copy, Debug, PartialEq, Eq)]
pub struct RenderOptions {
    /// One instanced draw per (pipeline, mesh, texture) group — the default. `false`
    /// draws every instance with a draw call of its own (same order, same image): a
    /// debugging aid and the baseline that instancing is measured against.
    pub batching: bool,
    /// Inside each opaque draw, instances go nearest first (by view depth of their box
    /// centre) so the depth test rejects hidden fragments before shading — the default.
    /// `false` keeps them in a fixed order (fewer draw-list uploads while the camera
    /// moves, more overdraw).
    pub opaque_front_to_back: bool,
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self {
            batching: true,
            opaque_front_to_back: true,
        }
    }
}

#[derive(Resource)]
pub(crate) struct Pipelines(pub PipelineCache);

#[derive(Resource, Default)]
pub(crate) struct MeshBuffers(pub GpuMeshes);

#[derive(Resource)]
pub(crate) struct TextureBindings(pub GpuTextures);

#[derive(Resource, Default)]
pub(crate) struct Target(pub Option<RenderTarget>);

/// The camera of this frame, derived in `prepare_view`.
#[derive(Resource, Clone, Copy, Default)]
pub(crate) struct ExtractedView(pub Option<View>);

/// Which light kinds this frame has (a pipeline-key axis), set by `prepare_lights`.
#[derive(Resource, Clone, Copy, Default)]
pub(crate) struct FrameLightKinds(pub LightKinds);

/// Frame uniform, light buffer and their bind group (group 0). Each buffer remembers
/// what it holds, so a frame whose camera and lights kept still writes nothing.
#[derive(Resource, Default)]
pub(crate) struct FrameBindings {
    pub uniform: Option<wgpu::Buffer>,
    pub uniform_contents: Vec<u8>,
    pub lights: Option<wgpu::Buffer>,
    pub light_capacity: usize,
    pub light_contents: Vec<u8>,
    pub bind_group: Option<wgpu::BindGroup>,
}

/// One instanced draw: `instances` is a range of the frame's draw list.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct DrawItem {
    pub key: PipelineKey,
    pub mesh: MeshHandle,
    /// The textures it samples (`key.textured`, `key.emissive_textured`).
    pub texture: crate::textures::TextureSet,
    pub instances: std::ops::Range<u32>,
    /// A range of the mesh's triangles, or `None` for all of them.
    pub triangles: Option<std::ops::Range<u32>>,
}

/// Draws of the opaque phase: one per (pipeline, mesh, texture) group.
#[derive(Resource, Default)]
pub(crate) struct OpaquePhase(pub Vec<DrawItem>);

/// Draws of the transparent phase, back to front; consecutive instances that share a
/// pipeline, mesh and texture are one draw.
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
