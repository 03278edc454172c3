//! [`QueueInputs`]: what every queue result depends on besides the instances — the
//! frame's view (camera, transparency mode, target format and samples), the light
//! kinds and the options — and whether it changed since last frame, so each queue step
//! can keep last frame's result when nothing it reads changed.

use crate::error::RenderError;
use crate::options::RenderOptions;
use crate::pipeline::LightKinds;
use crate::view::frame::{FrameView, PreparedView};
use crate::view::lights::FrameLightKinds;
use bevy_ecs::prelude::*;

/// The inputs one frame's queue results were computed for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Inputs {
    pub view: FrameView,
    pub lights: LightKinds,
    pub options: RenderOptions,
}

/// This frame's queue inputs and whether they differ from last frame's.
#[derive(Resource, Default)]
pub(crate) struct QueueInputs {
    current: Option<Inputs>,
    /// `current` differs from last frame's (or was forgotten).
    pub changed: bool,
}

impl QueueInputs {
    /// This frame's inputs (after `track_queue_inputs`).
    pub fn get(&self) -> Result<&Inputs, RenderError> {
        self.current
            .as_ref()
            .ok_or_else(|| crate::error::missing("the frame's queue inputs"))
    }

    /// Makes the next frame cull, group, sort and prepare pipelines afresh (after a
    /// failed frame, whose partial results must not be reused).
    pub fn forget(&mut self) {
        self.current = None;
    }
}

/// Compares this frame's inputs with last frame's.
pub(crate) fn track_queue_inputs(
    view: Res<PreparedView>,
    kinds: Res<FrameLightKinds>,
    options: Res<RenderOptions>,
    mut inputs: ResMut<QueueInputs>,
) -> Result<(), RenderError> {
    let now = Inputs {
        view: *view.get()?,
        lights: kinds.0,
        options: *options,
    };
    inputs.changed = inputs.current != Some(now);
    inputs.current = Some(now);
    Ok(())
}
