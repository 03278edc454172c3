//! Layer 3, GPU assets: the GPU copies of what the scene holds — mesh streams
//! ([`meshes`]), textures and their bind groups ([`textures`]), skinning and morph poses
//! ([`poses`]), each mesh's triangle clusters for back-face culling ([`clusters`]) and
//! the retained instance store ([`instances`], kept current by
//! `sync_instances`).
//!
//! Each is uploaded once and then only where the scene changed. Imports the GPU
//! primitives and pipeline keys below it, nothing of the frame's order.

pub mod clusters;
mod drawable;
pub mod instances;
pub mod meshes;
pub mod poses;
pub mod textures;

pub(crate) use instances::{Instances, sync_instances};
pub(crate) use meshes::MeshBuffers;
pub(crate) use textures::{TextureBindings, TextureSet};

/// The stores' removal counts the GPU copies were last pruned at.
#[derive(bevy_ecs::resource::Resource, Default)]
pub(crate) struct SeenRemovals {
    meshes: u64,
    textures: u64,
}

/// Frees the GPU copies of meshes and textures removed from the stores (only when a
/// store's removal count moved).
pub(crate) fn release_removed_assets(
    meshes: Option<bevy_ecs::system::Res<lucent_scene::Meshes>>,
    textures: Option<bevy_ecs::system::Res<lucent_scene::Textures>>,
    mut seen: bevy_ecs::system::ResMut<SeenRemovals>,
    mut mesh_buffers: bevy_ecs::system::ResMut<MeshBuffers>,
    mut bindings: bevy_ecs::system::ResMut<TextureBindings>,
) {
    if let Some(meshes) = meshes
        && meshes.removals() != seen.meshes
    {
        seen.meshes = meshes.removals();
        mesh_buffers.0.retain(|h| meshes.get(h).is_some());
    }
    if let Some(textures) = textures
        && textures.removals() != seen.textures
    {
        seen.textures = textures.removals();
        bindings.0.retain(|h| textures.get(h).is_some());
    }
}
