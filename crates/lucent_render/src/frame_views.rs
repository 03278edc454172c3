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
use crate::view::frame::PreparedView;
use crate::view::frame::ViewSelect;
use crate::view::lights::{FrameBindings, FrameLightKinds};
use crate::view::select::{FrameTarget, ViewStash};
use crate::view::target::{RenderTarget, Target};
use bevy_ecs::prelude::*;
use lucent_scene::CameraView;

/// Each camera's copies of the per-view resources but the one whose live in the world
/// (`resident`: the first view drawn last frame, or the one camera). Only cameras drawn
/// in the last frame keep theirs: a stash that missed a frame would miss its changes.
#[derive(Resource, Default)]
pub(crate) struct ViewStashes {
    stashes: std::collections::HashMap<Entity, ViewStash>,
    resident: Option<Entity>,
}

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
    for technique in &TECHNIQUES {
        (technique.per_view)(world, stash);
    }
}

/// Runs `f` on every stashed view's resources (each exchanged into the world and back),
/// with the view's camera.
pub(crate) fn for_each_stashed(world: &mut World, mut f: impl FnMut(&mut World, Entity)) {
    let Some(mut stashes) = world.remove_resource::<ViewStashes>() else {
        return;
    };
    for (&camera, stash) in stashes.stashes.iter_mut() {
        exchange(world, stash);
        f(world, camera);
        exchange(world, stash);
    }
    world.insert_resource(stashes);
}

/// The camera whose per-view resources live in the world (see [`ViewStashes`]).
pub(crate) fn resident(world: &World) -> Option<Entity> {
    world.get_resource::<ViewStashes>().and_then(|s| s.resident)
}

/// Before a one-camera frame: the frame's image and every stash freed, the camera made
/// the world's resident (a view kept from another camera forgets its last good view).
pub(crate) fn single(world: &mut World) {
    if let Some(mut frame) = world.get_resource_mut::<FrameTarget>() {
        frame.target = None;
        frame.active = false;
    }
    let camera = world
        .try_query_filtered::<Entity, With<lucent_scene::Camera>>()
        .and_then(|mut q| q.single(world).ok());
    let Some(mut stashes) = world.get_resource_mut::<ViewStashes>() else {
        return;
    };
    stashes.stashes.clear();
    let moved = stashes.resident != camera;
    stashes.resident = camera;
    if moved && let Some(mut view) = world.get_resource_mut::<PreparedView>() {
        view.forget_last_good();
    }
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
    // Only this frame's cameras keep a stash: one not drawn would miss its changes.
    stashes
        .stashes
        .retain(|camera, _| views.iter().any(|v| v.entity == *camera));
    if stashes.resident != Some(first.entity) {
        // The first camera's resources come into the world (fresh for a new one); the
        // old resident's go to its stash, if it is drawn this frame.
        let mut incoming = stashes.stashes.remove(&first.entity).unwrap_or_default();
        exchange(world, &mut incoming);
        if let Some(old) = stashes.resident
            && views.iter().any(|v| v.entity == old)
        {
            stashes.stashes.insert(old, incoming);
        }
        stashes.resident = Some(first.entity);
    }
    let mut last = None;
    let mut shares = Vec::with_capacity(views.len());
    for (i, view) in views.iter().enumerate() {
        world.insert_resource(ViewSelect {
            view: *view,
            first: i == 0,
            last: i + 1 == views.len(),
        });
        let stash = (i > 0).then(|| stashes.stashes.entry(view.entity).or_default());
        if let Some(stash) = stash {
            exchange(world, stash);
            // Only the first view's passes are timed (one timestamp ring per world).
            let timer = world.remove_resource::<crate::gpu::timing::GpuTimer>();
            world.run_schedule(RenderFrame);
            if let Some(timer) = timer {
                world.insert_resource(timer);
            }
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
    for (i, (view, stats)) in shares.into_iter().enumerate() {
        if i == 0 {
            total.frame = stats.frame;
            total.gpu_us = stats.gpu_us.clone();
            total.gpu_frame = stats.gpu_frame;
        }
        total.add(&stats);
        let name = world.get::<bevy_ecs::name::Name>(view.entity);
        let r = view.rect;
        total.views.push(ViewStats {
            entity: view.entity,
            camera: lucent_scene::entity_label(view.entity, name),
            rect: [r.x, r.y, r.width, r.height],
            stats,
        });
    }
    total
}
