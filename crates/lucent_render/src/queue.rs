//! The `Queue` systems: visibility, draw lists and uploads.
//!
//! ```text
//! cull_instances      frustum test of every instance's world box → visible slots
//! queue_opaque        visible opaque slots grouped by (pipeline, mesh, texture), front
//!                     to back inside a group → one instanced draw per group
//! queue_transparent   visible blended slots back to front (radix sort, ties by entity);
//!                     runs of equal (pipeline, mesh, texture) → one instanced draw each;
//!                     `SortedTriangles`: every visible blended triangle instead
//!                     (`triangles.rs`)
//! upload_instances    changed instances and materials, and the changed span of the
//!                     draw list, to the GPU
//! ```
//!
//! Each step reuses last frame's result when nothing it depends on changed (camera,
//! light kinds, options, the instances it reads), so a static frame culls, groups and
//! sorts nothing and uploads nothing; what is left per entity is bevy's change-tick
//! check in `sync_instances`. When a list is rebuilt, `upload_instances` sends only the
//! span of the draw list that differs from last frame's.

use crate::RenderError;
use crate::draw_preparer::DrawPreparer;
use crate::frustum::Frustum;
use crate::gpu_array::GpuArray;
use crate::instances::{Instances, SlotKind};
use crate::pipeline::PipelineKey;
use crate::resources::{
    DrawItem, ExtractedView, FrameLightKinds, OpaquePhase, Pipelines, RenderDevice, RenderOptions,
    TransparentPhase, missing,
};
use crate::stats::FrameStats;
use crate::textures::TextureSet;
use crate::transparent::{TransparentItem, by_entity, sort_back_to_front};
use bevy_ecs::prelude::*;
use lucent_scene::{Camera, MeshHandle, TransparencyMode, View};
use std::collections::HashMap;

/// View depth of a world point: distance along the camera's forward axis.
pub(crate) fn view_depth(view: &View, point: glam::Vec3) -> f32 {
    (point - view.position).dot(view.forward)
}

/// What every queue result depends on besides the instances.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct QueueInputs {
    view: View,
    lights: crate::pipeline::LightKinds,
    mode: TransparencyMode,
    options: RenderOptions,
}

/// The visible instances of this frame and what their lists were computed for.
#[derive(Resource, Default)]
pub(crate) struct Visibility {
    inputs: Option<QueueInputs>,
    /// `inputs` differs from last frame's.
    pub inputs_changed: bool,
    /// Visible opaque slots, ascending.
    pub opaque: Vec<u32>,
    /// `opaque` differs from last frame's.
    pub opaque_changed: bool,
    previous_opaque: Vec<u32>,
    /// Whether each slot's blended instance is visible (by slot).
    pub blended_visible: Vec<bool>,
    /// Visible blended instances.
    pub blended: usize,
    pub culled: usize,
}

impl Visibility {
    /// The camera's transparency mode this frame (once `cull_instances` ran).
    pub fn mode(&self) -> Option<TransparencyMode> {
        self.inputs.map(|i| i.mode)
    }
}

/// This frame's instance slots in draw order: opaque groups, then the transparent
/// order. Draws are ranges of it; the shader reads `instances[draw_list[i]]`.
#[derive(Resource)]
pub(crate) struct DrawList {
    pub opaque: Vec<u32>,
    pub transparent: Vec<u32>,
    /// A queue step rebuilt `opaque` or `transparent` this frame; otherwise the GPU
    /// copy is current and the upload step does not look at the lists.
    pub rebuilt: bool,
    combined: Vec<u32>,
    pub gpu: GpuArray<u32>,
    pub bind_group: Option<wgpu::BindGroup>,
}

impl DrawList {
    /// Bytes held on the CPU (the phase lists and the mirror) and on the GPU.
    pub fn memory(&self) -> (u64, u64) {
        let lists =
            (self.opaque.capacity() + self.transparent.capacity() + self.combined.capacity()) * 4;
        let (cpu, gpu) = self.gpu.memory();
        (lists as u64 + cpu, gpu)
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

/// Makes the next frame cull, group and sort everything afresh (after a failed frame,
/// whose partial results must not be reused).
pub(crate) fn invalidate(world: &mut World) {
    if let Some(mut visibility) = world.get_resource_mut::<Visibility>() {
        visibility.forget();
    }
    if let Some(mut order) = world.get_resource_mut::<TransparentOrder>() {
        order.forget();
    }
}

impl Visibility {
    /// Makes the next cull, grouping and pipeline preparation start afresh.
    pub(crate) fn forget(&mut self) {
        self.inputs = None;
    }
}

impl TransparentOrder {
    /// Makes the next transparent queue sort and prepare afresh.
    pub(crate) fn forget(&mut self) {
        self.members.clear();
    }
}

/// Tests every instance's world box against the view frustum — only when the camera,
/// the options or some instance changed; otherwise last frame's lists stand.
pub(crate) fn cull_instances(
    view: Res<ExtractedView>,
    cameras: Query<&Camera>,
    kinds: Res<FrameLightKinds>,
    options: Res<RenderOptions>,
    instances: Res<Instances>,
    mut visibility: ResMut<Visibility>,
    mut stats: ResMut<FrameStats>,
) -> Result<(), RenderError> {
    let view = view.0.ok_or_else(|| missing("the camera view"))?;
    let inputs = QueueInputs {
        view,
        lights: kinds.0,
        mode: cameras.single().map(|c| c.transparency).unwrap_or_default(),
        options: *options,
    };
    let visibility = &mut *visibility;
    visibility.inputs_changed = visibility.inputs != Some(inputs);
    let instances_changed = instances.opaque_membership_changed
        || instances.opaque_moved
        || instances.transparent_moved
        || instances.transparent_membership_changed;
    if visibility.inputs_changed || instances_changed {
        visibility.inputs = Some(inputs);
        // Camera-relative, as the shaders draw: far from the origin the planes of the
        // absolute matrix lose their precision.
        let frustum = Frustum::from_view_projection(&view.view_projection_relative);
        let eye = view.position;
        std::mem::swap(&mut visibility.opaque, &mut visibility.previous_opaque);
        visibility.opaque.clear();
        visibility.blended_visible.clear();
        visibility
            .blended_visible
            .resize(instances.cull.len(), false);
        visibility.blended = 0;
        visibility.culled = 0;
        for (slot, entry) in instances.cull.iter().enumerate() {
            if entry.kind == SlotKind::Free {
                continue;
            }
            if !frustum.intersects(&relative_bounds(&entry.bounds, eye)) {
                visibility.culled += 1;
            } else if entry.kind == SlotKind::Blended {
                visibility.blended_visible[slot] = true;
                visibility.blended += 1;
            } else {
                visibility.opaque.push(slot as u32);
            }
        }
        visibility.opaque_changed = visibility.opaque != visibility.previous_opaque;
    } else {
        visibility.opaque_changed = false;
    }
    stats.entities_culled = visibility.culled;
    stats.entities_visible = visibility.opaque.len() + visibility.blended;
    Ok(())
}

/// `bounds − eye`, grown by a few f32 steps of the larger of the box's and the eye's
/// coordinates: the box was computed in f32 at its world position and the GPU rounds
/// `t − eye`, so the drawn geometry may reach a rounding step past the box.
fn relative_bounds(bounds: &lucent_scene::Aabb, eye: glam::Vec3) -> lucent_scene::Aabb {
    let scale = bounds
        .min
        .abs()
        .max(bounds.max.abs())
        .max(eye.abs())
        .max_element();
    let pad = glam::Vec3::splat(scale * 8.0 * f32::EPSILON);
    lucent_scene::Aabb {
        min: bounds.min - eye - pad,
        max: bounds.max - eye + pad,
    }
}

/// One (pipeline, mesh, texture) group of visible opaque instances.
struct Group {
    key: Option<PipelineKey>,
    mesh: MeshHandle,
    texture: TextureSet,
    /// (view depth, slot), in slot order until sorted.
    members: Vec<(f32, u32)>,
}

/// What makes two opaque instances share a draw.
type GroupId = (PipelineKey, MeshHandle, TextureSet);

/// Group storage kept between frames so regrouping allocates nothing.
#[derive(Resource, Default)]
pub(crate) struct OpaqueGroups {
    index: HashMap<GroupId, usize>,
    groups: Vec<Group>,
}

/// Groups the visible opaque instances into one instanced draw per (pipeline, mesh,
/// texture), sorted by pipeline; inside a draw the instances go front to back (nearest
/// box centre first) so the depth test rejects hidden fragments early.
///
/// Regrouped only when the camera, light kinds or options changed, an opaque instance
/// was added, removed or changed pipeline, mesh or texture, or the visible set changed.
/// An instance that merely moved keeps its place in the list (the draw list holds
/// slots, so its new transform is all that is uploaded); the front-to-back order is then
/// refreshed with the next camera move. The order only affects how much hidden work the
/// depth test saves, never the image (short of exactly coplanar opaque surfaces).
#[allow(clippy::too_many_arguments)]
pub(crate) fn queue_opaque(
    view: Res<ExtractedView>,
    kinds: Res<FrameLightKinds>,
    options: Res<RenderOptions>,
    instances: Res<Instances>,
    visibility: Res<Visibility>,
    mut cache: ResMut<OpaqueGroups>,
    mut preparer: DrawPreparer,
    mut list: ResMut<DrawList>,
    mut phase: ResMut<OpaquePhase>,
) -> Result<(), RenderError> {
    if !visibility.inputs_changed
        && !instances.opaque_membership_changed
        && !visibility.opaque_changed
    {
        return Ok(());
    }
    let view = view.0.ok_or_else(|| missing("the camera view"))?;
    let cache = &mut *cache;
    cache.index.clear();
    for group in &mut cache.groups {
        group.members.clear();
        group.key = None;
    }
    let mut used = 0;
    // Neighbouring slots mostly share a group: skip the hash when the id repeats.
    let mut last: Option<(GroupId, usize)> = None;
    for &slot in &visibility.opaque {
        let record = instances
            .record(slot)
            .ok_or_else(|| missing("a visible instance"))?;
        let key = record.draw_key(kinds.0);
        let id = (key, record.mesh, record.texture);
        let index = match last {
            Some((last_id, index)) if last_id == id => index,
            _ => *cache.index.entry(id).or_insert_with(|| {
                used += 1;
                used - 1
            }),
        };
        last = Some((id, index));
        if index == cache.groups.len() {
            cache.groups.push(Group {
                key: None,
                mesh: record.mesh,
                texture: TextureSet::default(),
                members: Vec::new(),
            });
        }
        let group = &mut cache.groups[index];
        if group.key.is_none() {
            group.key = Some(key);
            group.mesh = record.mesh;
            group.texture = record.texture;
            preparer.prepare(record, key, record.mesh, record.texture, true)?;
        }
        let depth = view_depth(&view, record.bounds.center());
        group.members.push((depth, slot));
    }
    let groups = &mut cache.groups[..used];
    groups.sort_unstable_by_key(|g| (g.key, g.mesh, g.texture));
    list.opaque.clear();
    list.rebuilt = true;
    phase.0.clear();
    for group in groups.iter_mut() {
        if options.opaque_front_to_back {
            // Stable: equal depths stay in slot order.
            radsort::sort_by_key(&mut group.members, |&(depth, _)| depth + 0.0);
        }
        let key = group.key.ok_or_else(|| missing("a group's pipeline"))?;
        let start = list.opaque.len() as u32;
        list.opaque
            .extend(group.members.iter().map(|&(_, slot)| slot));
        push_draws(
            &mut phase.0,
            key,
            group.mesh,
            group.texture,
            start,
            group.members.len(),
            options.batching,
        );
    }
    Ok(())
}

/// Appends the draws of `count` consecutive draw-list entries from `start`: one
/// instanced draw, or one draw each without batching.
fn push_draws(
    draws: &mut Vec<DrawItem>,
    key: PipelineKey,
    mesh: MeshHandle,
    texture: TextureSet,
    start: u32,
    count: usize,
    batching: bool,
) {
    let end = start + count as u32;
    if batching {
        draws.push(DrawItem {
            key,
            mesh,
            texture,
            instances: start..end,
            triangles: None,
        });
    } else {
        draws.extend((start..end).map(|i| DrawItem {
            key,
            mesh,
            texture,
            instances: i..i + 1,
            triangles: None,
        }));
    }
}

/// The transparent order: the blended instances in entity order (rebuilt only when
/// one was added, removed or changed pipeline, mesh or texture) and this frame's order.
#[derive(Resource, Default)]
pub(crate) struct TransparentOrder {
    /// Every blended instance, ascending by entity: the submission order of
    /// `Unsorted` and the tie-break of the stable back-to-front sort.
    members: Vec<TransparentItem>,
    /// This frame's order.
    pub items: Vec<TransparentItem>,
}

impl TransparentOrder {
    /// CPU bytes held.
    pub fn memory(&self) -> u64 {
        ((self.members.capacity() + self.items.capacity()) * std::mem::size_of::<TransparentItem>())
            as u64
    }
}

/// Orders the visible blended instances back to front (or by entity for
/// `TransparencyMode::Unsorted`) — only when the camera, the light kinds or options
/// changed or a blended instance was added, removed, moved or changed; otherwise last
/// frame's order and draws are kept. Consecutive instances with the same pipeline,
/// mesh and texture become one instanced draw, so the order is exactly the sorted one.
/// A two-sided instance draws its back faces, then its front faces, so a convex one (a
/// glass sphere) composites correctly without user action.
#[allow(clippy::too_many_arguments)]
pub(crate) fn queue_transparent(
    view: Res<ExtractedView>,
    kinds: Res<FrameLightKinds>,
    options: Res<RenderOptions>,
    instances: Res<Instances>,
    visibility: Res<Visibility>,
    mut order: ResMut<TransparentOrder>,
    mut preparer: DrawPreparer,
    mut list: ResMut<DrawList>,
    mut phase: ResMut<TransparentPhase>,
) -> Result<(), RenderError> {
    let dirty = visibility.inputs_changed
        || instances.transparent_membership_changed
        || instances.transparent_moved;
    if !dirty {
        return Ok(());
    }
    if instances.blended == 0 {
        // Nothing to order: empty once, then untouched while it stays so.
        if !phase.0.is_empty() || !list.transparent.is_empty() || !order.items.is_empty() {
            phase.0.clear();
            list.transparent.clear();
            order.items.clear();
            order.members.clear();
            list.rebuilt = true;
        }
        return Ok(());
    }
    let view = view.0.ok_or_else(|| missing("the camera view"))?;
    let mode = visibility
        .inputs
        .map(|i| i.mode)
        .ok_or_else(|| missing("the frame's inputs"))?;
    let order = &mut *order;
    if instances.transparent_membership_changed || order.members.is_empty() {
        // (Rebuilt as well after `invalidate`, and while there are no members.)
        order.members.clear();
        for (slot, record) in instances.records.iter().enumerate() {
            if let Some(record) = record
                && record.blended
            {
                order.members.push(TransparentItem {
                    depth: 0.0,
                    entity: record.entity,
                    slot: slot as u32,
                });
            }
        }
        by_entity(&mut order.members);
    }
    let items = &mut order.items;
    items.clear();
    for member in &order.members {
        if visibility
            .blended_visible
            .get(member.slot as usize)
            .copied()
            .unwrap_or(false)
        {
            let bounds = &instances.cull[member.slot as usize].bounds;
            items.push(TransparentItem {
                depth: view_depth(&view, bounds.center()),
                ..*member
            });
        }
    }
    if mode == TransparencyMode::SortedBackToFront {
        sort_back_to_front(items);
        preparer.stats.transparent_sorted = !items.is_empty();
    }
    list.rebuilt = true;
    if mode == TransparencyMode::SortedTriangles {
        preparer.stats.transparent_sorted = !items.is_empty();
        return crate::triangles::queue_sorted_triangles(
            items,
            &instances,
            &view,
            kinds.0,
            &mut preparer,
            &mut list,
            &mut phase.0,
        );
    }
    list.transparent.clear();
    phase.0.clear();
    // Whether the main-pass pipeline of a draw is used: not under depth peeling, and
    // under weighted blending only for Add and Multiply (see `oit_passes.rs`).
    let main = |key: PipelineKey| match mode {
        TransparencyMode::DepthPeeling { .. } => false,
        TransparencyMode::WeightedBlended => !matches!(
            key.alpha,
            crate::pipeline::Alpha::Blend | crate::pipeline::Alpha::Premultiplied
        ),
        _ => true,
    };
    // Whether the last draw may grow by the next instance (not one of a two-sided pair).
    let mut open = false;
    let mut last_class = u32::MAX;
    for (i, item) in items.iter().enumerate() {
        list.transparent.push(item.slot);
        let i = i as u32;
        let class = instances.cull[item.slot as usize].class;
        if open && options.batching && class == last_class {
            if let Some(last) = phase.0.last_mut() {
                last.instances.end = i + 1;
            }
            continue;
        }
        last_class = class;
        let record = instances
            .record(item.slot)
            .ok_or_else(|| missing("a sorted instance"))?;
        let front = record.draw_key(kinds.0);
        if record.two_sided {
            let back = record.back_key(kinds.0);
            preparer.prepare(record, back, record.mesh, record.texture, main(back))?;
            preparer.prepare(record, front, record.mesh, record.texture, main(front))?;
            for key in [back, front] {
                push_draws(&mut phase.0, key, record.mesh, record.texture, i, 1, true);
            }
            open = false;
            continue;
        }
        preparer.prepare(record, front, record.mesh, record.texture, main(front))?;
        push_draws(&mut phase.0, front, record.mesh, record.texture, i, 1, true);
        open = true;
    }
    Ok(())
}

/// Sends this frame's changes to the GPU: the instances and materials that changed,
/// the span of the draw list that differs from last frame's, and (re)builds the
/// instance bind group when a buffer grew.
pub(crate) fn upload_instances(
    device: Res<RenderDevice>,
    pipelines: Res<Pipelines>,
    mut instances: ResMut<Instances>,
    mut list: ResMut<DrawList>,
    mut stats: ResMut<FrameStats>,
) -> Result<(), RenderError> {
    let gpu = &device.0;
    let instances = &mut *instances;
    let list = &mut *list;
    let a = instances.data.flush(&gpu.device, &gpu.queue);
    let b = instances.materials.gpu.flush(&gpu.device, &gpu.queue);
    let d = instances.poses.gpu.flush(&gpu.device, &gpu.queue);
    if list.rebuilt {
        // Only the span that differs from last frame's list is marked for upload.
        list.combined.clear();
        list.combined.extend_from_slice(&list.opaque);
        list.combined.extend_from_slice(&list.transparent);
        list.gpu.replace(&list.combined);
        list.rebuilt = false;
    }
    let c = list.gpu.flush(&gpu.device, &gpu.queue);
    stats.bytes_uploaded += a.bytes + b.bytes + c.bytes + d.bytes;
    let reallocated = a.reallocated || b.reallocated || c.reallocated || d.reallocated;
    if reallocated || list.bind_group.is_none() {
        let (Some(data), Some(materials), Some(slots), Some(poses)) = (
            instances.data.buffer(),
            instances.materials.gpu.buffer(),
            list.gpu.buffer(),
            instances.poses.gpu.buffer(),
        ) else {
            return Err(missing("an instance buffer"));
        };
        list.bind_group = Some(gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("instances"),
            layout: &pipelines.0.instance_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: data.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: materials.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: slots.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: poses.as_entire_binding(),
                },
            ],
        }));
    }
    stats.pipelines_cached = pipelines.0.built_count();
    Ok(())
}
