//! GPU copies of the meshes in the scene's [`Meshes`] store.
//!
//! Meshes are immutable once stored, so each is uploaded at most once per vertex stream,
//! and only the streams a visible material needs: the indexed smooth stream for Gouraud
//! and Phong, the de-indexed flat stream (see `shaders/lit.wgsl`) for flat shading.
//!
//! A mesh's triangle clusters ([`MeshClusters`]) are built with its first stream; the
//! streams hold the mesh's triangles, then its clusters' subsets (so a draw of any
//! subset is a range of the stream). Draws of the whole mesh use the first
//! `index_count` / `vertex_count` only. Each subset of the indexed stream has its own
//! copies of the vertices it uses, packed after the mesh's: a software rasteriser
//! shades every vertex between a draw's smallest and largest index, so a subset that
//! indexed the mesh's own vertices would save triangles but not vertex work.

use super::clusters::MeshClusters;
use crate::gpu::data::{
    DeformVertex, FlatExtraVertex, FlatVertex, SmoothExtraVertex, SmoothVertex,
};
use lucent_scene::{Mesh, MeshHandle, Shading};
use std::collections::HashMap;
use std::sync::Arc;
use wgpu::util::DeviceExt;

/// The indexed stream shared by Gouraud and Phong.
pub(crate) struct SmoothBuffers {
    pub vertices: wgpu::Buffer,
    pub indices: wgpu::Buffer,
    /// Indices of the mesh itself (the buffer holds the subsets after them).
    pub index_count: u32,
}

/// The de-indexed stream of flat shading: three vertices per triangle.
pub(crate) struct FlatBuffers {
    pub vertices: wgpu::Buffer,
    /// Vertices of the mesh itself (the buffer holds the subsets after them).
    pub vertex_count: u32,
}

#[derive(Default)]
pub(crate) struct GpuMesh {
    pub smooth: Option<SmoothBuffers>,
    pub flat: Option<FlatBuffers>,
    /// Group 3 of deformed pipelines (see `shaders/lit.wgsl`): the mesh's vertices with
    /// joints and weights, its morph offsets and its indices.
    pub deform: Option<wgpu::BindGroup>,
    /// The second vertex buffer of `MAPS` pipelines for the smooth stream: set 1 and
    /// the tangents of each vertex.
    pub smooth_extra: Option<wgpu::Buffer>,
    /// The second vertex buffer of `MAPS` pipelines for the flat stream: set 1 of each
    /// de-indexed vertex.
    pub flat_extra: Option<wgpu::Buffer>,
    /// Its clusters; `None` for meshes with a skin or morph targets (their triangles
    /// move on the GPU).
    clusters: Option<Arc<MeshClusters>>,
    /// The streams' layout (the mesh's triangles, then its subsets').
    layout: Arc<StreamLayout>,
    /// Bytes of every buffer above.
    bytes: u64,
}

/// A draw's vertex source, borrowed from [`GpuMeshes`].
pub(crate) enum MeshStream<'a> {
    Smooth(&'a SmoothBuffers),
    Flat(&'a FlatBuffers),
}

#[derive(Default)]
pub(crate) struct GpuMeshes {
    meshes: HashMap<MeshHandle, GpuMesh>,
}

/// What one [`GpuMeshes::ensure`] call uploaded.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct MeshUpload {
    /// Streams created (0 or 1).
    pub streams: usize,
    pub bytes: u64,
}

impl GpuMeshes {
    /// Uploads the stream `shading` needs for `mesh` unless it is already there.
    pub fn ensure(
        &mut self,
        device: &wgpu::Device,
        handle: MeshHandle,
        mesh: &Mesh,
        shading: Shading,
    ) -> MeshUpload {
        let entry = self.meshes.entry(handle).or_default();
        entry.cluster(mesh);
        let upload = match shading {
            Shading::Flat if entry.flat.is_none() => {
                let (buffers, bytes) = upload_flat(device, mesh, &entry.layout.triangles);
                entry.flat = Some(buffers);
                MeshUpload { streams: 1, bytes }
            }
            Shading::Gouraud | Shading::Phong if entry.smooth.is_none() => {
                let (buffers, bytes) = upload_smooth(device, mesh, &entry.layout);
                entry.smooth = Some(buffers);
                MeshUpload { streams: 1, bytes }
            }
            _ => MeshUpload::default(),
        };
        entry.bytes += upload.bytes;
        upload
    }

    /// Frees the GPU copies of meshes for which `keep` is false.
    pub fn retain(&mut self, keep: impl Fn(MeshHandle) -> bool) {
        self.meshes.retain(|&h, _| keep(h));
    }

    /// Meshes on the GPU and the bytes of their buffers.
    pub fn memory(&self) -> (usize, u64) {
        (
            self.meshes.len(),
            self.meshes.values().map(|m| m.bytes).sum(),
        )
    }

    /// Uploads the second vertex buffer `MAPS` pipelines read for `shading`'s stream
    /// unless it is already there.
    pub fn ensure_extra(
        &mut self,
        device: &wgpu::Device,
        handle: MeshHandle,
        mesh: &Mesh,
        shading: Shading,
    ) -> MeshUpload {
        let entry = self.meshes.entry(handle).or_default();
        entry.cluster(mesh);
        let uv1 = |i: usize| mesh.uvs1().map_or([0.0; 2], |uvs| uvs[i].to_array());
        let buffer = |contents: &[u8]| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(mesh.name()),
                contents,
                usage: wgpu::BufferUsages::VERTEX,
            })
        };
        let slot = match shading {
            Shading::Flat => &mut entry.flat_extra,
            Shading::Gouraud | Shading::Phong => &mut entry.smooth_extra,
        };
        if slot.is_some() {
            return MeshUpload::default();
        }
        let made = match shading {
            Shading::Flat => {
                let vertices: Vec<FlatExtraVertex> = ordered_indices(mesh, &entry.layout.triangles)
                    .map(|i| FlatExtraVertex {
                        uv1: uv1(i as usize),
                    })
                    .collect();
                buffer(bytemuck::cast_slice(&vertices))
            }
            Shading::Gouraud | Shading::Phong => {
                let vertices: Vec<SmoothExtraVertex> = (entry.layout.vertices.iter())
                    .map(|&i| i as usize)
                    .map(|i| SmoothExtraVertex {
                        uv1: uv1(i),
                        tangent: mesh.tangents().map_or([0.0; 4], |t| t[i].to_array()),
                    })
                    .collect();
                buffer(bytemuck::cast_slice(&vertices))
            }
        };
        let bytes = made.size();
        *slot = Some(made);
        entry.bytes += bytes;
        MeshUpload { streams: 1, bytes }
    }

    /// The second vertex buffer of `MAPS` pipelines for `shading`'s stream, once uploaded.
    pub fn extra(&self, handle: MeshHandle, shading: Shading) -> Option<&wgpu::Buffer> {
        let mesh = self.meshes.get(&handle)?;
        match shading {
            Shading::Flat => mesh.flat_extra.as_ref(),
            Shading::Gouraud | Shading::Phong => mesh.smooth_extra.as_ref(),
        }
    }

    /// Uploads `mesh`'s deformation data unless it is already there.
    pub fn ensure_deform(
        &mut self,
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        handle: MeshHandle,
        mesh: &Mesh,
    ) -> MeshUpload {
        let entry = self.meshes.entry(handle).or_default();
        if entry.deform.is_some() {
            return MeshUpload::default();
        }
        let vertices: Vec<DeformVertex> = (0..mesh.positions().len())
            .map(|v| {
                let (joints, weights) = mesh.skin().map_or(([0; 4], [0.0; 4]), |s| {
                    (s.joints()[v].map(u32::from), s.weights()[v])
                });
                DeformVertex {
                    position: mesh.positions()[v].extend(1.0).to_array(),
                    normal: mesh.normals()[v].extend(0.0).to_array(),
                    joints,
                    weights,
                }
            })
            .collect();
        let mut deltas: Vec<[f32; 4]> = mesh
            .morph_targets()
            .iter()
            .flat_map(|t| {
                t.positions()
                    .iter()
                    .zip(t.normals())
                    .flat_map(|(p, n)| [p.extend(0.0).to_array(), n.extend(0.0).to_array()])
            })
            .collect();
        if deltas.is_empty() {
            // A storage binding cannot be empty.
            deltas.push([0.0; 4]);
        }
        let buffer = |label: &str, contents: &[u8]| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage: wgpu::BufferUsages::STORAGE,
            })
        };
        let buffers = [
            buffer("deform vertices", bytemuck::cast_slice(&vertices)),
            buffer("morph offsets", bytemuck::cast_slice(&deltas)),
            buffer("mesh indices", bytemuck::cast_slice(mesh.indices())),
        ];
        let [a, b, c] = &buffers;
        entry.deform = Some(crate::pipeline::layouts::buffer_group(
            device,
            mesh.name(),
            layout,
            &[a, b, c],
        ));
        let bytes = buffers.iter().map(|b| b.size()).sum();
        entry.bytes += bytes;
        MeshUpload { streams: 1, bytes }
    }

    /// The deformation bind group of `handle`, once uploaded.
    pub fn deform(&self, handle: MeshHandle) -> Option<&wgpu::BindGroup> {
        self.meshes.get(&handle)?.deform.as_ref()
    }

    /// The clusters of `handle`, once one of its streams is on the GPU (`None` for a
    /// deformable mesh).
    pub fn clusters(&self, handle: MeshHandle) -> Option<Arc<MeshClusters>> {
        self.meshes.get(&handle)?.clusters.clone()
    }

    /// Whether the stream `shading` needs for `handle` is on the GPU.
    pub fn has(&self, handle: MeshHandle, shading: Shading) -> bool {
        self.stream(handle, shading).is_some()
    }

    pub fn stream(&self, handle: MeshHandle, shading: Shading) -> Option<MeshStream<'_>> {
        let mesh = self.meshes.get(&handle)?;
        match shading {
            Shading::Flat => mesh.flat.as_ref().map(MeshStream::Flat),
            Shading::Gouraud | Shading::Phong => mesh.smooth.as_ref().map(MeshStream::Smooth),
        }
    }
}

impl GpuMesh {
    /// Builds the clusters and the streams' layout on first use.
    fn cluster(&mut self, mesh: &Mesh) {
        if !self.layout.triangles.is_empty() {
            return;
        }
        if mesh.skin().is_some() || !mesh.morph_targets().is_empty() {
            self.layout = Arc::new(StreamLayout::of(mesh, None));
            return;
        }
        let mut clusters = MeshClusters::build(mesh);
        self.layout = Arc::new(StreamLayout::of(mesh, Some(&mut clusters)));
        self.clusters = Some(Arc::new(clusters));
    }
}

/// What the streams hold, in order: the mesh's triangles and vertices, then each
/// subset's triangles and, for the indexed stream, its own vertex copies.
#[derive(Default)]
struct StreamLayout {
    /// The mesh's triangle behind each triangle of the streams.
    triangles: Vec<u32>,
    /// The mesh's vertex behind each vertex of the indexed stream.
    vertices: Vec<u32>,
    /// The indexed stream's indices (into `vertices`).
    indices: Vec<u32>,
}

impl StreamLayout {
    /// The layout of `mesh` with `clusters`' subsets (their triangle order is moved
    /// here: the streams are its only user).
    fn of(mesh: &Mesh, clusters: Option<&mut MeshClusters>) -> Self {
        let mesh_indices = mesh.indices();
        let mut layout = Self {
            triangles: (0..mesh.triangle_count() as u32).collect(),
            vertices: (0..mesh.positions().len() as u32).collect(),
            indices: mesh_indices.to_vec(),
        };
        let Some(clusters) = clusters else {
            return layout;
        };
        layout.triangles = std::mem::take(&mut clusters.order);
        let mut copy: HashMap<u32, u32> = HashMap::new();
        for range in clusters.subsets() {
            if range.start == 0 {
                continue; // The whole mesh: its own vertices.
            }
            copy.clear();
            for &t in &layout.triangles[range.start as usize..range.end as usize] {
                for &v in &mesh_indices[3 * t as usize..3 * t as usize + 3] {
                    let at = *copy.entry(v).or_insert_with(|| {
                        layout.vertices.push(v);
                        layout.vertices.len() as u32 - 1
                    });
                    layout.indices.push(at);
                }
            }
        }
        layout
    }
}

/// The mesh's vertex indices in the streams' triangle `order`.
fn ordered_indices<'a>(mesh: &'a Mesh, order: &'a [u32]) -> impl Iterator<Item = u32> + 'a {
    let indices = mesh.indices();
    order
        .iter()
        .flat_map(move |&t| indices[3 * t as usize..3 * t as usize + 3].iter().copied())
}

fn upload_smooth(
    device: &wgpu::Device,
    mesh: &Mesh,
    layout: &StreamLayout,
) -> (SmoothBuffers, u64) {
    let vertices: Vec<SmoothVertex> = (layout.vertices.iter())
        .map(|&i| i as usize)
        .map(|i| SmoothVertex {
            position: mesh.positions()[i].to_array(),
            normal: mesh.normals()[i].to_array(),
            uv: uv(mesh, i),
            tint: tint(mesh, i),
        })
        .collect();
    let indices = &layout.indices;
    let bytes =
        std::mem::size_of_val(vertices.as_slice()) + std::mem::size_of_val(indices.as_slice());
    let buffers = SmoothBuffers {
        vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(mesh.name()),
            contents: bytemuck::cast_slice(&vertices),
            usage: wgpu::BufferUsages::VERTEX,
        }),
        indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(mesh.name()),
            contents: bytemuck::cast_slice(indices),
            usage: wgpu::BufferUsages::INDEX,
        }),
        index_count: mesh.indices().len() as u32,
    };
    (buffers, bytes as u64)
}

fn uv(mesh: &Mesh, i: usize) -> [f32; 2] {
    mesh.uvs().map_or([0.0; 2], |uvs| uvs[i].to_array())
}

fn tint(mesh: &Mesh, i: usize) -> [f32; 4] {
    let rgb = mesh
        .colors()
        .map_or([1.0; 3], |colors| colors[i].to_array());
    let alpha = mesh.alphas().map_or(1.0, |alphas| alphas[i]);
    [rgb[0], rgb[1], rgb[2], alpha]
}

/// Every vertex of triangle `(i0, i1, i2)` carries `[p_i0, p_i1, p_i2]` in index order
/// and the colour of `i0`, so the shader lights the triangle at its first vertex
/// whichever vertex provokes.
pub(crate) fn flat_vertices(mesh: &Mesh, order: &[u32]) -> Vec<FlatVertex> {
    let p = mesh.positions();
    let indices = mesh.indices();
    order
        .iter()
        .map(|&t| &indices[3 * t as usize..3 * t as usize + 3])
        .flat_map(|tri| {
            let corners = [tri[0], tri[1], tri[2]].map(|i| p[i as usize].to_array());
            let tint0 = tint(mesh, tri[0] as usize);
            [tri[0], tri[1], tri[2]].map(|i| FlatVertex {
                position: p[i as usize].to_array(),
                corners,
                uv: uv(mesh, i as usize),
                tint0,
            })
        })
        .collect()
}

fn upload_flat(device: &wgpu::Device, mesh: &Mesh, order: &[u32]) -> (FlatBuffers, u64) {
    let vertices = flat_vertices(mesh, order);
    let bytes = std::mem::size_of_val(vertices.as_slice()) as u64;
    let buffers = FlatBuffers {
        vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(mesh.name()),
            contents: bytemuck::cast_slice(&vertices),
            usage: wgpu::BufferUsages::VERTEX,
        }),
        vertex_count: 3 * mesh.triangle_count() as u32,
    };
    (buffers, bytes)
}

impl MeshStream<'_> {
    /// Triangles of one instance of this stream.
    pub fn triangles(&self) -> u64 {
        match self {
            MeshStream::Smooth(b) => b.index_count as u64 / 3,
            MeshStream::Flat(b) => b.vertex_count as u64 / 3,
        }
    }
}

/// The GPU copies of the scene's meshes, as a resource of the world being rendered.
#[derive(bevy_ecs::resource::Resource, Default)]
pub(crate) struct MeshBuffers(pub GpuMeshes);
