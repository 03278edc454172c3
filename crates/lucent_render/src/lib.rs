//! # lucent_render — Lucent's wgpu renderer
//!
//! Owns everything GPU: the device ([`GpuContext`]), the typed pipeline cache
//! ([`PipelineKey`] → pipeline, built lazily), GPU copies of meshes, the offscreen target
//! and the readback. It reads the scene from a bevy_ecs `World` through the components
//! of `lucent_scene` and never changes them.
//!
//! A frame is the [`RenderFrame`] schedule: plain systems ordered by [`RenderSet`]
//! (see [`graph`]). Render state lives as resources in the same world, so the renderer
//! keeps its caches (pipelines, uploaded meshes, targets) from frame to frame.
//!
//! What it does *not* do: load files (see `lucent_scene::scene_file`), open windows, or
//! define what a pixel should be — that is SPEC.md, checked by the CPU reference
//! renderer in `lucent_reference`.

mod error;
mod gpu;
mod gpu_types;
pub mod graph;
mod mesh_buffers;
mod passes;
mod pipeline;
mod prepare;
mod queue;
mod target;
mod textures;
pub mod transparent;

pub use error::RenderError;
pub use gpu::{AdapterSummary, BackendChoice, GpuContext, list_adapters};
pub use graph::{FrameStats, RenderFrame, RenderSet};
pub use pipeline::{COLOR_FORMAT, DEPTH_FORMAT, Faces, LIT_WGSL, LightKinds, PipelineKey};

use bevy_ecs::prelude::*;
use graph::{
    ExtractedView, FrameBindings, FrameEncoder, FrameErrors, FrameOutput, FrameRequest,
    MeshBuffers, ObjectBindings, OpaquePhase, Pipelines, RenderDevice, Target, TransparentPhase,
};
use image::RgbaImage;
use transparent::TransparentOrder;

/// Renders worlds through one GPU device.
///
/// ```no_run
/// # fn main() -> Result<(), Box<dyn std::error::Error>> {
/// use lucent_render::{BackendChoice, GpuContext, Renderer};
/// let mut world = bevy_ecs::world::World::new();
/// lucent_scene::showcase::showcase()?.spawn(&mut world);
/// let mut renderer = Renderer::new(GpuContext::new(BackendChoice::Auto)?);
/// let image = renderer.render(&mut world, 800, 600)?;
/// image.save("showcase.png")?;
/// # Ok(()) }
/// ```
pub struct Renderer {
    gpu: GpuContext,
    schedule: Schedule,
}

impl Renderer {
    pub fn new(gpu: GpuContext) -> Self {
        Self {
            gpu,
            schedule: graph::build_schedule(),
        }
    }

    pub fn gpu(&self) -> &GpuContext {
        &self.gpu
    }

    /// Draws one frame of `world` at `width × height` and returns the image (RGBA8, row 0
    /// at the top). The world's render caches are created on first use and kept.
    ///
    /// A frame ends like a Bevy app's update: `World::clear_trackers` runs, so change
    /// detection (`Changed`, `Added`, removals) is relative to the previous frame.
    pub fn render(
        &mut self,
        world: &mut World,
        width: u32,
        height: u32,
    ) -> Result<RgbaImage, RenderError> {
        self.install(world);
        world.insert_resource(FrameRequest { width, height });
        world.insert_resource(FrameErrors::default());
        world.resource_mut::<FrameOutput>().0 = None;
        // The scope is thread-local: it catches exactly this frame's validation errors,
        // even while other threads render with the same device.
        let scope = self
            .gpu
            .device
            .push_error_scope(wgpu::ErrorFilter::Validation);
        self.schedule.run(world);
        let validation = pollster::block_on(scope.pop());
        // Change detection and removal events are per frame, as in a Bevy app.
        world.clear_trackers();
        if let Some(error) = world.resource_mut::<FrameErrors>().0.take() {
            // Drop a half-recorded frame so the next one starts clean.
            world.resource_mut::<FrameEncoder>().0 = None;
            return Err(error);
        }
        if let Some(error) = validation {
            return Err(RenderError::Validation(error.to_string()));
        }
        self.gpu.check_errors()?;
        world
            .resource_mut::<FrameOutput>()
            .0
            .take()
            .ok_or_else(|| RenderError::Readback("the frame produced no image".into()))
    }

    /// Statistics of the last frame rendered into `world`.
    pub fn stats(world: &World) -> FrameStats {
        world
            .get_resource::<FrameStats>()
            .copied()
            .unwrap_or_default()
    }

    fn install(&self, world: &mut World) {
        let installed = world
            .get_resource::<RenderDevice>()
            .is_some_and(|d| d.0.device == self.gpu.device);
        if installed {
            return;
        }
        world.insert_resource(RenderDevice(self.gpu.clone()));
        world.insert_resource(Pipelines(pipeline::PipelineCache::new(&self.gpu.device)));
        world.insert_resource(MeshBuffers::default());
        let textures = textures::GpuTextures::new(
            &self.gpu.device,
            &self.gpu.queue,
            &world.resource::<Pipelines>().0.texture_layout,
        );
        world.insert_resource(graph::TextureBindings(textures));
        world.insert_resource(Target::default());
        world.insert_resource(ExtractedView::default());
        world.insert_resource(graph::FrameLightKinds::default());
        world.insert_resource(FrameBindings::default());
        world.insert_resource(ObjectBindings::default());
        world.insert_resource(OpaquePhase::default());
        world.insert_resource(TransparentPhase::default());
        world.insert_resource(TransparentOrder::default());
        world.insert_resource(FrameEncoder::default());
        world.insert_resource(FrameOutput::default());
        world.insert_resource(FrameStats::default());
    }
}
