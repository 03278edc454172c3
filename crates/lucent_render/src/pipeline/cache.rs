//! [`PipelineCache`]: builds the render pipeline of a [`PipelineKey`] on first use and
//! keeps it, per target format and sample count. A pipeline is built only when a
//! visible entity needs it: a scene without flat materials never compiles the flat
//! pipeline.

use super::descriptor::build_pipeline;
use super::key::PipelineKey;
use super::layouts::{BindGroupLayouts, PipelineLayouts};
use crate::gpu::formats::COLOR_FORMAT;
use crate::gpu::shaders::LIT_WGSL;
use std::collections::HashMap;

/// Builds pipelines on demand and keeps them; holds the layouts they share.
pub struct PipelineCache {
    module: wgpu::ShaderModule,
    /// The bind-group layouts of groups 0–4, which the stages that make bind groups use.
    pub(crate) layouts: BindGroupLayouts,
    pipeline_layouts: PipelineLayouts,
    /// By target format and key: switching a camera's output encoding back and forth
    /// builds each pipeline once per format.
    pipelines: HashMap<(wgpu::TextureFormat, u32, PipelineKey), wgpu::RenderPipeline>,
    format: wgpu::TextureFormat,
    /// Samples per pixel of the target the pipelines draw into.
    samples: u32,
}

impl PipelineCache {
    /// Compiles `lit.wgsl` and creates the bind-group layouts; builds no pipeline yet.
    pub fn new(device: &wgpu::Device) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("lit.wgsl"),
            source: wgpu::ShaderSource::Wgsl(LIT_WGSL.into()),
        });
        let layouts = BindGroupLayouts::new(device);
        let pipeline_layouts = PipelineLayouts::new(device, &layouts);
        Self {
            module,
            layouts,
            pipeline_layouts,
            pipelines: HashMap::new(),
            format: COLOR_FORMAT,
            samples: 1,
        }
    }

    /// Makes [`PipelineCache::ensure`] and [`PipelineCache::built`] use pipelines that
    /// draw into `format` with `samples` per pixel (a camera switched its output
    /// encoding or multisampling); those built for others are kept. Returns whether it
    /// changed.
    pub fn set_color_format(&mut self, format: wgpu::TextureFormat, samples: u32) -> bool {
        if self.format == format && self.samples == samples {
            return false;
        }
        self.format = format;
        self.samples = samples;
        true
    }

    /// Where `key`'s pipeline is kept: under the current target's format and samples,
    /// except the shadow pass's, which draws into single-sampled depth maps.
    fn slot(&self, key: PipelineKey) -> (wgpu::TextureFormat, u32, PipelineKey) {
        use super::key::DrawVariant;
        if let DrawVariant::Shadow | DrawVariant::ShadowTransmit = key.variant {
            (COLOR_FORMAT, 1, key)
        } else {
            (self.format, self.samples, key)
        }
    }

    /// Builds the pipeline for `key` unless it exists; returns whether it was built now.
    pub fn ensure(&mut self, device: &wgpu::Device, key: PipelineKey) -> bool {
        let slot = self.slot(key);
        if self.pipelines.contains_key(&slot) {
            return false;
        }
        let pipeline = build_pipeline(
            device,
            &self.module,
            &self.pipeline_layouts,
            key,
            slot.0,
            slot.1,
        );
        self.pipelines.insert(slot, pipeline);
        true
    }

    /// The pipeline for `key` if it has been built.
    pub fn built(&self, key: PipelineKey) -> Option<&wgpu::RenderPipeline> {
        self.pipelines.get(&self.slot(key))
    }

    /// The keys of the pipelines built so far for the current target format, sorted.
    pub fn keys(&self) -> Vec<PipelineKey> {
        let mut keys: Vec<PipelineKey> = self
            .pipelines
            .keys()
            .filter(|(format, samples, _)| *format == self.format && *samples == self.samples)
            .map(|(_, _, key)| *key)
            .collect();
        keys.sort();
        keys
    }

    /// How many pipelines have been built so far, for every format.
    pub fn built_count(&self) -> usize {
        self.pipelines.len()
    }
}

/// The pipeline cache, as a resource of the world being rendered.
#[derive(bevy_ecs::resource::Resource)]
pub(crate) struct Pipelines(pub PipelineCache);
