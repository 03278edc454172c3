//! Parent–child placement: [`GlobalTransform`] and the system that propagates it.
//!
//! The hierarchy is bevy_ecs's own relationship: a child carries [`ChildOf`]`(parent)`,
//! the parent gets [`Children`] from bevy's hooks. [`Transform`] is local to the parent
//! (SPEC §6: `world = world(parent) · T · R · S`); [`propagate_transforms`] writes the
//! composed matrix into [`GlobalTransform`], which every renderer, bound and sort key
//! reads.

use crate::Transform;
use bevy_ecs::hierarchy::{ChildOf, Children};
use bevy_ecs::prelude::*;
use glam::{Mat3, Mat4, Vec3};

/// The composed world matrix of an entity: its parent's `GlobalTransform` times its own
/// [`Transform`] (or the `Transform` alone for a root). Inserted with every `Transform`
/// (a required component) and kept current by [`propagate_transforms`]; do not write it
/// yourself.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct GlobalTransform(pub Mat4);

impl Default for GlobalTransform {
    fn default() -> Self {
        Self(Mat4::IDENTITY)
    }
}

impl GlobalTransform {
    /// The world matrix.
    pub fn matrix(&self) -> Mat4 {
        self.0
    }

    /// The world-space position of the entity's origin.
    pub fn translation(&self) -> Vec3 {
        self.0.w_axis.truncate()
    }

    /// Inverse transpose of the upper 3×3 (SPEC §3); not normalised.
    pub fn normal_matrix(&self) -> Mat3 {
        Mat3::from_mat4(self.0).inverse().transpose()
    }

    /// Checks the composed matrix is usable: finite, with a finite normal matrix (a
    /// chain of small scales can underflow even when every local scale is valid).
    pub fn validate(&self) -> Result<(), String> {
        if !self.0.is_finite() {
            return Err("the composed world transform is not finite".into());
        }
        let linear = Mat3::from_mat4(self.0);
        if linear.determinant().abs() <= f32::MIN_POSITIVE || !self.normal_matrix().is_finite() {
            return Err("the composed world transform is singular".into());
        }
        Ok(())
    }
}

/// The rule the transforms of every placed entity follow — a mesh's, a light's, a
/// camera's: its own [`Transform`], when it has one, passes `validate`, and so does the
/// composed [`GlobalTransform`]. Both renderers apply it where the entity enters a frame.
pub fn check_placement(local: Option<&Transform>, global: &GlobalTransform) -> Result<(), String> {
    local.map_or(Ok(()), Transform::validate)?;
    global.validate()
}

/// Deepest hierarchy followed (levels of `ChildOf` above an entity); deeper chains, or a
/// cycle made through the API, are left unpropagated rather than looping forever (the
/// reference renderer reports them as an error). glTF import allows a quarter of it,
/// leaving room for the levels scene files and spawning add above a model.
pub const MAX_DEPTH: usize = 4096;

/// The world matrix of the nearest ancestor of `entity` (not `entity` itself) that has
/// a [`Transform`], from its [`GlobalTransform`]: entities without a `Transform` pass
/// their parent's placement through. Identity for a root.
fn parent_matrix(
    entity: Entity,
    parents: &Query<&ChildOf>,
    locals: &Query<&Transform>,
    globals: &Query<&mut GlobalTransform>,
) -> Mat4 {
    let mut current = entity;
    for _ in 0..MAX_DEPTH {
        let Ok(ChildOf(parent)) = parents.get(current) else {
            return Mat4::IDENTITY;
        };
        current = *parent;
        if locals.contains(current) {
            return globals.get(current).map_or(Mat4::IDENTITY, |g| g.0);
        }
    }
    Mat4::IDENTITY
}

/// The world matrix of `entity` composed from the [`Transform`]s up its `ChildOf`
/// chain (entities without one count as identity), without reading any
/// [`GlobalTransform`] — for code that places things before propagation has run.
/// `None` for a chain deeper than [`MAX_DEPTH`] (a cycle).
pub fn compose_world_matrix(world: &World, entity: Entity) -> Option<Mat4> {
    let mut matrix = world
        .get::<Transform>(entity)
        .map_or(Mat4::IDENTITY, |t| t.matrix());
    let mut current = entity;
    for _ in 0..MAX_DEPTH {
        let Some(ChildOf(parent)) = world.get::<ChildOf>(current) else {
            return Some(matrix);
        };
        current = *parent;
        if let Some(local) = world.get::<Transform>(current) {
            matrix = local.matrix() * matrix;
        }
    }
    None
}

/// Present when the world's owner (the `lucent` App) keeps the scene's bookkeeping —
/// poses, `GlobalTransform`, visibility, skins, `WorldBounds` — current itself before
/// each frame, so a renderer skips its own copies of those systems.
#[derive(bevy_ecs::resource::Resource, Clone, Copy, Debug, Default)]
pub struct SceneKeptCurrent;

/// Brings every [`GlobalTransform`] up to date, visiting only the subtrees under an
/// entity whose `Transform` or parent changed (or that lost its parent) since the
/// system last ran. Unchanged subtrees are not touched, so their change ticks stay put.
#[allow(clippy::type_complexity)]
pub fn propagate_transforms(
    // A new entity counts as changed (its `Transform` was just added, and with it the
    // required `GlobalTransform`).
    changed: Query<Entity, Or<(Changed<Transform>, Changed<ChildOf>)>>,
    mut orphaned: RemovedComponents<ChildOf>,
    mut unplaced: RemovedComponents<Transform>,
    parents: Query<&ChildOf>,
    children: Query<&Children>,
    locals: Query<&Transform>,
    mut globals: Query<&mut GlobalTransform>,
) {
    // An entity that lost its parent or its own `Transform` (with or without one left)
    // moves its whole subtree; `update_subtree` passes placement through entities
    // without a `Transform`.
    let dirty: Vec<Entity> = changed
        .iter()
        .chain(orphaned.read())
        .chain(unplaced.read())
        .collect();
    for entity in subtree_roots(dirty, &parents) {
        let parent = parent_matrix(entity, &parents, &locals, &globals);
        update_subtree(entity, parent, &children, &locals, &mut globals);
    }
}

/// The entities of `dirty` that no other dirty entity has as an ancestor: walking the
/// subtree of each visits every dirty entity once. An entity more than [`MAX_DEPTH`]
/// levels deep (or on a `ChildOf` cycle) is left out. Shared by the propagation
/// systems (transforms, visibility).
pub(crate) fn subtree_roots(mut dirty: Vec<Entity>, parents: &Query<&ChildOf>) -> Vec<Entity> {
    dirty.sort_unstable();
    dirty.dedup();
    let is_dirty = |e: Entity| dirty.binary_search(&e).is_ok();
    dirty
        .iter()
        .copied()
        .filter(|&entity| {
            // A dirty ancestor's subtree covers this entity; the walk also finds cycles.
            let mut ancestor = entity;
            let mut depth = 0;
            while let Ok(ChildOf(parent)) = parents.get(ancestor) {
                ancestor = *parent;
                depth += 1;
                if is_dirty(ancestor) || depth > MAX_DEPTH {
                    return false;
                }
            }
            true
        })
        .collect()
}

/// Sets the `GlobalTransform` of `entity` and its descendants, depth first with an
/// explicit stack (no recursion limit: a subtree of a tree is finite, and the caller
/// has ruled out cycles through `entity`).
fn update_subtree(
    entity: Entity,
    parent: Mat4,
    children: &Query<&Children>,
    locals: &Query<&Transform>,
    globals: &mut Query<&mut GlobalTransform>,
) {
    let mut stack = vec![(entity, parent)];
    while let Some((entity, parent)) = stack.pop() {
        // An entity without a Transform passes its parent's matrix on unchanged.
        let matrix = match locals.get(entity) {
            Ok(local) => parent * local.matrix(),
            Err(_) => parent,
        };
        if let Ok(mut global) = globals.get_mut(entity) {
            global.set_if_neq(GlobalTransform(matrix));
        }
        if let Ok(kids) = children.get(entity) {
            stack.extend(kids.iter().map(|child| (child, matrix)));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bevy_ecs::schedule::Schedule;
    use glam::Quat;

    fn run(world: &mut World, schedule: &mut Schedule) {
        schedule.run(world);
        world.clear_trackers();
    }

    #[test]
    fn children_compose_with_their_parents_and_only_changed_subtrees_update() {
        let mut world = World::new();
        let mut schedule = Schedule::default();
        schedule.add_systems(propagate_transforms);
        let turn = Quat::from_rotation_z(std::f32::consts::FRAC_PI_2);
        let root = world
            .spawn(Transform::from_translation(Vec3::X).with_rotation(turn))
            .id();
        let child = world
            .spawn((Transform::from_translation(Vec3::X), ChildOf(root)))
            .id();
        let grandchild = world
            .spawn((
                Transform::from_translation(Vec3::Y).with_scale(Vec3::splat(2.0)),
                ChildOf(child),
            ))
            .id();
        let other = world.spawn(Transform::from_translation(Vec3::Z)).id();
        run(&mut world, &mut schedule);
        let at = |world: &World, e: Entity| world.get::<GlobalTransform>(e).unwrap().translation();
        // Root at (1,0,0) turned 90° about Z: its +X is world +Y.
        assert!((at(&world, child) - Vec3::new(1.0, 1.0, 0.0)).length() < 1e-6);
        // The child's +Y is world −X.
        assert!((at(&world, grandchild) - Vec3::new(0.0, 1.0, 0.0)).length() < 1e-6);
        assert_eq!(at(&world, other), Vec3::Z);

        // Moving the child updates it and the grandchild, nothing else.
        world.get_mut::<Transform>(child).unwrap().translation = Vec3::ZERO;
        schedule.run(&mut world);
        let mut changed = world.query_filtered::<Entity, Changed<GlobalTransform>>();
        let mut changed: Vec<Entity> = changed.iter(&world).collect();
        changed.sort();
        let mut expected = vec![child, grandchild];
        expected.sort();
        assert_eq!(changed, expected);
        world.clear_trackers();
        assert!((at(&world, grandchild) - Vec3::new(0.0, 0.0, 0.0)).length() < 1e-6);

        // Detaching makes the child a root.
        world.entity_mut(child).remove::<ChildOf>();
        run(&mut world, &mut schedule);
        assert_eq!(at(&world, child), Vec3::ZERO);
        assert!((at(&world, grandchild) - Vec3::Y).length() < 1e-6);
    }

    #[test]
    fn a_parent_without_a_transform_passes_its_parents_placement_through() {
        let mut world = World::new();
        let mut schedule = Schedule::default();
        schedule.add_systems(propagate_transforms);
        let root = world.spawn(Transform::from_translation(Vec3::X)).id();
        let group = world.spawn(ChildOf(root)).id();
        let leaf = world
            .spawn((Transform::from_translation(Vec3::Y), ChildOf(group)))
            .id();
        run(&mut world, &mut schedule);
        let at = |world: &World| world.get::<GlobalTransform>(leaf).unwrap().translation();
        assert_eq!(at(&world), Vec3::new(1.0, 1.0, 0.0));
        assert_eq!(
            compose_world_matrix(&world, leaf)
                .unwrap()
                .w_axis
                .truncate(),
            Vec3::new(1.0, 1.0, 0.0)
        );
        // Moving only the leaf keeps the root's placement (found past the group).
        world.get_mut::<Transform>(leaf).unwrap().translation = Vec3::Z;
        run(&mut world, &mut schedule);
        assert_eq!(at(&world), Vec3::new(1.0, 0.0, 1.0));
        // Detaching the Transform-less group makes its subtree a root: the leaf alone.
        world.entity_mut(group).remove::<ChildOf>();
        run(&mut world, &mut schedule);
        assert_eq!(at(&world), Vec3::Z);
        // Removing a Transform in the chain passes placement through that entity.
        world.entity_mut(group).insert(ChildOf(root));
        run(&mut world, &mut schedule);
        assert_eq!(at(&world), Vec3::new(1.0, 0.0, 1.0));
        world.entity_mut(root).remove::<Transform>();
        run(&mut world, &mut schedule);
        assert_eq!(at(&world), Vec3::Z);
    }

    #[test]
    fn a_cycle_made_through_the_api_does_not_hang() {
        let mut world = World::new();
        let mut schedule = Schedule::default();
        schedule.add_systems(propagate_transforms);
        let a = world.spawn(Transform::IDENTITY).id();
        let b = world.spawn((Transform::IDENTITY, ChildOf(a))).id();
        world.entity_mut(a).insert(ChildOf(b));
        run(&mut world, &mut schedule);
    }
}
