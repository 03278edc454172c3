//! The `Queue` systems: per-entity work that turns the scene into draw lists.
//!
//! Both phases go through [`DrawPreparer`], which makes sure the mesh stream, texture
//! and pipeline of each draw exist (built on first use, then cached), and append one
//! object-uniform slot per entity; `upload_objects` sends all slots of the frame in
//! one buffer write.

use crate::RenderError;
use crate::gpu_types::ObjectUniform;
use crate::graph::{
    DrawItem, ExtractedView, FrameLightKinds, FrameStats, MeshBuffers, ObjectBindings, OpaquePhase,
    Pipelines, RenderDevice, TextureBindings, TransparentPhase, missing,
};
use crate::pipeline::{Faces, PipelineKey};
use crate::transparent::{
    SortInputs, TransparentItem, TransparentOrder, by_entity, sort_back_to_front,
};
use bevy_ecs::prelude::*;
use bevy_ecs::system::SystemParam;
use lucent_scene::{
    AlphaMode, Camera, Material, MeshHandle, Meshes, Textures, Transform, TransparencyMode, View,
    WorldBounds,
};

/// View depth of a world point: distance along the camera's forward axis.
pub(crate) fn view_depth(view: &View, point: glam::Vec3) -> f32 {
    (point - view.position).dot(view.forward)
}

impl ObjectBindings {
    /// Starts the frame's slots; the stride honours the adapter's offset alignment.
    fn begin(&mut self, device: &wgpu::Device) {
        let align = device.limits().min_uniform_buffer_offset_alignment as u64;
        self.stride = (std::mem::size_of::<ObjectUniform>() as u64).div_ceil(align) * align;
        self.staging.clear();
    }

    /// Appends a slot for `transform` and `material`; returns its index.
    fn push(&mut self, transform: &Transform, material: &Material) -> u32 {
        let slot = (self.staging.len() as u64 / self.stride) as u32;
        let uniform = ObjectUniform::new(transform, material);
        self.staging.extend_from_slice(bytemuck::bytes_of(&uniform));
        let pad = self.stride as usize - std::mem::size_of::<ObjectUniform>();
        self.staging.extend(std::iter::repeat_n(0u8, pad));
        slot
    }
}

/// Everything needed to turn an entity into a ready draw: the mesh and texture stores,
/// their GPU copies, the pipeline cache and the frame's light kinds.
#[derive(SystemParam)]
pub(crate) struct DrawPreparer<'w> {
    device: Res<'w, RenderDevice>,
    kinds: Res<'w, FrameLightKinds>,
    meshes: Option<Res<'w, Meshes>>,
    textures: Option<Res<'w, Textures>>,
    pipelines: ResMut<'w, Pipelines>,
    mesh_buffers: ResMut<'w, MeshBuffers>,
    gpu_textures: ResMut<'w, TextureBindings>,
}

impl DrawPreparer<'_> {
    /// Makes sure the mesh stream, texture and pipeline for drawing `entity` with
    /// `material`, `alpha` and `faces` exist, and returns the draw using object `slot`.
    fn draw(
        &mut self,
        entity: Entity,
        mesh: MeshHandle,
        material: &Material,
        alpha: AlphaMode,
        faces: Faces,
        slot: u32,
    ) -> Result<DrawItem, RenderError> {
        let key = PipelineKey::new(
            material.shading,
            material.lighting.model(),
            material.unlit,
            self.kinds.0,
            material.diffuse_texture.is_some(),
            alpha,
            faces,
        );
        let gpu = &self.device.0;
        let data = self
            .meshes
            .as_deref()
            .and_then(|m| m.get(mesh))
            .ok_or_else(|| RenderError::MissingMesh {
                entity: format!("{entity}"),
                mesh: mesh.0,
            })?;
        self.mesh_buffers
            .0
            .ensure(&gpu.device, mesh, data, key.shading);
        if let Some(handle) = material.diffuse_texture {
            if data.uvs().is_none() {
                return Err(RenderError::MissingUvs {
                    entity: format!("{entity}"),
                    mesh: data.name().to_owned(),
                });
            }
            let texture = self
                .textures
                .as_deref()
                .and_then(|t| t.get(handle))
                .ok_or_else(|| RenderError::MissingTexture {
                    entity: format!("{entity}"),
                    texture: handle.0,
                })?;
            let layout = &self.pipelines.0.texture_layout;
            self.gpu_textures
                .0
                .ensure(&gpu.device, &gpu.queue, layout, handle, texture);
        }
        self.pipelines.0.get(&gpu.device, key);
        Ok(DrawItem {
            key,
            mesh,
            texture: material.diffuse_texture,
            slot,
        })
    }
}

pub(crate) fn queue_opaque(
    view: Res<ExtractedView>,
    entities: Query<(
        Entity,
        &MeshHandle,
        &Transform,
        &Material,
        Option<&WorldBounds>,
    )>,
    mut preparer: DrawPreparer,
    mut objects: ResMut<ObjectBindings>,
    mut phase: ResMut<OpaquePhase>,
) -> Result<(), RenderError> {
    let view = view.0.ok_or_else(|| missing("the camera view"))?;
    preparer.mesh_buffers.0.begin_frame();
    objects.begin(&preparer.device.0.device);

    let mut items: Vec<(DrawItem, f32, Entity)> = Vec::new();
    for (entity, &mesh, transform, material, bounds) in &entities {
        if material.is_blended() {
            continue;
        }
        let faces = if material.two_sided {
            Faces::Both
        } else {
            Faces::Front
        };
        let slot = objects.push(transform, material);
        let item = preparer.draw(entity, mesh, material, AlphaMode::Opaque, faces, slot)?;
        let depth = bounds.map_or(0.0, |b| view_depth(&view, b.0.center()));
        items.push((item, depth, entity));
    }
    // Group by pipeline to save state changes, then front to back so early depth
    // rejection skips hidden fragments; the entity breaks ties so the order is stable.
    items.sort_unstable_by(|a, b| {
        a.0.key
            .cmp(&b.0.key)
            .then(a.1.total_cmp(&b.1))
            .then(a.2.cmp(&b.2))
    });
    phase.0.clear();
    phase.0.extend(items.iter().map(|(item, _, _)| *item));
    Ok(())
}

/// What changed in the scene since the transparent phase last looked.
#[derive(SystemParam)]
pub(crate) struct SceneChanges<'w, 's> {
    moved: Query<'w, 's, &'static Material, Changed<WorldBounds>>,
    added: Query<'w, 's, &'static Material, Added<WorldBounds>>,
    retinted: Query<'w, 's, (), Changed<Material>>,
    removed_materials: RemovedComponents<'w, 's, Material>,
    removed_meshes: RemovedComponents<'w, 's, MeshHandle>,
}

/// Sorts the transparent entities back to front (or in submission order for
/// `TransparencyMode::Unsorted`) — only when the camera moved or a transparent entity
/// was added, removed, moved or changed material; otherwise last frame's order is kept.
#[allow(clippy::too_many_arguments)]
pub(crate) fn queue_transparent(
    view: Res<ExtractedView>,
    cameras: Query<&Camera>,
    entities: Query<(Entity, &MeshHandle, &Transform, &Material, &WorldBounds)>,
    mut changes: SceneChanges,
    mut order: ResMut<TransparentOrder>,
    mut preparer: DrawPreparer,
    mut objects: ResMut<ObjectBindings>,
    mut phase: ResMut<TransparentPhase>,
    mut stats: ResMut<FrameStats>,
) -> Result<(), RenderError> {
    let view = view.0.ok_or_else(|| missing("the camera view"))?;
    let mode = cameras.single().map(|c| c.transparency).unwrap_or_default();
    let inputs = SortInputs {
        eye: view.position,
        forward: view.forward,
        mode,
    };
    // Every reader must be drained, so no `||` short-circuit here.
    let removed =
        changes.removed_materials.read().count() + changes.removed_meshes.read().count() > 0;
    let membership_changed = order.inputs.is_none()
        || changes.added.iter().any(Material::is_blended)
        || !changes.retinted.is_empty()
        || removed;
    let dirty = membership_changed
        || order.inputs != Some(inputs)
        || changes.moved.iter().any(Material::is_blended);
    stats.transparent_sorted = false;
    if dirty {
        let order = &mut *order;
        if membership_changed {
            order.items.clear();
            order
                .items
                .extend(entities.iter().filter_map(|(entity, _, _, material, _)| {
                    material
                        .is_blended()
                        .then_some(TransparentItem { depth: 0.0, entity })
                }));
            by_entity(&mut order.items);
            order.members.clear();
            order
                .members
                .extend(order.items.iter().map(|item| item.entity));
        }
        // Depths in entity order, so the stable sort breaks ties by entity.
        order.items.clear();
        for &entity in &order.members {
            let (.., bounds) = entities
                .get(entity)
                .map_err(|_| missing("a transparent entity"))?;
            order.items.push(TransparentItem {
                depth: view_depth(&view, bounds.0.center()),
                entity,
            });
        }
        if mode == TransparencyMode::SortedBackToFront {
            sort_back_to_front(&mut order.items);
        }
        order.inputs = Some(inputs);
        stats.transparent_sorted = !order.items.is_empty();
    }

    phase.0.clear();
    for item in &order.items {
        let (entity, &mesh, transform, material, _) = entities
            .get(item.entity)
            .map_err(|_| missing("a sorted transparent entity"))?;
        let slot = objects.push(transform, material);
        // A two-sided mesh draws its back faces first, then its front faces, so a
        // convex one (a glass sphere) composites correctly without user action.
        let passes: &[Faces] = if material.two_sided {
            &[Faces::Back, Faces::Front]
        } else {
            &[Faces::Front]
        };
        for &faces in passes {
            let draw = preparer.draw(entity, mesh, material, AlphaMode::Blend, faces, slot)?;
            phase.0.push(draw);
        }
    }
    Ok(())
}

/// Sends the frame's object slots to the GPU in one write (growing the buffer when
/// needed) and finishes the upload statistics.
pub(crate) fn upload_objects(
    device: Res<RenderDevice>,
    pipelines: Res<Pipelines>,
    mesh_buffers: Res<MeshBuffers>,
    mut objects: ResMut<ObjectBindings>,
    mut stats: ResMut<FrameStats>,
) -> Result<(), RenderError> {
    let gpu = &device.0;
    let objects = &mut *objects;
    let needed = (objects.staging.len() as u64 / objects.stride.max(1)).max(1) as usize;
    if objects.buffer.is_none() || objects.capacity < needed {
        let capacity = needed.next_power_of_two();
        let buffer = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("object uniforms"),
            size: capacity as u64 * objects.stride,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        objects.bind_group = Some(gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("object"),
            layout: &pipelines.0.object_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &buffer,
                    offset: 0,
                    size: wgpu::BufferSize::new(std::mem::size_of::<ObjectUniform>() as u64),
                }),
            }],
        }));
        objects.buffer = Some(buffer);
        objects.capacity = capacity;
    }
    if !objects.staging.is_empty()
        && let Some(buffer) = &objects.buffer
    {
        gpu.queue.write_buffer(buffer, 0, &objects.staging);
    }
    stats.mesh_uploads = mesh_buffers.0.uploads_this_frame();
    stats.pipelines_built = pipelines.0.built_count();
    Ok(())
}
