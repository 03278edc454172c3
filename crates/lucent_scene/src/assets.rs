//! Unloading meshes and textures: checked removal ([`remove_mesh`], [`remove_texture`]
//! refuse a handle an entity still uses) and a sweep of everything no entity uses
//! ([`remove_unused_assets`]), so a game that loads and unloads levels keeps its memory
//! flat. Renderers free their GPU copies at the next frame (they watch the stores'
//! removal counts).

use crate::{Material, Mesh, MeshHandle, Meshes, Texture, TextureHandle, Textures};
use bevy_ecs::entity::Entity;
use bevy_ecs::name::Name;
use bevy_ecs::world::World;
use std::collections::HashSet;
use std::sync::Arc;

/// Why an asset could not be removed.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum AssetError {
    /// An entity still draws the mesh: the handle and that entity (by `Name` when it
    /// has one).
    #[error("mesh {0} is still drawn by {1}")]
    MeshInUse(u32, String),
    /// A material still reads the texture: the handle and the first entity using it.
    #[error("texture {0} is still used by the material of {1}")]
    TextureInUse(u32, String),
    /// The store holds no mesh under the handle (never issued, or removed already).
    #[error("there is no mesh {0} to remove")]
    UnknownMesh(u32),
    /// The store holds no texture under the handle.
    #[error("there is no texture {0} to remove")]
    UnknownTexture(u32),
}

/// What [`remove_unused_assets`] freed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RemovedAssets {
    /// Meshes removed.
    pub meshes: usize,
    /// Textures removed.
    pub textures: usize,
}

impl Material {
    /// Every texture the material reads: diffuse, emissive and the surface maps.
    pub fn texture_handles(&self) -> impl Iterator<Item = TextureHandle> + '_ {
        [self.diffuse_texture, self.emissive_texture]
            .into_iter()
            .flatten()
            .chain(self.maps.handles().map(|(_, h)| h))
    }
}

fn label(world: &World, entity: Entity) -> String {
    crate::entity_label(entity, world.get::<Name>(entity))
}

/// Removes the mesh behind `handle` unless an entity's [`MeshHandle`] still names it.
pub fn remove_mesh(world: &mut World, handle: MeshHandle) -> Result<Mesh, AssetError> {
    let user = world
        .try_query::<(Entity, &MeshHandle)>()
        .and_then(|mut q| q.iter(world).find(|(_, h)| **h == handle).map(|(e, _)| e));
    if let Some(entity) = user {
        return Err(AssetError::MeshInUse(handle.0, label(world, entity)));
    }
    world
        .get_resource_mut::<Meshes>()
        .and_then(|mut meshes| meshes.remove(handle))
        .ok_or(AssetError::UnknownMesh(handle.0))
}

/// Removes the texture behind `handle` unless an entity's [`Material`] still reads it.
pub fn remove_texture(
    world: &mut World,
    handle: TextureHandle,
) -> Result<Arc<Texture>, AssetError> {
    let user = world.try_query::<(Entity, &Material)>().and_then(|mut q| {
        q.iter(world)
            .find(|(_, m)| m.texture_handles().any(|h| h == handle))
            .map(|(e, _)| e)
    });
    if let Some(entity) = user {
        return Err(AssetError::TextureInUse(handle.0, label(world, entity)));
    }
    world
        .get_resource_mut::<Textures>()
        .and_then(|mut textures| textures.remove(handle))
        .ok_or(AssetError::UnknownTexture(handle.0))
}

/// Removes every mesh no entity's [`MeshHandle`] names and every texture no entity's
/// [`Material`] reads — call it after despawning a level (or before loading the next).
/// Meshes and textures added but not yet given to an entity count as unused: spawn
/// their entities first.
pub fn remove_unused_assets(world: &mut World) -> RemovedAssets {
    let used_meshes: HashSet<MeshHandle> = world
        .try_query::<&MeshHandle>()
        .map(|mut q| q.iter(world).copied().collect())
        .unwrap_or_default();
    let used_textures: HashSet<TextureHandle> = world
        .try_query::<&Material>()
        .map(|mut q| q.iter(world).flat_map(|m| m.texture_handles()).collect())
        .unwrap_or_default();
    let mut removed = RemovedAssets::default();
    if let Some(mut meshes) = world.get_resource_mut::<Meshes>() {
        let unused: Vec<MeshHandle> = meshes
            .iter()
            .map(|(h, _)| h)
            .filter(|h| !used_meshes.contains(h))
            .collect();
        for handle in unused {
            meshes.remove(handle);
            removed.meshes += 1;
        }
    }
    if let Some(mut textures) = world.get_resource_mut::<Textures>() {
        let unused: Vec<TextureHandle> = textures
            .handles()
            .filter(|h| !used_textures.contains(h))
            .collect();
        for handle in unused {
            textures.remove(handle);
            removed.textures += 1;
        }
    }
    removed
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitives;

    #[test]
    fn checked_removal_refuses_handles_in_use_and_the_sweep_frees_the_rest() {
        let mut world = World::new();
        let mut meshes = Meshes::default();
        let cube = meshes.add(primitives::cube(1.0).unwrap());
        let spare = meshes.add(primitives::cube(2.0).unwrap());
        world.insert_resource(meshes);
        let mut textures = Textures::default();
        let image = || Texture::new("white", 1, 1, vec![255; 4]).unwrap();
        let used = textures.add(image());
        let unused = textures.add(image());
        world.insert_resource(textures);
        let material = Material {
            diffuse_texture: Some(used),
            ..Material::default()
        };
        let paddle = world.spawn((cube, material, Name::new("paddle"))).id();
        assert_eq!(
            remove_mesh(&mut world, cube).unwrap_err(),
            AssetError::MeshInUse(cube.0, format!("`paddle` ({paddle})"))
        );
        assert!(matches!(
            remove_texture(&mut world, used),
            Err(AssetError::TextureInUse(..))
        ));
        assert_eq!(
            remove_unused_assets(&mut world),
            RemovedAssets {
                meshes: 1,
                textures: 1
            }
        );
        assert!(world.resource::<Meshes>().get(spare).is_none());
        assert!(world.resource::<Textures>().get(unused).is_none());
        assert_eq!(
            remove_mesh(&mut world, spare).unwrap_err(),
            AssetError::UnknownMesh(spare.0)
        );
        // Despawned, the paddle's assets go; handles are never issued again.
        world.despawn(paddle);
        remove_mesh(&mut world, cube).unwrap();
        remove_texture(&mut world, used).unwrap();
        let meshes = world.resource::<Meshes>();
        assert_eq!((meshes.len(), meshes.removals()), (0, 2));
        let next = world
            .resource_mut::<Meshes>()
            .add(primitives::cube(1.0).unwrap());
        assert_eq!(next, MeshHandle(2));
        assert!(world.resource::<Textures>().is_empty());
    }
}
