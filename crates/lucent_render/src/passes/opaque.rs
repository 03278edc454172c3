//! The opaque pass: clear, then every opaque draw with depth `Greater` (reversed-Z) and
//! depth writes on.

use crate::error::RenderError;
use crate::phase::items::OpaquePhase;
use crate::phase::record::PassContext;
use bevy_ecs::prelude::*;
use lucent_scene::ClearColor;

/// Clears the target and draws the opaque phase. It always runs: with nothing opaque in
/// view it is the frame's clear.
pub(crate) fn opaque_pass(
    clear: Option<Res<ClearColor>>,
    phase: Res<OpaquePhase>,
    mut context: PassContext,
) -> Result<(), RenderError> {
    let c = clear.map(|c| c.0).unwrap_or(ClearColor::default().0);
    let clear = wgpu::Color {
        r: c.x as f64,
        g: c.y as f64,
        b: c.z as f64,
        a: c.w as f64,
    };
    context.record_main("opaque", Some(clear), &phase.0, 0)
}
