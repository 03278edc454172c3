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
}

impl VisibleInstances {
    /// CPU bytes held.
    pub fn memory(&self) -> u64 {
        (self.opaque.capacity() * 4 + self.blended_visible.capacity()) as u64
    }
}

/// Tests every instance's world box against the view frustum — only when the camera,
/// the options or some instance changed; otherwise last frame's lists stand.
pub(crate) fn cull_instances(
    inputs: Res<QueueInputs>,
    instances: Res<Instances>,
    mut visible: ResMut<VisibleInstances>,
    mut stats: ResMut<FrameStats>,
) -> Result<(), RenderError> {
    let view = inputs.get()?.view.camera;
    let visible = &mut *visible;
    let instances_changed = instances.opaque_membership_changed
        || instances.opaque_moved
        || instances.transparent_moved
        || instances.transparent_membership_changed;
    if inputs.changed || instances_changed {
        // Camera-relative, as the shaders draw: far from the origin the planes of the
        // absolute matrix lose their precision.
        let frustum = Frustum::from_view_projection(&view.view_projection_relative);
        let eye = view.position;
        std::mem::swap(&mut visible.opaque, &mut visible.previous_opaque);
        visible.opaque.clear();
        visible.blended_visible.clear();
        visible.blended_visible.resize(instances.cull.len(), false);
        visible.blended = 0;
        visible.culled = 0;
        for (slot, entry) in instances.cull.iter().enumerate() {
            if entry.kind == SlotKind::Free {
                continue;
            }
            if !frustum.intersects(&relative_bounds(&entry.bounds, eye)) {
                visible.culled += 1;
            } else if entry.kind == SlotKind::Blended {
                visible.blended_visible[slot] = true;
                visible.blended += 1;
            } else {
                visible.opaque.push(slot as u32);
            }
        }
        visible.opaque_changed = visible.opaque != visible.previous_opaque;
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
