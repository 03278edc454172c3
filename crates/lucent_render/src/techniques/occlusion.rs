//! Occlusion culling, two phases (`RenderOptions::cull_occluded`): the queue draws the
//! visible opaque entities that were not hidden at the last test (`queue::occlusion`);
//! after that first opaque pass, [`occlusion_test`] reduces the depth target to the
//! farthest depth of each 4 × 4 block (`shaders/occlusion.wgsl`), reads it back (the
//! frame's one wait for the GPU), builds a min pyramid on it, and tests every other
//! visible entity's box against it:
//! - an opaque entity the first phase left out and the test finds visible is drawn by
//!   [`revealed_pass`], so nothing pops in (a camera cut, an entity coming out from
//!   behind another);
//! - a blended entity the test finds hidden is left out of the transparent phase (under
//!   the sorting modes: the order-independent ones have copied their draws already);
//! - each first-phase entity is tested too, and left out of the next frame's first
//!   phase if hidden.
//!
//! Conservative: the final depth is nearer than or equal to the first phase's at every
//! pixel, so an entity whose nearest box corner is behind the first phase's under the whole of
//! the box's screen rectangle (grown by a pixel) has no fragment that could pass the
//! depth test; a box reaching the near plane is always drawn. So the image is the one
//! drawing everything gives, pixel for pixel. A frame in which nothing moved keeps the
//! last test's result and reads nothing back.

use super::Technique;
use crate::assets::Instances;
use crate::error::{RenderError, missing};
use crate::gpu::readback::read_mapped;
use crate::phase::items::{DrawItem, DrawList, TransparentPhase};
use crate::phase::record::{MainLoad, PassContext, PassTargets};
use crate::queue::cull::VisibleInstances;
use crate::queue::draw_preparer::DrawPreparer;
use crate::queue::inputs::QueueInputs;
use crate::queue::occlusion::OcclusionState;
use crate::schedule::{RenderSet, timed};
use crate::view::frame::PreparedView;
use crate::view::target::Target;
use bevy_ecs::prelude::*;
use bevy_ecs::system::SystemParam;

#[path = "occlusion_depth.rs"]
mod depth;
use depth::{DepthPyramid, Reduction};

/// Occlusion culling as a technique of the frame.
pub(crate) const TECHNIQUE: Technique = Technique {
    install: |world| {
        world.insert_resource(OcclusionState::default());
        world.insert_resource(Reduction::default());
    },
    per_view: |world, stash| stash.exchange_default::<OcclusionState>(world),
    add_systems,
    after_readback: |_, _| Ok(()),
    forget: |world| {
        if let Some(mut state) = world.get_resource_mut::<OcclusionState>() {
            state.reset();
            state.active = false;
        }
    },
};

fn add_systems(schedule: &mut Schedule) {
    schedule.add_systems(
        (
            timed!(occlusion_readback),
            timed!(occlusion_test),
            timed!(revealed_pass),
        )
            .chain()
            .run_if(active)
            .in_set(RenderSet::Occlusion),
    );
}

/// Run condition: occlusion culling applies to this frame (the queue decided).
fn active(state: Res<OcclusionState>) -> bool {
    state.active
}

/// Reduces the first phase's depth, submits the frame's commands so far, waits for them
/// and copies the reduced texels out (the time of this system is the GPU's but for a
/// few µs of recording and that copy); nothing in a frame whose queues kept last
/// frame's lists.
pub(crate) fn occlusion_readback(
    state: Res<OcclusionState>,
    mut reduction: ResMut<Reduction>,
    mut context: PassContext,
) -> Result<(), RenderError> {
    if !state.pending {
        return Ok(());
    }
    let device = context.device().clone();
    let reduction = &mut *reduction;
    let (mut recorder, encoder) = context.recorder()?;
    let target = recorder.target;
    reduction.ensure(&device.device, target);
    let size = Reduction::size(target.width, target.height);
    let color = [Some(wgpu::RenderPassColorAttachment {
        view: reduction.attachment()?,
        depth_slice: None,
        resolve_target: None,
        ops: wgpu::Operations {
            load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
            store: wgpu::StoreOp::Store,
        },
    })];
    let targets = PassTargets {
        color: &color,
        depth: None,
        occlusion: None,
    };
    {
        let mut pass = recorder.begin_pass(encoder, "occlusion: depth", "occlusion", targets);
        reduction.draw(&mut pass)?;
    }
    recorder.stats.passes_run.push("occlusion");
    reduction.copy(encoder, size)?;
    context.submit_now()?;
    let buffer = reduction
        .readback
        .as_ref()
        .ok_or_else(|| missing("the depth readback"))?;
    let texels = read_mapped(&device.device, buffer, |bytes| {
        DepthPyramid::texels(bytes, size.0, size.1)
    })?;
    reduction.blocks = Some((size.0, size.1, texels));
    Ok(())
}

/// What the test reads and writes besides the state.
#[derive(SystemParam)]
pub(crate) struct TestContext<'w> {
    target: Res<'w, Target>,
    view: Res<'w, PreparedView>,
    inputs: Res<'w, QueueInputs>,
    instances: Res<'w, Instances>,
    visible: Res<'w, VisibleInstances>,
    list: ResMut<'w, DrawList>,
    transparent: ResMut<'w, TransparentPhase>,
}

/// Builds the pyramid on what [`occlusion_readback`] read and runs the test (see the
/// module docs).
pub(crate) fn occlusion_test(
    mut state: ResMut<OcclusionState>,
    mut reduction: ResMut<Reduction>,
    mut context: TestContext,
    mut preparer: DrawPreparer,
) -> Result<(), RenderError> {
    let state = &mut *state;
    if !state.pending {
        preparer.stats.entities_occluded = state.occluded;
        return Ok(());
    }
    state.pending = false;
    let (width, height, blocks) = reduction
        .blocks
        .take()
        .ok_or_else(|| missing("the depth readback"))?;
    let pyramid = &DepthPyramid::new(width, height, blocks);
    let target = context.target.0.as_ref().ok_or_else(|| missing("target"))?;
    let view = *context.view.get()?;
    let test = depth::BoxTest::new(&view, target.width, target.height, pyramid);
    let instances = &*context.instances;
    let slots = instances.records.len();
    state.hidden.resize(slots, false);
    let mut occluded = 0;
    let mut changed = false;
    let mut revealed = Vec::new();
    // Every visible opaque entity, in slot order (the boxes are read in memory order):
    // one the first phase drew is left out of the next first phase if hidden; one it
    // left out (hidden at the last test) is drawn now unless still hidden.
    let opaque = &context.visible.opaque;
    let now_hidden = hidden_in_parallel(opaque, |slot| {
        test.hidden(&instances.cull[slot as usize].bounds)
    });
    // Flags only for what was tested: a slot out of view, or freed, starts clear.
    let mut next = vec![false; slots];
    for (&slot, &now) in opaque.iter().zip(&now_hidden) {
        next[slot as usize] = now;
        let was = state.hidden[slot as usize];
        changed |= was != now;
        match (was, now) {
            (true, true) => occluded += 1,
            (true, false) => revealed.push(slot),
            _ => {}
        }
    }
    // Blended entities behind the first phase: out of the sorting modes' phase.
    let list = &mut *context.list;
    if !view.transparency.is_order_independent() {
        let blended = &context.visible.blended_visible;
        let slots: Vec<u32> = (0..blended.len() as u32)
            .filter(|&s| blended[s as usize])
            .collect();
        let flags = hidden_in_parallel(&slots, |slot| {
            test.hidden(&instances.cull[slot as usize].bounds)
        });
        let mut behind = vec![false; blended.len()];
        for (&slot, &flag) in slots.iter().zip(&flags) {
            behind[slot as usize] = flag;
        }
        let hidden = |slot: u32| behind.get(slot as usize).copied().unwrap_or(false);
        occluded += drop_hidden_blended(list, &mut context.transparent.0, hidden);
    }
    state.hidden = next;
    state.changed = changed;
    state.occluded = occluded;
    preparer.stats.entities_occluded = occluded;
    // The second phase's draws, their slots after the transparent ones.
    let lights = context.inputs.get()?.lights;
    let mut keyed = Vec::with_capacity(revealed.len());
    for &slot in &revealed {
        let record = instances
            .record(slot)
            .ok_or_else(|| missing("a revealed instance"))?;
        let key = record.draw_key(lights);
        preparer.prepare(record, key, record.mesh, record.texture, true)?;
        keyed.push(((key, record.mesh, record.texture), slot));
    }
    keyed.sort_unstable_by_key(|&(id, slot)| (id, slot));
    state.revealed.clear();
    state.revealed_base = (list.opaque.len() + list.transparent.len()) as u32;
    let mut tail = Vec::with_capacity(keyed.len());
    let batching = context.inputs.get()?.options.batching;
    for (i, &((key, mesh, texture), slot)) in keyed.iter().enumerate() {
        tail.push(slot);
        match state.revealed.last_mut() {
            Some(last) if batching && keyed[i - 1].0 == (key, mesh, texture) => {
                last.instances.end += 1
            }
            _ => DrawItem::push_run(&mut state.revealed, key, mesh, texture, i as u32, 1, true),
        }
    }
    // The draw list with the filtered blended slots and the second phase's.
    list.stage(&tail);
    let (device, queue) = preparer.device();
    preparer.stats.bytes_uploaded += list.gpu.flush(&device, &queue).bytes;
    let layout = preparer.instance_layout();
    crate::queue::upload::refresh_instance_group(&device, layout, instances, list)
}

/// `hidden` of each of `slots`, in order, the slots split between the machine's cores
/// when there are many (the GPU is idle meanwhile: the test follows a wait for it).
fn hidden_in_parallel(slots: &[u32], hidden: impl Fn(u32) -> bool + Sync) -> Vec<bool> {
    const PER_THREAD: usize = 4096;
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(slots.len() / PER_THREAD)
        .max(1);
    if threads == 1 {
        return slots.iter().map(|&s| hidden(s)).collect();
    }
    let chunk = slots.len().div_ceil(threads);
    let hidden = &hidden;
    std::thread::scope(|scope| {
        let parts: Vec<_> = slots
            .chunks(chunk)
            .map(|part| scope.spawn(move || part.iter().map(|&s| hidden(s)).collect::<Vec<_>>()))
            .collect();
        parts
            .into_iter()
            .flat_map(|part| part.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
            .collect()
    })
}

/// Removes the blended slots `hidden` says are hidden from the transparent list and
/// narrows each draw's instance range to what is left of it (the runs stay in order
/// and contiguous); returns how many it removed.
fn drop_hidden_blended(
    list: &mut DrawList,
    draws: &mut [DrawItem],
    hidden: impl Fn(u32) -> bool,
) -> usize {
    let keep: Vec<bool> = list.transparent.iter().map(|&s| !hidden(s)).collect();
    let removed = keep.iter().filter(|k| !**k).count();
    if removed == 0 {
        return 0;
    }
    // Where each old position lands: the kept ones before it.
    let mut before = Vec::with_capacity(keep.len() + 1);
    let mut count = 0u32;
    for &k in &keep {
        before.push(count);
        count += u32::from(k);
    }
    before.push(count);
    for draw in draws.iter_mut() {
        let (start, end) = (draw.instances.start as usize, draw.instances.end as usize);
        let (count, kept) = (end - start, (before[end] - before[start]) as usize);
        draw.instances = before[start]..before[end];
        // What cluster culling left out is the same for each instance of a draw.
        if let Some(each) = draw.culled.clusters.checked_div(count) {
            draw.culled.clusters = each * kept;
            draw.culled.triangles = draw.culled.triangles / count as u64 * kept as u64;
        }
    }
    let mut i = 0;
    list.transparent.retain(|_| {
        i += 1;
        keep[i - 1]
    });
    removed
}

/// The second opaque pass: the entities the first phase left out that the test found
/// visible, over the first phase's colour and depth.
pub(crate) fn revealed_pass(
    state: Res<OcclusionState>,
    mut context: PassContext,
) -> Result<(), RenderError> {
    if state.revealed.is_empty() {
        return Ok(());
    }
    let base = state.revealed_base;
    context.record_main("opaque: revealed", MainLoad::Load, &state.revealed, base)
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_parallel_test_gives_each_slot_its_own_answer_in_order() {
        // Enough slots for several threads, in an order that is not ascending.
        let slots: Vec<u32> = (0..20_000u32).map(|i| (i * 7919) % 20_011).collect();
        let hidden = |slot: u32| slot.is_multiple_of(3) || slot % 7 == 1;
        let expected: Vec<bool> = slots.iter().map(|&s| hidden(s)).collect();
        assert_eq!(super::hidden_in_parallel(&slots, hidden), expected);
        assert_eq!(
            super::hidden_in_parallel(&slots[..10], hidden),
            expected[..10]
        );
        assert!(super::hidden_in_parallel(&[], hidden).is_empty());
    }
}
