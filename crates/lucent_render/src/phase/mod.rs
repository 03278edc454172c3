//! Layer 5, phase items and draw recording: the draws each phase holds ([`items`]) and
//! the one place they are recorded into a render pass ([`record`]: pipelines, bind
//! groups and vertex buffers set only when they change, statistics added per pass).
//!
//! The queue stage above fills the phases; the passes and techniques above that
//! record them.

pub mod items;
pub mod record;
