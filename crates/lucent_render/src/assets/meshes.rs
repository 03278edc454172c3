//! GPU copies of the meshes in the scene's [`Meshes`] store.
//!
//! Meshes are immutable once stored, so each is uploaded at most once per vertex stream,
//! and only the streams a visible material needs: the indexed smooth stream for Gouraud
//! and Phong, the de-indexed flat stream (see `shaders/lit.wgsl`) for flat shading.

use crate::gpu::data::{
    DeformVertex, FlatExtraVertex, FlatVertex, SmoothExtraVertex, SmoothVertex,
};
use lucent_scene::{Mesh, MeshHandle, Shading};
use std::collections::HashMap;
use wgpu::util::DeviceExt;

/// The indexed stream shared by Gouraud and Phong.
pub(crate) struct SmoothBuffers {
    pub vertices: wgpu::Buffer,
    pub indices: wgpu::Buffer,
    pub index_count: u32,
}

/// The de-indexed stream of flat shading: three vertices per triangle.
pub(crate) struct FlatBuffers {
    pub vertices: wgpu::Buffer,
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
        let upload = match shading {
            Shading::Flat if entry.flat.is_none() => {
                let (buffers, bytes) = upload_flat(device, mesh);
                entry.flat = Some(buffers);
                MeshUpload { streams: 1, bytes }
            }
            Shading::Gouraud | Shading::Phong if entry.smooth.is_none() => {
                let (buffers, bytes) = upload_smooth(device, mesh);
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
                let vertices: Vec<FlatExtraVertex> = mesh
                    .indices()
                    .iter()
                    .map(|&i| FlatExtraVertex {
                        uv1: uv1(i as usize),
                    })
                    .collect();
                buffer(bytemuck::cast_slice(&vertices))
            }
            Shading::Gouraud | Shading::Phong => {
                let vertices: Vec<SmoothExtraVertex> = (0..mesh.positions().len())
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

fn upload_smooth(device: &wgpu::Device, mesh: &Mesh) -> (SmoothBuffers, u64) {
    let vertices: Vec<SmoothVertex> = (0..mesh.positions().len())
        .map(|i| SmoothVertex {
            position: mesh.positions()[i].to_array(),
            normal: mesh.normals()[i].to_array(),
            uv: uv(mesh, i),
            tint: tint(mesh, i),
        })
        .collect();
    let bytes = std::mem::size_of_val(vertices.as_slice()) + std::mem::size_of_val(mesh.indices());
    let buffers = SmoothBuffers {
        vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(mesh.name()),
            contents: bytemuck::cast_slice(&vertices),
            usage: wgpu::BufferUsages::VERTEX,
        }),
        indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(mesh.name()),
            contents: bytemuck::cast_slice(mesh.indices()),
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
pub(crate) fn flat_vertices(mesh: &Mesh) -> Vec<FlatVertex> {
    let p = mesh.positions();
    mesh.indices()
        .chunks_exact(3)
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

fn upload_flat(device: &wgpu::Device, mesh: &Mesh) -> (FlatBuffers, u64) {
    let vertices = flat_vertices(mesh);
    let bytes = std::mem::size_of_val(vertices.as_slice()) as u64;
    let buffers = FlatBuffers {
        vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(mesh.name()),
            contents: bytemuck::cast_slice(&vertices),
            usage: wgpu::BufferUsages::VERTEX,
        }),
        vertex_count: vertices.len() as u32,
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
