//! The transparent pass of the sorting modes (`SortedBackToFront`, `Unsorted`,
//! `SortedTriangles`): the transparent phase in its queued order, depth tested against
//! the opaque depth and not written, each draw with its alpha mode's blend equation.
//! The order-independent modes replace this pass with their own (`techniques/`).

use crate::assets::Instances;
use crate::error::RenderError;
use crate::phase::items::TransparentPhase;
use crate::phase::record::{MainLoad, PassContext};
use crate::view::frame::PreparedView;
use bevy_ecs::prelude::*;

/// Run condition: the camera's mode is one this pass draws.
pub(crate) fn sorting_mode(view: Res<PreparedView>) -> bool {
    view.transparency()
        .is_some_and(|mode| !mode.is_order_independent())
}

/// Blends the transparent phase over the opaque image. No pass at all when nothing
/// blended is visible.
pub(crate) fn transparent_pass(
    phase: Res<TransparentPhase>,
    instances: Res<Instances>,
    mut context: PassContext,
) -> Result<(), RenderError> {
    if context.skip_empty(&phase, instances.blended) {
        return Ok(());
    }
    let base = context.list.transparent_base();
    context.record_main("transparent", MainLoad::Load, &phase.0, base)
}
