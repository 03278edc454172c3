//! World-space bounding boxes, kept up to date only where something moved.

use crate::{MeshHandle, Meshes, Transform, mesh::Aabb};
use bevy_ecs::prelude::*;

/// The world-space bounding box of an entity's mesh under its transform. Maintained by
/// [`update_world_bounds`]; the transparent sort key is the view depth of its centre.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct WorldBounds(pub Aabb);

/// Computes [`WorldBounds`] for entities that have none yet and recomputes it for those
/// whose transform or mesh changed; every other entity keeps its cached box.
#[allow(clippy::type_complexity)]
pub fn update_world_bounds(
    mut commands: Commands,
    meshes: Option<Res<Meshes>>,
    missing: Query<(Entity, &MeshHandle, &Transform), Without<WorldBounds>>,
    mut changed: Query<
        (&MeshHandle, &Transform, &mut WorldBounds),
        Or<(Changed<Transform>, Changed<MeshHandle>)>,
    >,
) {
    let Some(meshes) = meshes else {
        return;
    };
    let world_box = |handle: &MeshHandle, transform: &Transform| {
        meshes
            .get(*handle)
            .map(|m| m.bounds().transformed(&transform.matrix()))
    };
    for (entity, handle, transform) in &missing {
        if let Some(aabb) = world_box(handle, transform) {
            commands.entity(entity).insert(WorldBounds(aabb));
        }
    }
    for (handle, transform, mut bounds) in &mut changed {
        if let Some(aabb) = world_box(handle, transform) {
            bounds.set_if_neq(WorldBounds(aabb));
        }
    }
}
