//! Layer 1, GPU primitives: the device ([`GpuContext`]), CPU arrays mirrored in storage
//! buffers ([`array`]), the byte layouts the shaders read ([`data`]), texture formats,
//! the WGSL sources, textures and attachments, readback and pass timing.
//!
//! Nothing here knows about scenes, pipelines or the frame's order; every later stage
//! builds on these.

pub mod array;
pub mod context;
pub mod data;
pub mod formats;
pub mod fullscreen;
pub mod readback;
pub mod shaders;
pub mod texture;
pub mod timing;

pub use context::{AdapterSummary, BackendChoice, GpuContext, RenderDevice, list_adapters};
