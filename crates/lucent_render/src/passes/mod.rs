//! Layer 7, the passes: [`opaque`] (clear and the opaque phase), [`transparent`] (the
//! transparent phase of the sorting modes), [`views`] (a frame of several views: each
//! copied into the frame's image) and [`submit`] (one command buffer per view). Each
//! records through `phase::record` and calls into no technique.

pub mod opaque;
pub mod submit;
pub mod transparent;
pub mod views;
