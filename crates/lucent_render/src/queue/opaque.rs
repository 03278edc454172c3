//! The opaque queue: visible opaque instances grouped into one instanced draw per
//! (pipeline, mesh, texture), front to back inside a draw — or, with cluster culling,
//! one per run of the mesh's clusters that the same instances keep
//! ([`super::backface`]).

use super::backface;
use super::cull::VisibleInstances;
use super::draw_preparer::DrawPreparer;
use super::inputs::{Inputs, QueueInputs};
use super::occlusion::OcclusionState;
use crate::assets::{Instances, TextureSet};
use crate::error::{RenderError, missing};
use crate::phase::items::{DrawItem, DrawList, OpaquePhase};
use crate::pipeline::PipelineKey;
use crate::view::frame::ViewSelect;
use bevy_ecs::prelude::*;
use lucent_scene::MeshHandle;
use rustc_hash::FxHashMap as HashMap;

/// Fewer entities in view than this are not worth occlusion culling's wait for the GPU.
pub(crate) const MIN_OCCLUSION_ENTITIES: usize = 64;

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
    /// Per cluster, the members that keep it (scratch of `push_cluster_draws`).
    buckets: Vec<Vec<u32>>,
    /// Each slot's kept clusters (`backface::slot_masks`), scratch.
    masks: Vec<u32>,
}

/// Groups the visible opaque instances into one instanced draw per (pipeline, mesh,
/// texture), sorted by pipeline; inside a draw the instances go front to back (nearest
/// box centre first) so the depth test rejects hidden fragments early.
///
/// Regrouped only when the camera, light kinds or options changed, an opaque instance
/// was added, removed or changed pipeline, mesh or texture, or the visible set changed
/// — and, with cluster culling on, when an opaque instance moved (its kept clusters
/// follow it); with occlusion culling on, whenever anything changed or the last test
/// changed what is hidden, and when occlusion culling stops applying (what it left out
/// comes back). Otherwise an instance that merely moved keeps its place in the list
/// (the draw list holds slots, so its new transform is all that is uploaded); the
/// front-to-back order is then refreshed with the next camera move. The order only
/// affects how much hidden work the depth test saves, never the image (short of
/// exactly coplanar opaque surfaces).
pub(crate) fn queue_opaque(
    inputs: Res<QueueInputs>,
    instances: Res<Instances>,
    visible: Res<VisibleInstances>,
    mut cache: ResMut<OpaqueGroups>,
    mut preparer: DrawPreparer,
    (mut list, mut phase): (ResMut<DrawList>, ResMut<OpaquePhase>),
    (mut occlusion, select): (ResMut<OcclusionState>, Option<Res<ViewSelect>>),
) -> Result<(), RenderError> {
    let Inputs {
        view,
        lights,
        options,
    } = *inputs.get()?;
    let moved = options.cull_backface_clusters && instances.opaque_moved;
    // Occlusion culling: one camera over the whole target, single-sampled, enough in
    // view to be worth a wait for the GPU. Anything that changed may hide or reveal
    // something, so it re-queues and re-tests.
    // (Blended entities count only where the test may leave them out.)
    let blended = if view.transparency.is_order_independent() {
        0
    } else {
        visible.blended
    };
    let in_view = visible.opaque.len() + blended;
    // Starts at 64, stops below 48: a view hovering at the threshold does not switch
    // every frame.
    let threshold = if occlusion.active {
        MIN_OCCLUSION_ENTITIES * 3 / 4
    } else {
        MIN_OCCLUSION_ENTITIES
    };
    let occluding =
        options.cull_occluded && view.samples == 1 && select.is_none() && in_view >= threshold;
    let retest =
        occluding && (!instances.dirty_slots.is_empty() || occlusion.changed || !occlusion.active);
    // Stops applying: every list it filtered is rebuilt whole, this frame.
    let released = occlusion.active && !occluding;
    if released {
        occlusion.reset();
        occlusion.released = true;
    }
    occlusion.active = occluding;
    if !inputs.changed
        && !instances.opaque_membership_changed
        && !visible.opaque_changed
        && !moved
        && !retest
        && !released
    {
        return Ok(());
    }
    occlusion.pending = occluding;
    occlusion.changed = false;
    let cache = &mut *cache;
    cache.index.clear();
    for group in &mut cache.groups {
        group.members.clear();
        group.key = None;
    }
    let mut used = 0;
    // Neighbouring slots mostly share a group: skip the hash when the id repeats.
    let mut last: Option<(GroupId, usize)> = None;
    for &slot in &visible.opaque {
        if occluding && occlusion.is_hidden(slot) {
            continue; // Left for the test after the first phase.
        }
        let record = instances
            .record(slot)
            .ok_or_else(|| missing("a visible instance"))?;
        let key = record.draw_key(lights);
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
        let depth = view.depth(record.bounds.center());
        group.members.push((depth, slot));
    }
    if options.cull_backface_clusters {
        // In slot order: the records are read in memory order.
        let clusters = |mesh| preparer.clusters(mesh);
        let slots = visible.opaque.iter().copied();
        backface::slot_masks(slots, &instances, clusters, &view.eye, &mut cache.masks);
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
        let clusters = (options.cull_backface_clusters && backface::splits(&key))
            .then(|| preparer.clusters(group.mesh))
            .flatten();
        if let Some(clusters) = clusters {
            let group = backface::Group {
                key,
                mesh: group.mesh,
                texture: group.texture,
                members: &group.members,
            };
            backface::push_cluster_draws(
                group,
                &clusters,
                &view.eye,
                (&cache.masks, &instances),
                &mut cache.buckets,
                &mut list.opaque,
                &mut phase.0,
                options.batching,
            )?;
            continue;
        }
        let start = list.opaque.len() as u32;
        list.opaque
            .extend(group.members.iter().map(|&(_, slot)| slot));
        DrawItem::push_run(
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
