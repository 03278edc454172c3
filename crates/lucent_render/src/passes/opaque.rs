//! The opaque pass: clear, then every opaque draw with depth `Greater` (reversed-Z) and
//! depth writes on.

use crate::error::RenderError;
use crate::phase::items::OpaquePhase;
use crate::phase::record::{MainLoad, PassContext};
use crate::view::frame::PreparedView;
use bevy_ecs::prelude::*;
use lucent_scene::ClearColor;

/// Clears the target (the colour only for a view that clears: SPEC §11) and draws the
/// opaque phase. It always runs: with nothing opaque in view it is the frame's clear.
pub(crate) fn opaque_pass(
    clear: Option<Res<ClearColor>>,
    view: Res<PreparedView>,
    phase: Res<OpaquePhase>,
    mut context: PassContext,
) -> Result<(), RenderError> {
    let load = if view.get()?.loads {
        MainLoad::ClearDepth
    } else {
        MainLoad::Clear(super::views::clear_color(clear.as_deref()))
    };
    context.record_main("opaque", load, &phase.0, 0)
}
