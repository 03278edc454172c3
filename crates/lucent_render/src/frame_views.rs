//! Frames of several views (SPEC §11): which frames are, and how one is drawn — the
//! frame schedule runs once per camera, in the cameras' order, with that camera's copies
//! of the per-view resources (view, targets, lights, culling, queues, phases, the
//! techniques' state, statistics) exchanged into the world; the resources every view
//! shares (devices, pipelines, meshes, textures, the instance store) stay put. Each view
//! draws in a target of its rectangle's size and is copied into the frame's image
//! (`passes/views.rs`), the screen-space layer draws on that image after the last view.

use crate::error::RenderError;
use crate::gpu::RenderDevice;
use crate::gpu::formats::color_format;
use crate::phase::items::{DrawList, OpaquePhase, TransparentPhase};
use crate::queue::cull::VisibleInstances;
use crate::queue::inputs::QueueInputs;
use crate::queue::opaque::OpaqueGroups;
use crate::queue::transparent::TransparentOrder;
use crate::schedule::{FrameErrors, RenderFrame};
use crate::stats::{FrameStats, ViewStats};
use crate::techniques::TECHNIQUES;
use crate::view::frame::ViewSelect;
use crate::view::frame::{FrameCount, PreparedView};
use crate::view::lights::{FrameBindings, FrameLightKinds};
use crate::view::select::{FrameTarget, ViewStash};
use crate::view::target::{RenderTarget, Target};
use bevy_ecs::prelude::*;
use lucent_scene::CameraView;

/// Each camera's copies of the per-view resources but the first view's (which live in
/// the world).
#[derive(Resource, Default)]
pub(crate) struct ViewStashes(std::collections::HashMap<Entity, ViewStash>);

/// The views of a frame of `size` when it is a frame of views: more than one camera,
/// or one that does not draw the whole target cleared. `None` for the one-camera frame
/// (drawn as it always was) and for frames the one-camera path reports an error for (no
/// camera, a bad size).
pub(crate) fn plan(world: &World, size: (u32, u32), max_side: u32) -> Option<Vec<CameraView>> {
    if size.0 > max_side || size.1 > max_side {
        return None;
    }
    lucent_scene::frame_views(world, size)
}

/// Exchanges every per-view resource of the world with `stash`'s.
pub(crate) fn exchange(world: &mut World, stash: &mut ViewStash) {
    stash.exchange_default::<PreparedView>(world);
    stash.exchange_default::<Target>(world);
    stash.exchange_default::<FrameLightKinds>(world);
    stash.exchange_default::<crate::view::shadows::ShadowInputs>(world);
    stash.exchange_default::<FrameBindings>(world);
    stash.exchange_default::<QueueInputs>(world);
    stash.exchange_default::<VisibleInstances>(world);
    stash.exchange_default::<OpaqueGroups>(world);
    stash.exchange_default::<DrawList>(world);
    stash.exchange_default::<TransparentOrder>(world);
    stash.exchange_default::<OpaquePhase>(world);
    stash.exchange_default::<TransparentPhase>(world);
    stash.exchange_default::<FrameStats>(world);
    stash.exchange_default::<crate::stats::Reported>(world);
    stash.exchange_default::<FrameCount>(world);
    // Only the first view's passes are timed (one timestamp ring per world).
    stash.exchange::<crate::gpu::timing::GpuTimer>(world, || None);
    for technique in &TECHNIQUES {
        (technique.per_view)(world, stash);
    }
}

/// Runs `f` on every stashed view's resources (each exchanged into the world and back).
pub(crate) fn for_each_stashed(world: &mut World, mut f: impl FnMut(&mut World)) {
    let Some(mut stashes) = world.remove_resource::<ViewStashes>() else {
        return;
    };
    for stash in stashes.0.values_mut() {
        exchange(world, stash);
        f(world);
        exchange(world, stash);
    }
    world.insert_resource(stashes);
}

/// Frees the stashes of cameras that no longer exist, and in a frame without views the
/// frame's image.
pub(crate) fn tidy(world: &mut World, views: bool) {
    if !views && let Some(mut frame) = world.get_resource_mut::<FrameTarget>() {
        frame.target = None;
        frame.active = false;
    }
    let Some(mut stashes) = world.remove_resource::<ViewStashes>() else {
        return;
    };
    stashes
        .0
        .retain(|&entity, _| world.get::<lucent_scene::Camera>(entity).is_some());
    world.insert_resource(stashes);
}

/// Draws a frame of `views` at `size`: each camera's pass of the schedule, then the
/// frame's statistics as the sum of the views' (with each view's in
/// [`FrameStats::views`]). Returns the last submission; stops at the first view that
/// fails (its error is in `FrameErrors`).
pub(crate) fn run(
    world: &mut World,
    views: &[CameraView],
    size: (u32, u32),
) -> Result<Option<wgpu::SubmissionIndex>, RenderError> {
    let Some(first) = views.first() else {
        return Err(RenderError::BadCamera {
            reason: "no camera's viewport lies on the target",
        });
    };
    ensure_image(world, first.entity, size);
    let mut stashes = world.remove_resource::<ViewStashes>().unwrap_or_default();
    let mut last = None;
    let mut shares = Vec::with_capacity(views.len());
    for (i, view) in views.iter().enumerate() {
        world.insert_resource(ViewSelect {
            view: *view,
            first: i == 0,
            last: i + 1 == views.len(),
        });
        let stash = (i > 0).then(|| stashes.0.entry(view.entity).or_default());
        if let Some(stash) = stash {
            exchange(world, stash);
            world.run_schedule(RenderFrame);
            shares.push((*view, world.resource::<FrameStats>().clone()));
            exchange(world, stash);
        } else {
            world.run_schedule(RenderFrame);
            shares.push((*view, world.resource::<FrameStats>().clone()));
        }
        if let Some(index) = world
            .resource_mut::<crate::passes::submit::Submitted>()
            .0
            .take()
        {
            last = Some(index);
        }
        if world.resource::<FrameErrors>().0.is_some() {
            break;
        }
    }
    world.remove_resource::<ViewSelect>();
    world.insert_resource(stashes);
    let stats = combine(world, shares);
    world.insert_resource(stats);
    Ok(last)
}

/// Keeps the frame's image at `size` in the first camera's encoding.
fn ensure_image(world: &mut World, first: Entity, size: (u32, u32)) {
    let output = world
        .get::<lucent_scene::Camera>(first)
        .map(|c| c.output)
        .unwrap_or_default();
    let format = color_format(output);
    let device = world.resource::<RenderDevice>().0.device.clone();
    let mut frame = world.resource_mut::<FrameTarget>();
    frame.active = true;
    let reuse = frame
        .target
        .as_ref()
        .is_some_and(|t| (t.width, t.height) == size && t.format == format);
    if !reuse {
        frame.target = Some(RenderTarget::new(&device, size.0, size.1, format, 1));
    }
}

/// The frame's statistics from its views': counts summed, lists joined, the first
/// view's frame number and GPU times.
fn combine(world: &World, shares: Vec<(CameraView, FrameStats)>) -> FrameStats {
    let mut total = FrameStats::default();
    for (i, (view, stats)) in shares.iter().enumerate() {
        if i == 0 {
            total.frame = stats.frame;
            total.gpu_us = stats.gpu_us.clone();
            total.gpu_frame = stats.gpu_frame;
        }
        total.add(stats);
        let name = world.get::<bevy_ecs::name::Name>(view.entity);
        let r = view.rect;
        total.views.push(ViewStats {
            camera: lucent_scene::entity_label(view.entity, name),
            rect: [r.x, r.y, r.width, r.height],
            stats: stats.clone(),
        });
    }
    total
}
