//! The transparent queue: the visible blended instances back to front (radix sort on
//! view depth, ties by entity; see [`super::sort`]), or in entity order for `Unsorted`,
//! or every transparent triangle for `SortedTriangles` ([`super::sorted_triangles`]);
//! runs of instances that draw alike become one instanced draw.
//!
//! Under the order-independent modes the draws are queued the same way (their order
//! then does not matter), but their ordinary pipelines are not built here: the
//! technique that draws them builds the variants it records (`techniques/`).

use super::backface::{cull_runs, slot_masks};
use super::cull::VisibleInstances;
use super::draw_preparer::DrawPreparer;
use super::inputs::{Inputs, QueueInputs};
use super::sort::{TransparentItem, by_entity, sort_back_to_front};
use super::sorted_triangles::queue_sorted_triangles;
use crate::assets::Instances;
use crate::error::{RenderError, missing};
use crate::phase::items::{DrawItem, DrawList, TransparentPhase};
use crate::pipeline::PipelineKey;
use bevy_ecs::prelude::*;
use lucent_scene::TransparencyMode;

/// The transparent order: the blended instances in entity order (rebuilt only when
/// one was added, removed or changed pipeline, mesh or texture) and this frame's order.
#[derive(Resource, Default)]
pub(crate) struct TransparentOrder {
    /// Every blended instance, ascending by entity: the submission order of
    /// `Unsorted` and the tie-break of the stable back-to-front sort.
    members: Vec<TransparentItem>,
    /// This frame's order.
    pub items: Vec<TransparentItem>,
    /// Each slot's kept clusters (`backface::slot_masks`), scratch.
    masks: Vec<u32>,
}

impl TransparentOrder {
    /// CPU bytes held.
    pub fn memory(&self) -> u64 {
        ((self.members.capacity() + self.items.capacity()) * std::mem::size_of::<TransparentItem>())
            as u64
    }
}

impl TransparentOrder {
    /// Makes the next transparent queue rebuild its members and sort afresh.
    pub(crate) fn forget(&mut self) {
        self.members.clear();
    }

    /// Rebuilds `members`: every blended instance, ascending by entity.
    fn rebuild_members(&mut self, instances: &Instances) {
        self.members.clear();
        for (slot, record) in instances.records.iter().enumerate() {
            if let Some(record) = record
                && record.blended
            {
                self.members.push(TransparentItem {
                    depth: 0.0,
                    entity: record.entity,
                    slot: slot as u32,
                });
            }
        }
        by_entity(&mut self.members);
    }

    /// This frame's `items`: the visible members with their view depths, sorted back
    /// to front for `SortedBackToFront` (entity order otherwise). Returns whether it
    /// sorted anything.
    fn order_visible(
        &mut self,
        instances: &Instances,
        visible: &VisibleInstances,
        view: &crate::view::frame::FrameView,
    ) -> bool {
        self.items.clear();
        for member in &self.members {
            if visible
                .blended_visible
                .get(member.slot as usize)
                .copied()
                .unwrap_or(false)
            {
                let bounds = &instances.cull[member.slot as usize].bounds;
                self.items.push(TransparentItem {
                    depth: view.depth(bounds.center()),
                    ..*member
                });
            }
        }
        if view.transparency == TransparencyMode::SortedBackToFront {
            sort_back_to_front(&mut self.items);
        }
        matches!(
            view.transparency,
            TransparencyMode::SortedBackToFront | TransparencyMode::SortedTriangles
        ) && !self.items.is_empty()
    }
}

/// Orders the visible blended instances back to front (or by entity for
/// `TransparencyMode::Unsorted`) — only when the queue inputs changed or a blended
/// instance was added, removed, moved or changed; otherwise last frame's order and
/// draws are kept. Consecutive instances with the same pipeline, mesh and texture
/// become one instanced draw, so the order is exactly the sorted one; with cluster
/// culling, a draw leaves out the clusters none of its instances keeps. A two-sided
/// instance draws its back faces, then its front faces, so a convex one (a glass
/// sphere) composites correctly without user action.
#[allow(clippy::too_many_arguments)]
pub(crate) fn queue_transparent(
    inputs: Res<QueueInputs>,
    instances: Res<Instances>,
    visible: Res<VisibleInstances>,
    mut order: ResMut<TransparentOrder>,
    mut preparer: DrawPreparer,
    mut list: ResMut<DrawList>,
    mut phase: ResMut<TransparentPhase>,
    mut occlusion: ResMut<super::occlusion::OcclusionState>,
) -> Result<(), RenderError> {
    // Under occlusion culling the test filters this phase: rebuilt whenever it re-tests.
    let dirty = inputs.changed
        || instances.transparent_membership_changed
        || instances.transparent_moved
        || (occlusion.active && occlusion.pending)
        || occlusion.released;
    if !dirty {
        return Ok(());
    }
    occlusion.pending = occlusion.active;
    occlusion.released = false;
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
    let inputs = *inputs.get()?;
    let order = &mut *order;
    if instances.transparent_membership_changed || order.members.is_empty() {
        // (Rebuilt as well after `forget`, and while there are no members.)
        order.rebuild_members(&instances);
    }
    preparer.stats.transparent_sorted = order.order_visible(&instances, &visible, &inputs.view);
    list.rebuilt = true;
    if inputs.view.transparency == TransparencyMode::SortedTriangles {
        return queue_sorted_triangles(
            &order.items,
            &instances,
            &inputs.view,
            inputs.lights,
            &mut preparer,
            &mut list,
            &mut phase.0,
        );
    }
    push_instance_draws(
        &order.items,
        &instances,
        &inputs,
        &mut preparer,
        &mut list,
        &mut phase.0,
    )?;
    if inputs.options.cull_backface_clusters {
        // In slot order: the records are read in memory order.
        let visible = &visible.blended_visible;
        let slots = (0..visible.len() as u32).filter(|&s| visible[s as usize]);
        let clusters = |mesh| preparer.clusters(mesh);
        slot_masks(
            slots,
            &instances,
            clusters,
            &inputs.view.eye,
            &mut order.masks,
        );
        cull_runs(&mut phase.0, &list.transparent, &order.masks, clusters)?;
    }
    Ok(())
}

/// The draws of `items` in their order: runs of instances of one class (pipeline, mesh,
/// texture, sidedness) become one instanced draw; a two-sided instance draws back faces,
/// then front faces.
fn push_instance_draws(
    items: &[TransparentItem],
    instances: &Instances,
    inputs: &Inputs,
    preparer: &mut DrawPreparer,
    list: &mut DrawList,
    draws: &mut Vec<DrawItem>,
) -> Result<(), RenderError> {
    list.transparent.clear();
    draws.clear();
    // The order-independent techniques build the variants they draw themselves.
    let pipeline = !inputs.view.transparency.is_order_independent();
    let lights = inputs.lights;
    // Whether the last draw may grow by the next instance (not one of a two-sided pair).
    let mut open = false;
    let mut last_class = u32::MAX;
    for (i, item) in items.iter().enumerate() {
        list.transparent.push(item.slot);
        let i = i as u32;
        let class = instances.cull[item.slot as usize].class;
        if open && inputs.options.batching && class == last_class {
            if let Some(last) = draws.last_mut() {
                last.instances.end = i + 1;
            }
            continue;
        }
        last_class = class;
        let record = instances
            .record(item.slot)
            .ok_or_else(|| missing("a sorted instance"))?;
        let front = record.draw_key(lights);
        let pair;
        let keys: &[PipelineKey] = if record.two_sided {
            pair = [record.back_key(lights), front];
            &pair
        } else {
            std::slice::from_ref(&front)
        };
        for key in keys {
            preparer.prepare(record, *key, record.mesh, record.texture, pipeline)?;
            DrawItem::push_run(draws, *key, record.mesh, record.texture, i, 1, true);
        }
        open = !record.two_sided;
    }
    Ok(())
}
