//! [`DrawPreparer`]: what the queue systems use to make a draw ready — its mesh stream,
//! textures and pipeline, each built on first use and then cached.

use crate::assets::instances::InstanceRecord;
use crate::assets::{MeshBuffers, TextureBindings, TextureSet};
use crate::error::{RenderError, missing};
use crate::gpu::RenderDevice;
use crate::pipeline::layouts::buffer_group;
use crate::pipeline::{PipelineKey, Pipelines};
use crate::stats::FrameStats;
use bevy_ecs::prelude::*;
use bevy_ecs::system::SystemParam;
use lucent_scene::{MeshHandle, Meshes, Textures};

/// Everything needed to make a draw ready: the mesh and texture stores, their GPU
/// copies and the pipeline cache. Each is built on first use, then cached.
#[derive(SystemParam)]
pub(crate) struct DrawPreparer<'w> {
    device: Res<'w, RenderDevice>,
    meshes: Option<Res<'w, Meshes>>,
    textures: Option<Res<'w, Textures>>,
    pipelines: ResMut<'w, Pipelines>,
    mesh_buffers: ResMut<'w, MeshBuffers>,
    gpu_textures: ResMut<'w, TextureBindings>,
    pub(crate) stats: ResMut<'w, FrameStats>,
}

impl DrawPreparer<'_> {
    /// The device and its queue (cheap handles).
    pub(crate) fn device(&self) -> (wgpu::Device, wgpu::Queue) {
        (self.device.0.device.clone(), self.device.0.queue.clone())
    }

    /// A group 1 (instances, materials, a draw list, poses) over `buffers`.
    pub(crate) fn instance_group(&self, buffers: &[wgpu::Buffer; 4]) -> wgpu::BindGroup {
        let [a, b, c, d] = buffers;
        let layout = &self.pipelines.0.layouts.instance;
        buffer_group(&self.device.0.device, "instances", layout, &[a, b, c, d])
    }

    /// The layout of group 1 (instances, materials, a draw list, poses).
    pub(crate) fn instance_layout(&self) -> &wgpu::BindGroupLayout {
        &self.pipelines.0.layouts.instance
    }

    /// The shadow pass's group 0 over a map's frame `uniform`.
    pub(crate) fn shadow_frame_group(&self, uniform: &wgpu::Buffer) -> wgpu::BindGroup {
        let layout = &self.pipelines.0.layouts.shadow_frame;
        buffer_group(&self.device.0.device, "shadow frame", layout, &[uniform])
    }

    /// The clusters of `handle`, once a stream of it was prepared.
    pub(crate) fn clusters(
        &self,
        handle: MeshHandle,
    ) -> Option<std::sync::Arc<crate::assets::clusters::MeshClusters>> {
        self.mesh_buffers.0.clusters(handle)
    }

    /// The scene's mesh behind `handle`.
    pub(crate) fn mesh(&self, handle: MeshHandle) -> Option<&lucent_scene::Mesh> {
        self.meshes.as_deref().and_then(|m| m.get(handle))
    }

    /// Makes sure the mesh stream, texture and (when `pipeline`) the pipeline of a draw
    /// exist; `record` names the entity in errors. Draws that only the
    /// order-independent techniques record build their variants in the technique's
    /// prepare system.
    pub(crate) fn prepare(
        &mut self,
        record: &InstanceRecord,
        key: PipelineKey,
        mesh: MeshHandle,
        texture: TextureSet,
        pipeline: bool,
    ) -> Result<(), RenderError> {
        let gpu = &self.device.0;
        let entity = || format!("{}", record.entity);
        let stream_ready = self.mesh_buffers.0.has(mesh, key.shading);
        let deform_ready = !key.deformed() || self.mesh_buffers.0.deform(mesh).is_some();
        let extra_ready = !key.maps || self.mesh_buffers.0.extra(mesh, key.shading).is_some();
        // What the material needs of the mesh was checked when the instance entered the
        // store (`assets/drawable.rs`).
        if !stream_ready || !deform_ready || !extra_ready {
            let data = self
                .meshes
                .as_deref()
                .and_then(|m| m.get(mesh))
                .ok_or_else(|| RenderError::MissingMesh {
                    entity: entity(),
                    mesh: mesh.0,
                })?;
            if !stream_ready {
                let upload = self
                    .mesh_buffers
                    .0
                    .ensure(&gpu.device, mesh, data, key.shading);
                self.stats.mesh_uploads += upload.streams;
                self.stats.bytes_uploaded += upload.bytes;
            }
            if !deform_ready {
                let layout = &self.pipelines.0.layouts.deform;
                let upload = self
                    .mesh_buffers
                    .0
                    .ensure_deform(&gpu.device, layout, mesh, data);
                self.stats.mesh_uploads += upload.streams;
                self.stats.bytes_uploaded += upload.bytes;
            }
            if !extra_ready {
                let upload = self
                    .mesh_buffers
                    .0
                    .ensure_extra(&gpu.device, mesh, data, key.shading);
                self.stats.mesh_uploads += upload.streams;
                self.stats.bytes_uploaded += upload.bytes;
            }
        }
        // The set's bind group exists only once every texture of it was uploaded.
        if self.gpu_textures.0.group(texture).is_none() {
            for handle in texture.handles() {
                let image = self
                    .textures
                    .as_deref()
                    .and_then(|t| t.get(handle))
                    .ok_or_else(|| RenderError::MissingTexture {
                        entity: entity(),
                        texture: handle.0,
                    })?;
                self.stats.bytes_uploaded +=
                    self.gpu_textures
                        .0
                        .ensure(&gpu.device, &gpu.queue, handle, image);
            }
            let layout = &self.pipelines.0.layouts.texture;
            if !self
                .gpu_textures
                .0
                .ensure_group(&gpu.device, layout, texture)
            {
                return Err(missing("a texture of the draw's set"));
            }
        }
        if pipeline && self.pipelines.0.ensure(&gpu.device, key) {
            self.stats.pipelines_created += 1;
        }
        Ok(())
    }
}
