//! Layer 2, pipelines: the typed [`PipelineKey`] ([`key`]), the catalogue of every key
//! ([`catalogue`]), the shared layouts ([`layouts`]), the descriptor a key builds
//! ([`descriptor`]) and the cache that builds each pipeline on first use ([`cache`]).
//!
//! Imports only the GPU primitives below it.

pub mod cache;
pub mod catalogue;
pub mod descriptor;
pub mod key;
pub mod layouts;

pub use cache::PipelineCache;
pub(crate) use cache::Pipelines;
pub use key::{Alpha, DrawVariant, Faces, LightKinds, PipelineKey};
