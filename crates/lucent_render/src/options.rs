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
    /// Leave out, per instance, the clusters of triangles (runs with a narrow normal
    /// cone; see `FrameStats::clusters_culled_backface`) that face away from the
    /// camera, before they reach the rasteriser — the default. Only where the GPU would
    /// cull every one of those triangles itself (one-sided materials, the back or
    /// front draw of a two-sided blended one; never skinned or morphed instances) and
    /// only where its decision cannot be turned by rounding, so the image is the same
    /// pixel for pixel. `false` submits every triangle (to compare).
    pub cull_backface_clusters: bool,
    /// Leave out entities hidden behind opaque geometry — the default. Two phases: the
    /// opaque entities not found hidden at the last test are drawn, their depth is
    /// reduced and read back, every other visible entity's box is tested against it,
    /// and the opaque ones found visible after all are drawn in a second pass, so
    /// nothing pops in and nothing visible is skipped (blended entities hidden by the
    /// first phase are left out too, under the sorting modes). Applies to a frame one
    /// camera draws over the whole target, single-sampled, with at least 64 entities in
    /// view (once on, until fewer than 48 are); it costs one wait for the GPU in a frame where the camera or any entity
    /// changed (and in the frame after a test that changed what is hidden), none in a
    /// still frame. `false` to compare.
    pub cull_occluded: bool,
    /// Fail the frame at the first entity that cannot be drawn (a non-finite transform,
    /// a bad material, an unknown mesh or texture, an invalid light), naming it — for
    /// tests and CI. Off by default: such an entity is left out, listed in
    /// `FrameStats::skipped` and printed once on stderr, and the rest is drawn, so one
    /// NaN from gameplay code does not end a game.
    pub strict: bool,
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self {
            batching: true,
            opaque_front_to_back: true,
            cull_backface_clusters: true,
            cull_occluded: true,
            strict: false,
        }
    }
}
