//! Layer 3, GPU assets: the GPU copies of what the scene holds — mesh streams
//! ([`meshes`]), textures and their bind groups ([`textures`]), skinning and morph poses
//! ([`poses`]) and the retained instance store ([`instances`], kept current by
//! `sync_instances`).
//!
//! Each is uploaded once and then only where the scene changed. Imports the GPU
//! primitives and pipeline keys below it, nothing of the frame's order.

pub mod instances;
pub mod meshes;
pub mod poses;
pub mod textures;

pub(crate) use instances::{Instances, sync_instances};
pub(crate) use meshes::MeshBuffers;
pub(crate) use textures::{TextureBindings, TextureSet};
