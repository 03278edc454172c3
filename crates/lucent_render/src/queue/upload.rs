//! The upload step: the instances and materials that changed, the span of the draw list
//! that differs from last frame's, and the group-1 bind group when a buffer grew.

use crate::assets::Instances;
use crate::error::{RenderError, missing};
use crate::gpu::RenderDevice;
use crate::phase::items::DrawList;
use crate::pipeline::Pipelines;
use crate::stats::FrameStats;
use bevy_ecs::prelude::*;

/// Sends this frame's changes to the GPU: the instances and materials that changed,
/// the span of the draw list that differs from last frame's, and (re)builds the
/// instance bind group when a buffer it binds was replaced.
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
        list.stage(&[]);
        list.rebuilt = false;
    }
    let c = list.gpu.flush(&gpu.device, &gpu.queue);
    // Counted again at submit, after the techniques built theirs; this count stands
    // for a frame that fails before.
    stats.pipelines_cached = pipelines.0.built_count();
    stats.bytes_uploaded += a.bytes + b.bytes + c.bytes + d.bytes;
    refresh_instance_group(&gpu.device, &pipelines.0.layouts.instance, instances, list)
}

/// (Re)builds the instance bind group (group 1) when a buffer it binds was replaced.
pub(crate) fn refresh_instance_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    instances: &Instances,
    list: &mut DrawList,
) -> Result<(), RenderError> {
    let (Some(data), Some(materials), Some(slots), Some(poses)) = (
        instances.data.buffer(),
        instances.materials.gpu.buffer(),
        list.gpu.buffer(),
        instances.poses.gpu.buffer(),
    ) else {
        return Err(missing("an instance buffer"));
    };
    let current = [data, materials, slots, poses];
    let stale = list
        .bind_group
        .as_ref()
        .is_none_or(|(_, made_over)| made_over.iter().zip(current).any(|(m, c)| m != c));
    if stale {
        let group = crate::pipeline::layouts::buffer_group(device, "instances", layout, &current);
        list.bind_group = Some((group, current.map(Clone::clone)));
    }
    Ok(())
}
