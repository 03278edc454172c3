//! Layer 6, the queue: what the frame draws and in which order, as phase items.
//!
//! ```text
//! track_queue_inputs  the frame's view, light kinds and options vs last frame's
//! cull_instances      frustum test of every instance's world box → visible slots
//! queue_opaque        visible opaque slots grouped by (pipeline, mesh, texture), front
//!                     to back inside a group → one instanced draw per group, or per
//!                     run of clusters kept alike (`backface`)
//! queue_transparent   visible blended slots back to front (radix sort, ties by entity);
//!                     runs of equal (pipeline, mesh, texture) → one instanced draw
//!                     each, of the clusters any of its instances keeps;
//!                     `SortedTriangles`: every visible blended triangle instead
//! upload_instances    changed instances and materials, and the changed span of the
//!                     draw list, to the GPU
//! ```
//!
//! Each step reuses last frame's result when nothing it depends on changed (the queue
//! inputs, the instances it reads), so a static frame culls, groups and sorts nothing
//! and uploads nothing; what is left per entity is bevy's change-tick check in
//! `sync_instances`. [`draw_preparer`] makes a queued draw's mesh stream, textures and
//! pipeline ready on first use.

pub mod backface;
pub mod cull;
pub mod draw_preparer;
pub mod frustum;
pub mod inputs;
pub mod occlusion;
pub mod opaque;
pub mod sort;
pub mod sorted_triangles;
pub mod transparent;
pub mod upload;
