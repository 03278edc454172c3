//! The vocabulary of the frame schedule: its label ([`RenderFrame`]), its phases
//! ([`RenderSet`]) and how every render system is wrapped — its error kept in
//! [`FrameErrors`], the rest of the frame skipped by [`frame_ok`] after one, its CPU
//! time charged by a lap. `graph.rs` assembles the schedule from these; a technique
//! (`techniques/`) adds its own systems with the same wrapping.

use crate::error::RenderError;
use crate::stats::FrameStats;
use bevy_ecs::prelude::*;
use bevy_ecs::schedule::ScheduleLabel;
use std::time::Instant;

/// The schedule that draws one frame.
#[derive(ScheduleLabel, Debug, Clone, PartialEq, Eq, Hash)]
pub struct RenderFrame;

/// The phases of a frame, run in this order.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RenderSet {
    /// Frame statistics, world bounds, the instance store, camera view, targets, lights.
    Prepare,
    /// Visibility, draw lists, uploads, and what the transparency technique needs.
    Queue,
    /// The opaque phase.
    Opaque,
    /// Occlusion culling's test of the first opaque phase's depth and its second phase
    /// (`techniques/occlusion.rs`).
    Occlusion,
    /// The transparent phase: the technique of the camera's transparency mode.
    Transparent,
    /// In a frame of several views: the drawn view copied into the frame's image.
    Compose,
    /// The screen-space layer over the finished frame (SPEC §10).
    Overlay,
    /// Hand the frame's commands to the GPU.
    Submit,
}

/// Where a technique's systems run inside the phases (see `techniques/`).
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) enum TechniqueSet {
    /// Inside [`RenderSet::Queue`], after the core steps (culling, the queues, the
    /// upload): a technique's targets and pipeline variants for this frame's draws.
    Prepare,
}

/// The first error of the current frame, if any.
#[derive(Resource, Default, Debug)]
pub struct FrameErrors(pub Option<RenderError>);

/// When the last lap of the frame schedule ended.
#[derive(Resource)]
pub(crate) struct FrameClock(pub Instant);

/// Run condition: no system of this frame has failed yet.
pub fn frame_ok(errors: Res<FrameErrors>) -> bool {
    errors.0.is_none()
}

/// Keeps the first error of the frame.
pub fn record_error(In(result): In<Result<(), RenderError>>, mut errors: ResMut<FrameErrors>) {
    if let Err(e) = result
        && errors.0.is_none()
    {
        errors.0 = Some(e);
    }
}

/// A system that charges the time since the previous lap to `name`.
pub(crate) fn lap(name: &'static str) -> impl FnMut(ResMut<FrameClock>, ResMut<FrameStats>) {
    move |mut clock: ResMut<FrameClock>, mut stats: ResMut<FrameStats>| {
        let now = Instant::now();
        stats.cpu_us.add(name, (now - clock.0).as_secs_f64() * 1e6);
        clock.0 = now;
    }
}

/// A fallible render system piped into [`record_error`] (skipped once the frame has
/// failed), then its lap under the system's name.
macro_rules! timed {
    ($system:ident) => {
        (
            $system
                .pipe($crate::schedule::record_error)
                .run_if($crate::schedule::frame_ok),
            $crate::schedule::lap(stringify!($system)),
        )
            .chain()
    };
}
pub(crate) use timed;
