//! The transparent phase's sort: back to front by view depth, stable, radix-sorted, and
//! skipped entirely when nothing that decides the order changed.
//!
//! Sort key convention (written down because every engine that gets it wrong flickers):
//! the key of an entity is its **view depth** `d = (c − eye) · forward`, where `c` is the
//! centre of its world-space bounding box (never the mesh origin). Larger `d` is farther,
//! so back to front is *descending* `d`. Equal `d` is broken by ascending entity index,
//! so equal-depth entities keep one order from frame to frame.

use bevy_ecs::entity::Entity;

/// One transparent entity and its sort key.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TransparentItem {
    /// View depth of the bounding-box centre (larger is farther).
    pub depth: f32,
    /// The entity, whose index breaks ties.
    pub entity: Entity,
    /// The caller's payload, carried along (the renderer's instance slot).
    pub slot: u32,
}

/// Sorts back to front: descending depth, ties in input order.
///
/// An LSD radix sort on the `f32` key `−depth` alone (radsort orders floats totally;
/// `+ 0.0` folds −0 into +0 so both zeros tie). It is stable, so when `items` arrive in
/// ascending entity order — as the renderer keeps them, see [`by_entity`] — equal
/// depths come out in entity order: the documented tie-break at the cost of a 32-bit
/// key instead of a 64-bit one.
pub fn sort_back_to_front(items: &mut [TransparentItem]) {
    radsort::sort_by_key(items, |item| -item.depth + 0.0);
}

/// Puts `items` in ascending entity order: the lecture's "fudge" order (submission,
/// i.e. spawn, order) and the input order [`sort_back_to_front`] expects. The renderer
/// calls it only when the set of transparent entities changed.
pub fn by_entity(items: &mut [TransparentItem]) {
    radsort::sort_by_key(items, |item| item.entity.index_u32());
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entity(index: u32) -> Entity {
        Entity::from_raw_u32(index).expect("valid index")
    }

    #[test]
    fn back_to_front_with_stable_ties() {
        let mut items = vec![
            TransparentItem {
                depth: 1.0,
                entity: entity(5),
                slot: 0,
            },
            TransparentItem {
                depth: 3.0,
                entity: entity(1),
                slot: 0,
            },
            TransparentItem {
                depth: 1.0,
                entity: entity(2),
                slot: 0,
            },
            TransparentItem {
                depth: -2.0,
                entity: entity(9),
                slot: 0,
            },
            TransparentItem {
                depth: 0.0,
                entity: entity(4),
                slot: 0,
            },
            TransparentItem {
                depth: -0.0,
                entity: entity(3),
                slot: 0,
            },
        ];
        by_entity(&mut items);
        sort_back_to_front(&mut items);
        let order: Vec<u32> = items.iter().map(|i| i.entity.index_u32()).collect();
        assert_eq!(order, [1, 2, 5, 3, 4, 9]);
    }

    #[test]
    fn matches_a_comparison_sort_on_random_keys() {
        // A small LCG: deterministic pseudo-random depths with many exact ties.
        let mut state = 12345u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 33) as u32
        };
        let mut items: Vec<TransparentItem> = (0..2000)
            .map(|i| TransparentItem {
                depth: (next() % 64) as f32 * 0.25 - 8.0,
                entity: entity(i),
                slot: i,
            })
            .collect();
        // Shuffle so that ties are not already in entity order.
        for i in (1..items.len()).rev() {
            let j = next() as usize % (i + 1);
            items.swap(i, j);
        }
        let mut expected = items.clone();
        expected.sort_by(|a, b| {
            b.depth
                .total_cmp(&a.depth)
                .then(a.entity.index_u32().cmp(&b.entity.index_u32()))
        });
        by_entity(&mut items);
        sort_back_to_front(&mut items);
        assert_eq!(items, expected);
    }
}
