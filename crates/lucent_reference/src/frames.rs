//! World matrices in `f64`, composed up the `ChildOf` chain, and how errors name an
//! entity: shared by the extraction of draws and of lights.

use bevy_ecs::world::World;
use glam::{DMat3, DMat4};
use lucent_scene::{ChildOf, Transform};

/// How errors name `entity` (by its `Name` when it has one, as on the GPU).
pub(crate) fn label(world: &World, entity: bevy_ecs::entity::Entity) -> String {
    lucent_scene::entity_label(entity, world.get::<bevy_ecs::name::Name>(entity))
}

/// The world matrix of `entity` (identity for its own missing `Transform`), checked
/// as a mesh entity's is.
pub(crate) fn entity_frame(
    world: &World,
    entity: bevy_ecs::entity::Entity,
) -> Result<DMat4, String> {
    let local = world
        .get::<Transform>(entity)
        .copied()
        .unwrap_or(Transform::IDENTITY);
    local.validate()?;
    world_matrix(world, entity, &local)
}

/// SPEC §6's `world = world(parent) · T · R · S`, composed in `f64` from the local
/// transforms up the `ChildOf` chain (independently of the GPU's `GlobalTransform`;
/// ancestors without a `Transform` count as identity). As on the GPU, the entity's own
/// transform and the composed product are checked, not each ancestor: fails for a chain
/// deeper than `lucent_scene::MAX_DEPTH` (a cycle) or a singular or non-finite product.
pub(crate) fn world_matrix(
    world: &World,
    entity: bevy_ecs::entity::Entity,
    transform: &Transform,
) -> Result<DMat4, String> {
    let mut model = transform.matrix().as_dmat4();
    let mut current = entity;
    let mut depth = 0;
    while let Some(ChildOf(parent)) = world.get::<ChildOf>(current) {
        depth += 1;
        if depth > lucent_scene::MAX_DEPTH {
            return Err(format!(
                "its parent chain is deeper than {} (a cycle?)",
                lucent_scene::MAX_DEPTH
            ));
        }
        current = *parent;
        if let Some(local) = world.get::<Transform>(current) {
            model = local.matrix().as_dmat4() * model;
        }
    }
    let linear = DMat3::from_mat4(model);
    // The GPU's f32 world matrix must be usable too (SPEC: the same rule everywhere).
    lucent_scene::GlobalTransform(model.as_mat4()).validate()?;
    if !(model.is_finite() && linear.determinant().abs() > 0.0) {
        return Err("the composed world transform is singular".into());
    }
    Ok(model)
}
