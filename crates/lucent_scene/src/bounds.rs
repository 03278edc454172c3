//! World-space bounding boxes, kept up to date only where something moved.

use crate::deform::{MorphWeights, SkinPose, SkinnedMesh, entity_bounds};
use crate::{Aabb, GlobalTransform, MeshHandle, Meshes};
use bevy_ecs::prelude::*;

/// The world-space bounding box of an entity's mesh under its [`GlobalTransform`]. Maintained by
/// [`update_world_bounds`]; the transparent sort key is the view depth of its centre.
///
/// Inserted with every [`MeshHandle`] (a required component, so spawning moves no
/// entity between archetypes later) as an empty box at the origin, and filled in by the
/// next [`update_world_bounds`] (the `lucent` App runs it after `Update`, renderers at
/// the start of a frame).
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct WorldBounds(pub Aabb);

impl Default for WorldBounds {
    fn default() -> Self {
        Self(Aabb {
            min: glam::Vec3::ZERO,
            max: glam::Vec3::ZERO,
        })
    }
}

/// Computes [`WorldBounds`] for new entities (and any whose box was removed) and
/// recomputes it for those whose transform, mesh, skin, skin pose or morph weights
/// changed, or that lost their skin or weights; every other entity keeps its cached
/// box. An entity whose mesh is not in the store yet is tried again every run until it
/// is (its box stays the default until then). Deformed meshes get
/// [`crate::deform::deformed_bounds`].
#[allow(clippy::type_complexity, clippy::too_many_arguments)]
pub fn update_world_bounds(
    mut commands: Commands,
    meshes: Option<Res<Meshes>>,
    missing: Query<(Entity, &MeshHandle, &GlobalTransform, Deformers), Without<WorldBounds>>,
    mut placed: ParamSet<(
        Query<
            Entity,
            (
                With<WorldBounds>,
                Or<(
                    Changed<GlobalTransform>,
                    Changed<MeshHandle>,
                    Changed<SkinnedMesh>,
                    Changed<SkinPose>,
                    Changed<MorphWeights>,
                )>,
            ),
        >,
        Query<(&MeshHandle, &GlobalTransform, Deformers, &mut WorldBounds)>,
    )>,
    mut lost_skins: RemovedComponents<SkinnedMesh>,
    mut lost_weights: RemovedComponents<MorphWeights>,
    mut waiting: Local<Vec<Entity>>,
) {
    // Changed, lost a skin or weights (no Changed fires for that), or waiting for mesh.
    let mut due: Vec<Entity> = placed.p0().iter().collect();
    due.extend(lost_skins.read().chain(lost_weights.read()));
    due.append(&mut waiting);
    due.sort_unstable();
    due.dedup();
    let Some(meshes) = meshes else {
        *waiting = due;
        return;
    };
    for (entity, handle, transform, deformers) in &missing {
        if let Some(aabb) = entity_bounds(&meshes, *handle, transform, deformation(deformers)) {
            commands.entity(entity).insert(WorldBounds(aabb));
        }
    }
    let mut all = placed.p1();
    for entity in due {
        let Ok((handle, transform, deformers, mut bounds)) = all.get_mut(entity) else {
            continue;
        };
        match entity_bounds(&meshes, *handle, transform, deformation(deformers)) {
            Some(aabb) => {
                bounds.set_if_neq(WorldBounds(aabb));
            }
            None => waiting.push(entity),
        }
    }
}

/// What deforms an entity's mesh, as queried.
pub(crate) type Deformers = (
    Option<&'static SkinnedMesh>,
    Option<&'static SkinPose>,
    Option<&'static MorphWeights>,
);

/// The pose counts only while the entity has its skin (`SkinPose` outlives a removed
/// `SkinnedMesh`).
pub(crate) fn deformation<'a>(
    (skin, pose, weights): (
        Option<&'a SkinnedMesh>,
        Option<&'a SkinPose>,
        Option<&'a MorphWeights>,
    ),
) -> crate::deform::Deformation<'a> {
    (pose.filter(|_| skin.is_some()), weights)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Transform, primitives, propagate_transforms};
    use bevy_ecs::schedule::Schedule;
    use glam::Vec3;

    #[test]
    fn only_moved_entities_get_new_bounds() {
        let mut world = World::new();
        let mut meshes = Meshes::default();
        let cube = meshes.add(primitives::cube(2.0).unwrap());
        world.insert_resource(meshes);
        let still = world.spawn((cube, Transform::IDENTITY)).id();
        let moving = world.spawn((cube, Transform::IDENTITY)).id();
        let mut schedule = Schedule::default();
        schedule.add_systems((propagate_transforms, update_world_bounds).chain());
        schedule.run(&mut world);
        let first = world.get::<WorldBounds>(moving).copied().unwrap();
        assert_eq!(first.0.max, Vec3::ONE);

        world.get_mut::<Transform>(moving).unwrap().translation = Vec3::new(3.0, 0.0, 0.0);
        world.clear_trackers();
        schedule.run(&mut world);
        // The moved entity's box followed it; the still one's box was not touched.
        assert_eq!(
            world.get::<WorldBounds>(moving).unwrap().0.center(),
            Vec3::new(3.0, 0.0, 0.0)
        );
        let mut changed = world.query_filtered::<Entity, Changed<WorldBounds>>();
        let changed: Vec<Entity> = changed.iter(&world).collect();
        assert_eq!(changed, vec![moving], "{still} must keep its cached bounds");
    }
}
