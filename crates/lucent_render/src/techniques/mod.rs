//! Layer 8, techniques: each one a module that owns its targets, pipeline variants,
//! prepare system and pass, and adds itself to the frame. The main passes never call
//! into a technique; a technique's systems run only while the camera asks for it (a
//! run condition on the frame's view) and free what they hold when it no longer does.
//!
//! | technique | prepares in | draws in |
//! |---|---|---|
//! | [`shadows`] | `TechniqueSet::Prepare` | `TechniqueSet::Prepare` (before the opaque pass) |
//! | [`occlusion`] | `RenderSet::Occlusion` | `RenderSet::Occlusion` (after the first opaque pass) |
//! | [`depth_peeling`] | `TechniqueSet::Prepare` | `RenderSet::Transparent` |
//! | [`weighted_blended`] | `TechniqueSet::Prepare` | `RenderSet::Transparent` |
//! | [`ui`] | `RenderSet::Overlay` | `RenderSet::Overlay` (over the resolved frame) |
//!
//! Adding a technique is a module with a [`Technique`] constant and one
//! line in [`TECHNIQUES`]: the schedule (`graph.rs`), the renderer's setup
//! (`Renderer::attach`) and its read-back (`Renderer::read_image`) loop over that list,
//! and nowhere else names a technique.

use crate::error::RenderError;
use crate::gpu::GpuContext;
use crate::view::select::ViewStash;
use bevy_ecs::schedule::Schedule;
use bevy_ecs::world::World;

pub mod depth_peeling;
pub mod labels;
pub mod occlusion;
pub mod shadows;
pub mod ui;
pub mod ui_atlas;
pub mod ui_image;
pub mod weighted_blended;

/// How a technique joins the frame.
pub(crate) struct Technique {
    /// Inserts its resources into a world the renderer is installed into (a new
    /// device: everything afresh).
    pub install: fn(&mut World),
    /// Adds its systems to the frame schedule.
    pub add_systems: fn(&mut Schedule),
    /// Runs after `Renderer::read_image` waited for the frame: reads back what the GPU
    /// reported for it (depth peeling's occlusion query).
    pub after_readback: fn(&mut World, &GpuContext) -> Result<(), RenderError>,
    /// A frame failed: forget what was kept from earlier frames (drawn again next).
    pub forget: fn(&mut World),
    /// Exchanges its per-camera state with a stash's, in a frame of several views
    /// (`frame_views.rs`); a technique of the whole frame (the screen-space layer) has
    /// none.
    pub per_view: fn(&mut World, &mut ViewStash),
}

/// Every technique, in the order their systems are added.
pub(crate) const TECHNIQUES: [Technique; 5] = [
    shadows::TECHNIQUE,
    occlusion::TECHNIQUE,
    depth_peeling::TECHNIQUE,
    weighted_blended::TECHNIQUE,
    ui::TECHNIQUE,
];
