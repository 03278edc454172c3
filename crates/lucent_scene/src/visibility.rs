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
    let mut dirty: Vec<Entity> = changed.iter().collect();
    dirty.extend(orphaned.read().chain(cleared.read()));
    if dirty.is_empty() {
        return;
    }
    dirty.sort_unstable();
    dirty.dedup();
    let is_dirty = |e: Entity| dirty.binary_search(&e).is_ok();
    for &entity in &dirty {
        // A dirty ancestor's walk covers this entity (the depth bound stops a cycle).
        let mut ancestor = entity;
        let mut depth = 0;
        let mut covered = false;
        while let Ok(ChildOf(parent)) = parents.get(ancestor) {
            ancestor = *parent;
            depth += 1;
            if is_dirty(ancestor) || depth > MAX_DEPTH {
                covered = true;
                break;
            }
        }
        if covered {
            continue;
        }
        let parent = parents
            .get(entity)
            .ok()
            .and_then(|ChildOf(p)| inherited.get(*p).ok().map(|v| v.0))
            .unwrap_or(true);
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

/// Whether `entity` is drawn, from its own and its ancestors' [`Visibility`] (walking
/// up the `ChildOf` chain, not reading [`InheritedVisibility`]): the rule the reference
/// renderer applies.
pub fn is_visible(world: &World, entity: Entity) -> bool {
    let mut chain = vec![world.get::<Visibility>(entity).copied()];
    let mut at = entity;
    while let Some(ChildOf(parent)) = world.get::<ChildOf>(at) {
        at = *parent;
        chain.push(world.get::<Visibility>(at).copied());
        if chain.len() > MAX_DEPTH {
            break;
        }
    }
    chain
        .into_iter()
        .rev()
        .fold(true, |parent, own| resolve_visibility(own, parent))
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
        // Removing the component means Inherited.
        world.entity_mut(shown).remove::<Visibility>();
        schedule.run(&mut world);
        assert!(get(&world, grandchild));
        for e in [root, child, shown, grandchild] {
            assert_eq!(is_visible(&world, e), get(&world, e));
        }
    }
}
