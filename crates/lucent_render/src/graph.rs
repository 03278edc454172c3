//! The render graph: a frame is a fixed sequence of plain ECS systems. This module only
//! orders them; what they share lives in [`crate::resources`].
//!
//! ```text
//! RenderSet::Prepare      begin_frame, animate, propagate_transforms, update_skins,
//!                         update_world_bounds, sync_instances,
//!                         prepare_target, prepare_view, prepare_lights
//! RenderSet::Queue        cull_instances, queue_opaque, queue_transparent, prepare_oit,
//!                         upload_instances
//! RenderSet::Opaque       opaque_pass       (clear; depth Greater — reversed-Z —, writes on)
//! RenderSet::Transparent  transparent_pass  (depth Greater, writes off, blend; skipped if empty;
//!                         depth peeling and weighted blending: their passes, oit_passes.rs)
//! RenderSet::Submit       submit            (one command buffer; no wait, no readback)
//! ```
//!
//! Systems return `Result<(), RenderError>`; [`record_error`] stores the first failure in
//! [`FrameErrors`] and every later system is skipped by the [`frame_ok`] run condition,
//! so one error yields one clear message instead of a cascade. After each system a
//! `lap` records its CPU time in `FrameStats::cpu_us` under the system's name.

use crate::RenderError;
use crate::instances::sync_instances;
use crate::oit::prepare_oit;
use crate::passes::{opaque_pass, submit, transparent_pass};
use crate::prepare::{begin_frame, prepare_lights, prepare_target, prepare_view};
use crate::queue::{cull_instances, queue_opaque, queue_transparent, upload_instances};
use crate::resources::{FrameClock, FrameErrors};
use crate::stats::FrameStats;
use bevy_ecs::prelude::*;
use bevy_ecs::schedule::{ScheduleLabel, SingleThreadedExecutor};
use std::time::Instant;

/// The schedule that draws one frame.
#[derive(ScheduleLabel, Debug, Clone, PartialEq, Eq, Hash)]
pub struct RenderFrame;

/// The phases of a frame, run in this order.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RenderSet {
    /// Frame statistics, world bounds, the instance store, targets, camera, lights.
    Prepare,
    /// Visibility, draw lists and uploads.
    Queue,
    /// The opaque phase.
    Opaque,
    /// The transparent phase, back to front.
    Transparent,
    /// Hand the frame's commands to the GPU.
    Submit,
}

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
fn lap(name: &'static str) -> impl FnMut(ResMut<FrameClock>, ResMut<FrameStats>) {
    move |mut clock: ResMut<FrameClock>, mut stats: ResMut<FrameStats>| {
        let now = Instant::now();
        stats.cpu_us.add(name, (now - clock.0).as_secs_f64() * 1e6);
        clock.0 = now;
    }
}

/// `system` piped into [`record_error`], then its lap.
macro_rules! timed {
    ($system:ident) => {
        (
            $system.pipe(record_error).run_if(frame_ok),
            lap(stringify!($system)),
        )
            .chain()
    };
}

/// Builds the frame schedule.
pub fn build_schedule() -> Schedule {
    let mut schedule = Schedule::new(RenderFrame);
    // wgpu error scopes are thread-local and passes share one encoder: run in order on
    // the calling thread.
    schedule.set_executor(SingleThreadedExecutor::new());
    schedule.configure_sets(
        (
            RenderSet::Prepare,
            RenderSet::Queue,
            RenderSet::Opaque,
            RenderSet::Transparent,
            RenderSet::Submit,
        )
            .chain(),
    );
    schedule.add_systems(
        (
            begin_frame,
            (lucent_scene::animate.run_if(frame_ok), lap("animate")).chain(),
            (
                lucent_scene::propagate_transforms.run_if(frame_ok),
                lap("propagate_transforms"),
            )
                .chain(),
            (
                lucent_scene::update_skins.run_if(frame_ok),
                lap("update_skins"),
            )
                .chain(),
            // Inserts bounds through commands; the chain applies them before syncing.
            (
                lucent_scene::update_world_bounds.run_if(frame_ok),
                lap("update_world_bounds"),
            )
                .chain(),
            timed!(sync_instances),
            timed!(prepare_target),
            timed!(prepare_view),
            timed!(prepare_lights),
        )
            .chain()
            .in_set(RenderSet::Prepare),
    );
    schedule.add_systems(
        (
            timed!(cull_instances),
            timed!(queue_opaque),
            timed!(queue_transparent),
            timed!(prepare_oit),
            timed!(upload_instances),
        )
            .chain()
            .in_set(RenderSet::Queue),
    );
    schedule.add_systems(timed!(opaque_pass).in_set(RenderSet::Opaque));
    schedule.add_systems(timed!(transparent_pass).in_set(RenderSet::Transparent));
    schedule.add_systems(timed!(submit).in_set(RenderSet::Submit));
    schedule
}
