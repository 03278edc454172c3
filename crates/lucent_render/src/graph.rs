//! The render graph: a frame is a fixed sequence of plain ECS systems. This module only
//! assembles them (the vocabulary is in `schedule.rs`); what they share lives next to
//! the system that owns it.
//!
//! ```text
//! RenderSet::Prepare      begin_frame, animate, propagate_transforms,
//!                         propagate_visibility, update_skins,
//!                         update_world_bounds, sync_instances,
//!                         prepare_view (the camera read), prepare_target, prepare_lights
//! RenderSet::Queue        track_queue_inputs, cull_instances, queue_opaque,
//!                         queue_transparent, upload_instances;
//!                         then TechniqueSet::Prepare (each technique's prepare system)
//! RenderSet::Opaque       opaque_pass       (clear; depth Greater — reversed-Z —, writes on)
//! RenderSet::Occlusion    occlusion_readback, occlusion_test, revealed_pass (one camera
//!                         over the whole target: the first phase's depth read back,
//!                         hidden entities left out, the second opaque phase)
//! RenderSet::Transparent  transparent_pass  (sorting modes: depth Greater, writes off, blend;
//!                         skipped if empty) or the camera's technique's pass
//! RenderSet::Compose      paste_view        (a frame of several views: the view copied
//!                         into the frame's image; begin_view before the opaque pass
//!                         clears that image in the first view and gives a view that
//!                         does not clear what lies under it)
//! RenderSet::Overlay      prepare_ui, ui_pass (the screen-space layer, after the last view)
//! RenderSet::Submit       submit            (one command buffer per view; no wait, no readback)
//! ```
//!
//! Systems return `Result<(), RenderError>`; `record_error` stores the first failure in
//! `FrameErrors` and every later system is skipped by the `frame_ok` run condition, so
//! one error yields one clear message instead of a cascade. After each system a lap
//! records its CPU time in `FrameStats::cpu_us` under the system's name.

pub use crate::schedule::{RenderFrame, RenderSet};

use crate::assets::sync_instances;
use crate::passes::opaque::opaque_pass;
use crate::passes::submit::submit;
use crate::passes::transparent::{sorting_mode, transparent_pass};
use crate::passes::views::{begin_view, paste_view};
use crate::queue::cull::cull_instances;
use crate::queue::inputs::track_queue_inputs;
use crate::queue::opaque::queue_opaque;
use crate::queue::transparent::queue_transparent;
use crate::queue::upload::upload_instances;
use crate::schedule::{TechniqueSet, frame_ok, lap, timed};
use crate::techniques::TECHNIQUES;
use crate::view::frame::{begin_frame, prepare_view};
use crate::view::lights::prepare_lights;
use crate::view::target::prepare_target;
use bevy_ecs::prelude::*;
use bevy_ecs::schedule::SingleThreadedExecutor;

/// Whether the frame keeps the scene's bookkeeping itself: not when the world's owner
/// already has (`lucent_scene::SceneKeptCurrent`, the `lucent` App).
fn bookkeeping(kept: Option<bevy_ecs::prelude::Res<lucent_scene::SceneKeptCurrent>>) -> bool {
    kept.is_none()
}

/// Whether this pass of the schedule is the frame's first (the only one, or the first
/// view's): the world's bookkeeping and the instance store are brought up to date once a
/// frame, not once per camera.
fn first_view(select: Option<Res<crate::view::frame::ViewSelect>>) -> bool {
    select.is_none_or(|s| s.first)
}

/// Builds the frame schedule: the core systems, then each technique's.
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
            RenderSet::Occlusion,
            RenderSet::Transparent,
            RenderSet::Compose,
            RenderSet::Overlay,
            RenderSet::Submit,
        )
            .chain(),
    );
    schedule.configure_sets(TechniqueSet::Prepare.in_set(RenderSet::Queue));
    schedule.add_systems(
        (
            begin_frame,
            (
                lucent_scene::animate
                    .run_if(frame_ok)
                    .run_if(bookkeeping)
                    .run_if(first_view),
                lap("animate"),
            )
                .chain(),
            (
                lucent_scene::propagate_transforms
                    .run_if(frame_ok)
                    .run_if(bookkeeping)
                    .run_if(first_view),
                lap("propagate_transforms"),
            )
                .chain(),
            (
                lucent_scene::propagate_visibility
                    .run_if(frame_ok)
                    .run_if(bookkeeping)
                    .run_if(first_view),
                lap("propagate_visibility"),
            )
                .chain(),
            (
                lucent_scene::update_skins
                    .run_if(frame_ok)
                    .run_if(bookkeeping)
                    .run_if(first_view),
                lap("update_skins"),
            )
                .chain(),
            // Inserts bounds through commands; the chain applies them before syncing.
            (
                lucent_scene::update_world_bounds
                    .run_if(frame_ok)
                    .run_if(bookkeeping)
                    .run_if(first_view),
                lap("update_world_bounds"),
            )
                .chain(),
            (
                crate::assets::release_removed_assets
                    .run_if(frame_ok)
                    .run_if(first_view),
                lap("release_removed_assets"),
            )
                .chain(),
            timed!(sync_instances).run_if(first_view),
            timed!(prepare_view),
            timed!(prepare_target),
            timed!(prepare_lights),
        )
            .chain()
            .in_set(RenderSet::Prepare),
    );
    schedule.add_systems(
        (
            timed!(track_queue_inputs),
            timed!(cull_instances),
            timed!(queue_opaque),
            timed!(queue_transparent),
            timed!(upload_instances),
        )
            .chain()
            .in_set(RenderSet::Queue)
            .before(TechniqueSet::Prepare),
    );
    schedule.add_systems(
        (timed!(begin_view), timed!(opaque_pass))
            .chain()
            .in_set(RenderSet::Opaque),
    );
    schedule.add_systems(timed!(paste_view).in_set(RenderSet::Compose));
    schedule.add_systems(
        timed!(transparent_pass)
            .run_if(sorting_mode)
            .in_set(RenderSet::Transparent),
    );
    schedule.add_systems(timed!(submit).in_set(RenderSet::Submit));
    for technique in &TECHNIQUES {
        (technique.add_systems)(&mut schedule);
    }
    schedule
}
