//! [`Visibility`]: whether an entity — and, through the hierarchy, its descendants — is
//! drawn. Hidden entities are not drawn, sorted or uploaded by either renderer.

use crate::MAX_DEPTH;
use bevy_ecs::hierarchy::{ChildOf, Children};
use bevy_ecs::prelude::*;

/// Whether an entity is drawn, as Bevy's: `Inherited` (the default, also for an entity
/// without the component) takes the parent's visibility (visible at a root); `Hidden`
/// hides the entity and every descendant that inherits; `Visible` shows the entity
/// whatever its ancestors say.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Visibility {
    /// The parent's visibility; visible without a parent.
    #[default]
    Inherited,
    /// Shown, whatever the ancestors are.
    Visible,
    /// Not drawn; descendants that inherit are not drawn either.
    Hidden,
}

/// The visibility an entity ends up with (kept by [`propagate_visibility`]; every
/// entity with a `Transform` has one). Renderers draw only entities whose value is
/// `true`.
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq)]
pub struct InheritedVisibility(pub bool);

impl Default for InheritedVisibility {
    fn default() -> Self {
        Self(true)
    }
}

/// `own` applied to a parent whose visibility is `parent`.
pub fn resolve_visibility(own: Option<Visibility>, parent: bool) -> bool {
    match own.unwrap_or_default() {
        Visibility::Inherited => parent,
        Visibility::Visible => true,
        Visibility::Hidden => false,
    }
}

/// Brings every [`InheritedVisibility`] up to date, visiting only the subtrees under an
/// entity whose `Visibility` or parent changed (or was removed) since the system last
/// ran, as `propagate_transforms` does for placements.
#[allow(clippy::type_complexity)]
pub fn propagate_visibility(
    // A new entity counts as changed (its `Transform` brought its `InheritedVisibility`).
    changed: Query<
        Entity,
        Or<(
            Changed<Visibility>,
            Changed<ChildOf>,
            Added<crate::Transform>,
        )>,
    >,
    mut orphaned: RemovedComponents<ChildOf>,
    mut cleared: RemovedComponents<Visibility>,
    parents: Query<&ChildOf>,
    children: Query<&Children>,
    own: Query<&Visibility>,
    mut inherited: Query<&mut InheritedVisibility>,
) {
    let dirty: Vec<Entity> = changed
        .iter()
        .chain(orphaned.read())
        .chain(cleared.read())
        .collect();
    for entity in crate::hierarchy::subtree_roots(dirty, &parents) {
        // The parent's visibility from the chain itself: a parent without a
        // `Transform` has no `InheritedVisibility` to read.
        let parent = match parents.get(entity) {
            Ok(ChildOf(parent)) => chain_visible(*parent, &parents, &own),
            Err(_) => true,
        };
        let mut stack = vec![(entity, parent, 0usize)];
        while let Some((entity, parent, depth)) = stack.pop() {
            let visible = resolve_visibility(own.get(entity).ok().copied(), parent);
            if let Ok(mut v) = inherited.get_mut(entity) {
                v.set_if_neq(InheritedVisibility(visible));
            }
            if depth < MAX_DEPTH
                && let Ok(kids) = children.get(entity)
            {
                stack.extend(kids.iter().map(|child| (child, visible, depth + 1)));
            }
        }
    }
}

/// Whether `entity` is drawn: the nearest of itself and its ancestors whose
/// [`Visibility`] is not `Inherited` decides (visible when there is none) — the fold of
/// [`resolve_visibility`] down the chain, read from the components, not from
/// [`InheritedVisibility`].
fn chain_visible(entity: Entity, parents: &Query<&ChildOf>, own: &Query<&Visibility>) -> bool {
    let mut at = entity;
    for _ in 0..=MAX_DEPTH {
        match own.get(at) {
            Ok(Visibility::Visible) => return true,
            Ok(Visibility::Hidden) => return false,
            _ => {}
        }
        match parents.get(at) {
            Ok(ChildOf(parent)) => at = *parent,
            Err(_) => return true,
        }
    }
    true
}

/// Whether `entity` is drawn, from its own and its ancestors' [`Visibility`] (the
/// nearest one that is not `Inherited` decides; visible when there is none), walking up
/// the `ChildOf` chain rather than reading [`InheritedVisibility`]: the rule the
/// reference renderer applies.
pub fn is_visible(world: &World, entity: Entity) -> bool {
    let mut at = entity;
    for _ in 0..=MAX_DEPTH {
        match world.get::<Visibility>(at) {
            Some(Visibility::Visible) => return true,
            Some(Visibility::Hidden) => return false,
            _ => {}
        }
        match world.get::<ChildOf>(at) {
            Some(ChildOf(parent)) => at = *parent,
            None => return true,
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Transform;

    #[test]
    fn hidden_hides_what_inherits_visible_overrides_and_changes_propagate() {
        let mut world = World::new();
        let root = world.spawn((Transform::IDENTITY, Visibility::Hidden)).id();
        let child = world.spawn((Transform::IDENTITY, ChildOf(root))).id();
        let shown = world
            .spawn((Transform::IDENTITY, ChildOf(root), Visibility::Visible))
            .id();
        let grandchild = world.spawn((Transform::IDENTITY, ChildOf(shown))).id();
        let mut schedule = Schedule::default();
        schedule.add_systems(propagate_visibility);
        schedule.run(&mut world);
        let get = |w: &World, e| w.get::<InheritedVisibility>(e).unwrap().0;
        assert_eq!(
            [root, child, shown, grandchild].map(|e| get(&world, e)),
            [false, false, true, true]
        );
        for e in [root, child, shown, grandchild] {
            assert_eq!(is_visible(&world, e), get(&world, e));
        }
        // Showing the root shows the inheriting child; hiding `shown` hides its child.
        world.entity_mut(root).insert(Visibility::Inherited);
        world.entity_mut(shown).insert(Visibility::Hidden);
        schedule.run(&mut world);
        assert_eq!(
            [root, child, shown, grandchild].map(|e| get(&world, e)),
            [true, true, false, false]
        );
        // A Hidden parent without a Transform (so without InheritedVisibility) still
        // hides a child spawned under it.
        let group = world.spawn(Visibility::Hidden).id();
        let under = world.spawn((Transform::IDENTITY, ChildOf(group))).id();
        schedule.run(&mut world);
        assert!(!get(&world, under) && !is_visible(&world, under));
        // Removing the component means Inherited.
        world.entity_mut(shown).remove::<Visibility>();
        schedule.run(&mut world);
        assert!(get(&world, grandchild));
        for e in [root, child, shown, grandchild] {
            assert_eq!(is_visible(&world, e), get(&world, e));
        }
    }
}
