//! [`RenderOptions`]: how the renderer records draws.

use bevy_ecs::resource::Resource;

/// How the renderer records draws.
#[derive(Resource, Clone, Copy, Debug, PartialEq, Eq)]
pub struct RenderOptions {
    /// One instanced draw per (pipeline, mesh, texture) group — the default. `false`
    /// draws every instance with a draw call of its own (same order, same image): a
    /// debugging aid and the baseline that instancing is measured against.
    pub batching: bool,
    /// Inside each opaque draw, instances go nearest first (by view depth of their box
    /// centre) so the depth test rejects hidden fragments before shading — the default.
    /// `false` keeps them in a fixed order (fewer draw-list uploads while the camera
    /// moves, more overdraw).
    pub opaque_front_to_back: bool,
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self {
            batching: true,
            opaque_front_to_back: true,
        }
    }
}
