//! Frames with several views (SPEC §11): the image the views are pasted into ([`FrameTarget`]), and the
//! per-camera copies of the view's resources ([`ViewStash`]) that are exchanged with
//! the world's while that camera's pass runs.

use super::frame::ViewSelect;
use super::target::{RenderTarget, Target};
use crate::error::{RenderError, missing};
use bevy_ecs::prelude::*;
use std::any::{Any, TypeId};

/// The image of a frame with views: each view is drawn in a target of its rectangle's
/// size and copied into it. `active` while the last frame was such a frame.
#[derive(Resource, Default)]
pub(crate) struct FrameTarget {
    pub target: Option<RenderTarget>,
    pub active: bool,
}

/// What the screen-space layer draws on: the frame's image in a frame of views, else
/// the one target.
pub(crate) fn overlay_target<'a>(
    target: &'a Target,
    frame: &'a FrameTarget,
    select: Option<&ViewSelect>,
) -> Result<&'a RenderTarget, RenderError> {
    let target = match select {
        Some(_) => frame.target.as_ref(),
        None => target.0.as_ref(),
    };
    target.ok_or_else(|| missing("target"))
}

/// Run condition: the screen-space layer draws in this pass of the schedule (the only
/// one, or the last view's).
pub(crate) fn overlay_now(select: Option<Res<ViewSelect>>) -> bool {
    select.is_none_or(|s| s.last)
}

/// One camera's copies of the per-view resources while another camera's are in the
/// world.
#[derive(Default)]
pub(crate) struct ViewStash(std::collections::HashMap<TypeId, Box<dyn Any + Send + Sync>>);

impl ViewStash {
    /// Exchanges the world's `T` with this stash's; a stash without one gives `fresh()`
    /// (or leaves the world without). Exchanging twice restores both.
    pub fn exchange<T: Resource>(&mut self, world: &mut World, fresh: impl FnOnce() -> Option<T>) {
        let resident = world.remove_resource::<T>();
        let stashed = match self.0.remove(&TypeId::of::<T>()) {
            Some(boxed) => boxed.downcast::<T>().ok().map(|b| *b),
            None => fresh(),
        };
        if let Some(value) = stashed {
            world.insert_resource(value);
        }
        if let Some(value) = resident {
            self.0.insert(TypeId::of::<T>(), Box::new(value));
        }
    }

    /// [`ViewStash::exchange`] with a default `T` for a stash without one.
    pub fn exchange_default<T: Resource + Default>(&mut self, world: &mut World) {
        self.exchange(world, || Some(T::default()));
    }
}
