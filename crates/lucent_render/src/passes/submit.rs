//! The end of a frame (of each view, in a frame of several): its command buffer handed
//! to the GPU, without waiting.

use crate::error::{RenderError, missing};
use crate::gpu::RenderDevice;
use crate::gpu::timing::GpuTimer;
use crate::phase::record::FrameEncoder;
use crate::pipeline::Pipelines;
use crate::stats::FrameStats;
use bevy_ecs::prelude::*;

/// The last submitted frame's GPU work.
#[derive(Resource, Default)]
pub(crate) struct Submitted(pub Option<wgpu::SubmissionIndex>);

/// Hands the frame's command buffer to the GPU without waiting for it.
pub(crate) fn submit(
    device: Res<RenderDevice>,
    pipelines: Res<Pipelines>,
    mut stats: ResMut<FrameStats>,
    mut timer: Option<ResMut<GpuTimer>>,
    mut encoder: ResMut<FrameEncoder>,
    mut submitted: ResMut<Submitted>,
) -> Result<(), RenderError> {
    // Every stage and technique has built what this frame needs by now.
    stats.pipelines_cached = pipelines.0.built_count();
    let mut encoder = encoder
        .0
        .take()
        .ok_or_else(|| missing("the frame's commands"))?;
    if let Some(timer) = timer.as_mut() {
        timer.resolve(&mut encoder, stats.frame);
    }
    submitted.0 = Some(device.0.queue.submit([encoder.finish()]));
    if let Some(timer) = timer.as_mut() {
        timer.request_maps();
    }
    Ok(())
}
