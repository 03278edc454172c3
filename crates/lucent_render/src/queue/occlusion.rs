//! Occlusion culling's state in the queue ([`OcclusionState`]): which visible opaque
//! instances the first phase leaves out because the last test found them hidden. The
//! test itself, after the first opaque pass, and the second phase that draws what it
//! finds visible after all, are the `occlusion` technique's (`techniques/`).

use crate::phase::items::DrawItem;
use bevy_ecs::prelude::*;

/// What occlusion culling carries from one frame to the next and from the queue to
/// its test.
#[derive(Resource, Default)]
pub(crate) struct OcclusionState {
    /// It applies to this frame: the option is on, one camera draws the whole target,
    /// single-sampled.
    pub active: bool,
    /// By slot: hidden at the last test, so the first phase leaves it out.
    pub hidden: Vec<bool>,
    /// A queue rebuilt its lists this frame: the test must run.
    pub pending: bool,
    /// The last test changed `hidden`: the opaque queue must rebuild.
    pub changed: bool,
    /// It stopped applying this frame: the transparent queue must rebuild the list the
    /// last test filtered (the opaque queue rebuilds as it notices).
    pub released: bool,
    /// The second phase: draws of the deferred instances the test found visible, and
    /// where their slots start in the draw list.
    pub revealed: Vec<DrawItem>,
    pub revealed_base: u32,
    /// Entities the last test kept from being drawn (deferred ones still hidden, and
    /// hidden blended ones).
    pub occluded: usize,
}

impl OcclusionState {
    /// Whether `slot` was hidden at the last test.
    pub fn is_hidden(&self, slot: u32) -> bool {
        self.hidden.get(slot as usize).copied().unwrap_or(false)
    }

    /// Occlusion culling stops applying: nothing is left out any more.
    pub fn reset(&mut self) {
        self.hidden.clear();
        self.revealed.clear();
        self.changed = false;
        self.occluded = 0;
    }
}
