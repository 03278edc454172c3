//! Culling: every instance's world box against the view frustum, into the visible
//! opaque slots and the visible blended ones ([`VisibleInstances`]).

use super::frustum::Frustum;
use super::inputs::QueueInputs;
use crate::assets::Instances;
use crate::assets::instances::SlotKind;
use crate::error::RenderError;
use crate::stats::FrameStats;
use bevy_ecs::prelude::*;

/// The instances this frame's camera sees (the culling result the other queue steps
/// read).
#[derive(Resource, Default)]
pub(crate) struct VisibleInstances {
    /// Visible opaque slots, ascending.
    pub opaque: Vec<u32>,
    /// `opaque` differs from last frame's.
    pub opaque_changed: bool,
    previous_opaque: Vec<u32>,
    /// Whether each slot's blended instance is visible (by slot).
    pub blended_visible: Vec<bool>,
    /// Visible blended instances.
    pub blended: usize,
    /// Instances outside the frustum.
    pub culled: usize,
    /// What each slot was found to be at its last test.
    states: Vec<Seen>,
}

/// A slot's culling result.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
enum Seen {
    /// Free, or not tested yet.
    #[default]
    Nothing,
    /// Outside the frustum.
    Culled,
    /// A visible opaque instance.
    Opaque,
    /// A visible blended instance.
    Blended,
}

impl VisibleInstances {
    /// CPU bytes held.
    pub fn memory(&self) -> u64 {
        (self.opaque.capacity() * 4 + self.blended_visible.capacity() + self.states.capacity())
            as u64
    }

    /// Records `seen` for `slot`, keeping the counts and the blended flags.
    fn set(&mut self, slot: usize, seen: Seen) {
        let old = std::mem::replace(&mut self.states[slot], seen);
        match old {
            Seen::Culled => self.culled -= 1,
            Seen::Blended => self.blended -= 1,
            Seen::Nothing | Seen::Opaque => {}
        }
        match seen {
            Seen::Culled => self.culled += 1,
            Seen::Blended => self.blended += 1,
            Seen::Nothing | Seen::Opaque => {}
        }
        self.blended_visible[slot] = seen == Seen::Blended;
    }
}

/// What `entry` is under `frustum` seen from `eye`.
fn test(
    entry: &crate::assets::instances::CullEntry,
    frustum: &Frustum,
    (eye, layers): (glam::Vec3, u32),
) -> Seen {
    match entry.kind {
        SlotKind::Free => Seen::Nothing,
        // Not on a layer of the camera's: as good as outside its view.
        _ if entry.layers & layers == 0 => Seen::Culled,
        _ if !frustum.intersects(&relative_bounds(&entry.bounds, eye)) => Seen::Culled,
        SlotKind::Blended => Seen::Blended,
        SlotKind::Opaque => Seen::Opaque,
    }
}

/// Tests every instance's world box against the view frustum when the camera, the
/// light kinds or the options changed; otherwise re-tests only the instances added,
/// removed or changed since the last frame (so churn costs what churned), and last
/// frame's lists stand for the rest.
pub(crate) fn cull_instances(
    inputs: Res<QueueInputs>,
    instances: Res<Instances>,
    mut visible: ResMut<VisibleInstances>,
    mut stats: ResMut<FrameStats>,
) -> Result<(), RenderError> {
    let frame_view = inputs.get()?.view;
    let view = frame_view.camera;
    let visible = &mut *visible;
    // Camera-relative, as the shaders draw: far from the origin the planes of the
    // absolute matrix lose their precision.
    let frustum = Frustum::from_view_projection(&view.view_projection_relative);
    let eye = (view.position, frame_view.layers);
    let slots = instances.cull.len();
    if inputs.changed {
        std::mem::swap(&mut visible.opaque, &mut visible.previous_opaque);
        visible.opaque.clear();
        visible.blended_visible.clear();
        visible.blended_visible.resize(slots, false);
        visible.states.clear();
        visible.states.resize(slots, Seen::Nothing);
        visible.blended = 0;
        visible.culled = 0;
        stats.cull_tests = slots;
        for (slot, entry) in instances.cull.iter().enumerate() {
            let seen = test(entry, &frustum, eye);
            visible.set(slot, seen);
            if seen == Seen::Opaque {
                visible.opaque.push(slot as u32);
            }
        }
        visible.opaque_changed = visible.opaque != visible.previous_opaque;
    } else if !instances.dirty_slots.is_empty() {
        visible.blended_visible.resize(slots, false);
        visible.states.resize(slots, Seen::Nothing);
        let mut dirty = instances.dirty_slots.clone();
        dirty.sort_unstable();
        dirty.dedup();
        stats.cull_tests = dirty.len();
        // Slots that became visible opaque, and whether any stopped being so.
        let mut added = Vec::new();
        let mut removed = false;
        for &slot in &dirty {
            let seen = test(&instances.cull[slot as usize], &frustum, eye);
            let was = visible.states[slot as usize];
            match (was == Seen::Opaque, seen == Seen::Opaque) {
                (false, true) => added.push(slot),
                (true, false) => removed = true,
                _ => {}
            }
            visible.set(slot as usize, seen);
        }
        let opaque_changed = removed || !added.is_empty();
        if opaque_changed {
            // Both lists ascend: keep what is still opaque, merge the new ones in.
            let states = &visible.states;
            let kept = visible
                .opaque
                .iter()
                .copied()
                .filter(|&s| states[s as usize] == Seen::Opaque);
            let mut merged = Vec::with_capacity(visible.opaque.len() + added.len());
            let mut added = added.into_iter().peekable();
            for slot in kept {
                while let Some(a) = added.next_if(|&a| a < slot) {
                    merged.push(a);
                }
                merged.push(slot);
            }
            merged.extend(added);
            visible.previous_opaque = std::mem::replace(&mut visible.opaque, merged);
        }
        visible.opaque_changed = opaque_changed;
    } else {
        visible.opaque_changed = false;
    }
    stats.entities_culled = visible.culled;
    stats.entities_visible = visible.opaque.len() + visible.blended;
    Ok(())
}

/// `bounds − eye`, grown by a few f32 steps of the larger of the box's and the eye's
/// coordinates: the box was computed in f32 at its world position and the GPU rounds
/// `t − eye`, so the drawn geometry may reach a rounding step past the box.
pub(crate) fn relative_bounds(bounds: &lucent_scene::Aabb, eye: glam::Vec3) -> lucent_scene::Aabb {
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
