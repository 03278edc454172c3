//! The broad phase: a bounding-volume hierarchy over world boxes, built top-down by
//! median splits on the widest axis of the boxes' centres (leaves of at most
//! [`LEAF`] boxes), traversed with the slab test.

use crate::{Aabb, Ray};
use bevy_ecs::entity::Entity;
use glam::Vec3;

/// Most boxes in a leaf.
const LEAF: usize = 4;

/// A node: a leaf holds `items[start..start + count]`; an inner node (`count == 0`)
/// has its two children at `start` and `start + 1`.
#[derive(Clone, Copy, Debug)]
struct Node {
    bounds: Aabb,
    start: u32,
    count: u32,
}

/// The hierarchy over `(entity, world box)` pairs.
#[derive(Clone, Debug, Default)]
pub(crate) struct BoundsTree {
    nodes: Vec<Node>,
    items: Vec<(Entity, Aabb)>,
}

fn union(items: &[(Entity, Aabb)]) -> Aabb {
    items.iter().fold(
        Aabb {
            min: Vec3::INFINITY,
            max: Vec3::NEG_INFINITY,
        },
        |a, (_, b)| Aabb {
            min: a.min.min(b.min),
            max: a.max.max(b.max),
        },
    )
}

impl BoundsTree {
    /// Builds the hierarchy: `O(n log n)`.
    pub(crate) fn build(mut items: Vec<(Entity, Aabb)>) -> BoundsTree {
        // Boxes with NaN corners could never be entered; leave them out.
        items.retain(|(_, b)| !(b.min.is_nan() || b.max.is_nan()));
        let mut nodes = Vec::with_capacity(2 * items.len() / LEAF + 1);
        if items.is_empty() {
            return BoundsTree { nodes, items };
        }
        nodes.push(Node {
            bounds: union(&items),
            start: 0,
            count: items.len() as u32,
        });
        let mut stack = vec![0usize];
        while let Some(i) = stack.pop() {
            let Node { start, count, .. } = nodes[i];
            if count as usize <= LEAF {
                continue;
            }
            let slice = &mut items[start as usize..(start + count) as usize];
            let centres = slice
                .iter()
                .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), (_, b)| {
                    (lo.min(b.center()), hi.max(b.center()))
                });
            let extent = centres.1 - centres.0;
            let axis = if extent.x >= extent.y && extent.x >= extent.z {
                0
            } else if extent.y >= extent.z {
                1
            } else {
                2
            };
            let mid = slice.len() / 2;
            slice.select_nth_unstable_by(mid, |a, b| {
                a.1.center()[axis].total_cmp(&b.1.center()[axis])
            });
            let left = nodes.len();
            let (low, high) = slice.split_at(mid);
            let (low_bounds, high_bounds) = (union(low), union(high));
            nodes.push(Node {
                bounds: low_bounds,
                start,
                count: mid as u32,
            });
            nodes.push(Node {
                bounds: high_bounds,
                start: start + mid as u32,
                count: count - mid as u32,
            });
            nodes[i].start = left as u32;
            nodes[i].count = 0;
            stack.extend([left, left + 1]);
        }
        BoundsTree { nodes, items }
    }

    /// Boxes held.
    pub(crate) fn len(&self) -> usize {
        self.items.len()
    }

    /// The entity of each item, by item index (the order [`BoundsTree::cast`]'s `skip`
    /// sees).
    pub(crate) fn entities(&self) -> impl Iterator<Item = Entity> + '_ {
        self.items.iter().map(|(e, _)| *e)
    }

    /// Every box `ray` enters within `max_distance`, as `(entity, entry distance)`, in
    /// no particular order; items for which `skip(item index)` holds are left out.
    pub(crate) fn cast(
        &self,
        ray: &Ray,
        max_distance: f32,
        skip: impl Fn(usize) -> bool,
        out: &mut Vec<(Entity, f32)>,
    ) {
        if self.nodes.is_empty() {
            return;
        }
        let inverse = ray.direction.recip();
        let mut stack = vec![0usize];
        while let Some(i) = stack.pop() {
            let node = &self.nodes[i];
            match node.bounds.slab(ray.origin, inverse) {
                Some(t) if t <= max_distance => {}
                _ => continue,
            }
            if node.count == 0 {
                stack.extend([node.start as usize, node.start as usize + 1]);
                continue;
            }
            let start = node.start as usize;
            let leaf = &self.items[start..start + node.count as usize];
            for (k, (entity, bounds)) in leaf.iter().enumerate() {
                if let Some(t) = bounds.slab(ray.origin, inverse)
                    && t <= max_distance
                    && !skip(start + k)
                {
                    out.push((*entity, t));
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tree_finds_exactly_the_boxes_a_brute_force_scan_finds() {
        // A 20 × 20 × 5 lattice of unit boxes (2000), rays in many directions.
        let mut world = bevy_ecs::world::World::new();
        let mut items = Vec::new();
        for x in 0..20 {
            for y in 0..20 {
                for z in 0..5 {
                    let min = Vec3::new(x as f32, y as f32, z as f32) * 1.5;
                    items.push((
                        world.spawn_empty().id(),
                        Aabb {
                            min,
                            max: min + 1.0,
                        },
                    ));
                }
            }
        }
        let tree = BoundsTree::build(items.clone());
        assert_eq!(tree.len(), 2000);
        let mut seed = 7u32;
        let mut next = || {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (seed >> 8) as f32 / (1 << 24) as f32
        };
        for _ in 0..200 {
            let origin = Vec3::new(
                next() * 40.0 - 5.0,
                next() * 40.0 - 5.0,
                next() * 20.0 - 5.0,
            );
            let toward = Vec3::new(next(), next(), next()) * 30.0;
            let ray = Ray::new(origin, toward - origin).unwrap();
            let mut found = Vec::new();
            tree.cast(&ray, 25.0, |_| false, &mut found);
            found.sort_by_key(|(e, _)| *e);
            let mut want: Vec<(Entity, f32)> = items
                .iter()
                .filter_map(|(e, b)| b.ray_distance(&ray).filter(|t| *t <= 25.0).map(|t| (*e, t)))
                .collect();
            want.sort_by_key(|(e, _)| *e);
            assert_eq!(found, want);
        }
    }
}
