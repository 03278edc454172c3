//! Phase items: the draws of the opaque and transparent phases, as plain data the queue
//! stage produces and the passes consume, and the frame's draw list they index.

use crate::assets::TextureSet;
use crate::gpu::array::GpuArray;
use crate::pipeline::PipelineKey;
use bevy_ecs::prelude::*;
use lucent_scene::MeshHandle;

/// One instanced draw: `instances` is a range of the frame's draw list.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct DrawItem {
    pub key: PipelineKey,
    pub mesh: MeshHandle,
    /// The textures it samples (`key.textured`, `key.emissive_textured`).
    pub texture: TextureSet,
    pub instances: std::ops::Range<u32>,
    /// A range of the mesh stream's triangles (the mesh's own, or one of its clusters'
    /// subsets after them), or `None` for all of the mesh's.
    pub triangles: Option<std::ops::Range<u32>>,
    /// What cluster culling left out of the instances this draw stands for. A draw
    /// with no instances only carries this (it is not recorded).
    pub culled: Culled,
}

/// Clusters and triangles that back-face culling kept from the rasteriser (summed over
/// instances).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct Culled {
    pub clusters: usize,
    pub triangles: u64,
}

impl Culled {
    /// `count` instances' worth of `clusters` clusters with `triangles` triangles.
    pub fn of(clusters: usize, triangles: u32, count: usize) -> Self {
        Self {
            clusters: clusters * count,
            triangles: triangles as u64 * count as u64,
        }
    }
}

impl std::ops::AddAssign for Culled {
    fn add_assign(&mut self, other: Self) {
        self.clusters += other.clusters;
        self.triangles += other.triangles;
    }
}

impl DrawItem {
    /// Whether the draw has no instance or no triangle: it carries only what culling
    /// left out, and is not recorded.
    pub fn submits_nothing(&self) -> bool {
        self.instances.is_empty() || self.triangles.as_ref().is_some_and(|t| t.is_empty())
    }

    /// A draw of every triangle of `mesh` for no instance yet.
    pub fn whole(key: PipelineKey, mesh: MeshHandle, texture: TextureSet) -> Self {
        Self {
            key,
            mesh,
            texture,
            instances: 0..0,
            triangles: None,
            culled: Culled::default(),
        }
    }

    /// Appends the draws of `count` consecutive draw-list entries from `start`: one
    /// instanced draw, or one draw each without batching.
    pub fn push_run(
        draws: &mut Vec<DrawItem>,
        key: PipelineKey,
        mesh: MeshHandle,
        texture: TextureSet,
        start: u32,
        count: usize,
        batching: bool,
    ) {
        let end = start + count as u32;
        let item = |instances| DrawItem {
            instances,
            ..DrawItem::whole(key, mesh, texture)
        };
        if batching {
            draws.push(item(start..end));
        } else {
            draws.extend((start..end).map(|i| item(i..i + 1)));
        }
    }
}

/// Draws of the opaque phase: one per (pipeline, mesh, texture) group.
#[derive(Resource, Default)]
pub(crate) struct OpaquePhase(pub Vec<DrawItem>);

/// Draws of the transparent phase, back to front; consecutive instances that share a
/// pipeline, mesh and texture are one draw.
#[derive(Resource, Default)]
pub(crate) struct TransparentPhase(pub Vec<DrawItem>);

/// This frame's instance slots in draw order: opaque groups, then the transparent
/// order. Draws are ranges of it; the shader reads `instances[draw_list[i]]`.
#[derive(Resource)]
pub(crate) struct DrawList {
    pub opaque: Vec<u32>,
    pub transparent: Vec<u32>,
    /// A queue step rebuilt `opaque` or `transparent` this frame; otherwise the GPU
    /// copy is current and the upload step does not look at the lists.
    pub rebuilt: bool,
    /// `opaque` then `transparent`, the upload step's scratch list.
    pub combined: Vec<u32>,
    pub gpu: GpuArray<u32>,
    /// Group 1: instance data, materials, this list and the poses, with the buffers it
    /// was made over (remade when one is replaced — also by another view's upload, in
    /// a frame of several views, as the instance buffers are shared).
    pub bind_group: Option<(wgpu::BindGroup, [wgpu::Buffer; 4])>,
}

impl DrawList {
    /// Bytes held on the CPU (the phase lists and the mirror) and on the GPU.
    pub fn memory(&self) -> (u64, u64) {
        let lists =
            (self.opaque.capacity() + self.transparent.capacity() + self.combined.capacity()) * 4;
        let (cpu, gpu) = self.gpu.memory();
        (lists as u64 + cpu, gpu)
    }

    /// Marks for upload the list the GPU reads: `opaque`, `transparent`, then `tail`
    /// (occlusion culling's second phase); only the span that differs from the last one
    /// is written.
    pub fn stage(&mut self, tail: &[u32]) {
        self.combined.clear();
        self.combined.extend_from_slice(&self.opaque);
        self.combined.extend_from_slice(&self.transparent);
        self.combined.extend_from_slice(tail);
        self.gpu.replace(&self.combined);
    }

    /// Where the transparent phase's entries start in the list.
    pub fn transparent_base(&self) -> u32 {
        self.opaque.len() as u32
    }
}

impl Default for DrawList {
    fn default() -> Self {
        Self {
            opaque: Vec::new(),
            transparent: Vec::new(),
            rebuilt: false,
            combined: Vec::new(),
            gpu: GpuArray::new("draw list"),
            bind_group: None,
        }
    }
}
