//! Ray casts against what the renderers draw: a broad phase over [`WorldBounds`] (a
//! bounding-volume hierarchy, `tree.rs`) and a narrow phase against the triangles of
//! the meshes whose boxes the ray enters, posed skinned and morphed meshes included.
//!
//! In a system, take the [`RayCast`] parameter: it keeps its hierarchy between runs.
//! Once per run it looks for `WorldBounds` added or changed since the last: those
//! entities are tested one by one beside the tree (their old tree entries are skipped)
//! until they are more than an eighth of the tree (at least 64), when it is rebuilt;
//! despawned entities are skipped until then. So a few moving entities cost a few box
//! tests per ray, not a rebuild per frame. Outside systems, [`ray_cast`] builds one for a single query. Both
//! read `WorldBounds`, which the `lucent` App keeps current after `Update` and
//! `PostUpdate` (and renderers during a frame); in a bare `World` run
//! [`crate::pose_world`] first.
//!
//! What counts as a hit, as the renderers draw (SPEC §6):
//! - every triangle of a visible entity's mesh — front faces, and back faces too when
//!   the material is two-sided (single-sided back faces are culled, as drawn); the
//!   front face is the counter-clockwise one **in world space** (so a mirroring
//!   transform flips it, as on screen);
//! - hidden entities ([`crate::Visibility`]) are skipped unless asked for;
//! - alpha is not consulted: blended, masked and textured surfaces are hit where their
//!   triangles are.

mod tree;

use crate::deform::deform_points;
use crate::{GlobalTransform, InheritedVisibility, Material, MeshHandle, Meshes, Ray, WorldBounds};
use bevy_ecs::change_detection::Tick;
use bevy_ecs::prelude::*;
use bevy_ecs::system::{SystemChangeTick, SystemParam, SystemState};
use glam::{Mat3, Vec3};
use tree::BoundsTree;

/// Where a ray meets an entity's mesh: its nearest triangle along the ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayHit {
    /// The entity drawing the mesh.
    pub entity: Entity,
    /// Distance along the ray (world units: the ray's direction is unit length).
    pub distance: f32,
    /// The world-space point hit, `ray.at(distance)`.
    pub point: Vec3,
    /// The triangle's unit geometric normal in world space, on its front side (the
    /// side its counter-clockwise winding faces in world space).
    pub normal: Vec3,
    /// The triangle's index in the mesh (`indices[3·triangle..]`).
    pub triangle: u32,
}

/// What a cast considers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayCastSettings {
    /// Hits farther than this are ignored (default: unlimited).
    pub max_distance: f32,
    /// Whether hidden entities are hit too (default: no, as they are not drawn).
    pub include_hidden: bool,
}

impl Default for RayCastSettings {
    fn default() -> Self {
        Self {
            max_distance: f32::INFINITY,
            include_hidden: false,
        }
    }
}

/// A system's hierarchy, what changed since it was built, and when it last looked.
#[derive(Default)]
struct Index {
    tree: BoundsTree,
    /// Tree item of each entity in the tree.
    items: bevy_ecs::entity::EntityHashMap<usize>,
    /// Tree items whose box changed since the build (tested from `loose` instead).
    stale: Vec<bool>,
    /// Entities whose box was added or changed since the build, with that box.
    loose: Vec<(Entity, crate::Aabb)>,
    /// Where each entity sits in `loose`.
    loose_of: bevy_ecs::entity::EntityHashMap<usize>,
    checked: Option<Tick>,
}

impl Index {
    fn rebuild(&mut self, items: Vec<(Entity, crate::Aabb)>) {
        self.tree = BoundsTree::build(items);
        self.items = self
            .tree
            .entities()
            .enumerate()
            .map(|(i, e)| (e, i))
            .collect();
        self.stale = vec![false; self.tree.len()];
        self.loose.clear();
        self.loose_of.clear();
    }

    /// Notes that `entity`'s box is now `bounds`.
    fn changed(&mut self, entity: Entity, bounds: crate::Aabb) {
        if let Some(&item) = self.items.get(&entity) {
            self.stale[item] = true;
        }
        match self.loose_of.get(&entity) {
            Some(&at) => self.loose[at].1 = bounds,
            None => {
                self.loose_of.insert(entity, self.loose.len());
                self.loose.push((entity, bounds));
            }
        }
    }
}

/// What the narrow phase reads of an entity.
type Target<'a> = (
    &'a MeshHandle,
    &'a GlobalTransform,
    crate::bounds::Deformers,
    Option<&'a Material>,
    Option<&'a InheritedVisibility>,
);

/// The ray-cast system parameter: the hierarchy it keeps between runs of its system,
/// the boxes that moved since, and the narrow phase against posed triangles (see
/// [`ray_cast`] for a one-off query outside systems).
///
/// ```
/// use bevy_ecs::prelude::*;
/// use lucent_scene::{Ray, RayCast, RayCastSettings};
/// fn pick(mut rays: RayCast) {
///     let ray = Ray::new(glam::Vec3::new(0.0, 0.0, 5.0), glam::Vec3::NEG_Z).unwrap();
///     if let Some(hit) = rays.nearest(&ray, &RayCastSettings::default()) {
///         println!("{:?} at {}", hit.entity, hit.point);
///     }
/// }
/// # let mut schedule = Schedule::default();
/// # schedule.add_systems(pick);
/// # schedule.run(&mut World::new());
/// ```
#[derive(SystemParam)]
pub struct RayCast<'w, 's> {
    index: Local<'s, Index>,
    ticks: SystemChangeTick,
    bounds: Query<'w, 's, (Entity, Ref<'static, WorldBounds>)>,
    targets: Query<'w, 's, Target<'static>>,
    meshes: Option<Res<'w, Meshes>>,
}

impl RayCast<'_, '_> {
    /// Brings the index up to date with the boxes added or changed since it last looked
    /// (at most once per system run; see the module docs).
    fn refresh(&mut self) {
        let now = self.ticks.this_run();
        if self.index.checked == Some(now) {
            return;
        }
        let Some(last) = self.index.checked.replace(now) else {
            let items = self.bounds.iter().map(|(e, b)| (e, b.0)).collect();
            self.index.rebuild(items);
            return;
        };
        for (entity, bounds) in &self.bounds {
            if bounds.last_changed().is_newer_than(last, now) {
                self.index.changed(entity, bounds.0);
            }
        }
        if self.index.loose.len() > 64.max(self.index.tree.len() / 8) {
            let items = self.bounds.iter().map(|(e, b)| (e, b.0)).collect();
            self.index.rebuild(items);
        }
    }

    /// The broad phase alone: every entity whose world box `ray` enters within
    /// `settings.max_distance`, with the entry distance (0 from inside), nearest first
    /// (ties by entity). Hidden entities are left out unless `settings` says otherwise.
    pub fn cast_bounds(&mut self, ray: &Ray, settings: &RayCastSettings) -> Vec<(Entity, f32)> {
        self.refresh();
        let mut found = Vec::new();
        let stale = &self.index.stale;
        self.index
            .tree
            .cast(ray, settings.max_distance, |item| stale[item], &mut found);
        for (entity, bounds) in &self.index.loose {
            if let Some(t) = bounds.ray_distance(ray)
                && t <= settings.max_distance
            {
                found.push((*entity, t));
            }
        }
        // Despawned entities (and those that lost their box) stay in the index until
        // the next rebuild: leave them out here.
        found.retain(|(e, _)| {
            self.bounds.contains(*e) && (settings.include_hidden || self.visible(*e))
        });
        found.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        found
    }

    /// Every entity whose mesh `ray` meets, each at its nearest triangle, nearest first
    /// (ties by entity).
    pub fn cast(&mut self, ray: &Ray, settings: &RayCastSettings) -> Vec<RayHit> {
        let mut hits: Vec<RayHit> = self
            .cast_bounds(ray, settings)
            .into_iter()
            .filter_map(|(entity, _)| self.hit(entity, ray, settings))
            .collect();
        hits.sort_by(|a, b| {
            a.distance
                .total_cmp(&b.distance)
                .then(a.entity.cmp(&b.entity))
        });
        hits
    }

    /// The nearest hit, testing triangles only of boxes entered before it.
    pub fn nearest(&mut self, ray: &Ray, settings: &RayCastSettings) -> Option<RayHit> {
        let mut best: Option<RayHit> = None;
        for (entity, enter) in self.cast_bounds(ray, settings) {
            if best.is_some_and(|b| enter > b.distance) {
                break;
            }
            if let Some(hit) = self.hit(entity, ray, settings)
                && best.is_none_or(|b| (hit.distance, hit.entity) < (b.distance, b.entity))
            {
                best = Some(hit);
            }
        }
        best
    }

    fn visible(&self, entity: Entity) -> bool {
        self.targets
            .get(entity)
            .is_ok_and(|t| t.4.is_none_or(|v| v.0))
    }

    /// The nearest triangle of `entity`'s mesh on `ray`.
    fn hit(&self, entity: Entity, ray: &Ray, settings: &RayCastSettings) -> Option<RayHit> {
        let (handle, global, deformers, material, _) = self.targets.get(entity).ok()?;
        // A pose counts only with its skin, as for the bounds and the renderers.
        let (pose, weights) = crate::bounds::deformation(deformers);
        let mesh = self.meshes.as_ref()?.get(*handle)?;
        let two_sided = material.is_some_and(|m| m.two_sided);
        let morphs = weights.map_or(&[][..], |w| &w.0[..]);
        let skinned = pose
            .filter(|p| p.problem.is_none() && mesh.skin().is_some())
            .map(|p| &p.matrices[..]);
        let (triangle, t, normal) =
            if mesh.is_deformable() && (skinned.is_some() || !morphs.is_empty()) {
                // Posed as drawn: the vertices in world space.
                let points = deform_points(mesh, skinned, morphs, &global.0);
                let (triangle, t, n) = nearest_triangle(
                    &points,
                    mesh.indices(),
                    ray.origin,
                    ray.direction,
                    1.0,
                    two_sided,
                )?;
                (triangle, t, n)
            } else {
                // The ray in the mesh's own space: `t` is unchanged by the affine map.
                let inverse = global.0.inverse();
                let origin = inverse.transform_point3(ray.origin);
                let direction = inverse.transform_vector3(ray.direction);
                let sign = Mat3::from_mat4(global.0).determinant().signum();
                let (triangle, t, n) = nearest_triangle(
                    mesh.positions(),
                    mesh.indices(),
                    origin,
                    direction,
                    sign,
                    two_sided,
                )?;
                // The winding normal in world space: det(M) · M⁻ᵀ · n.
                (triangle, t, sign * global.normal_matrix() * n)
            };
        // (A NaN distance is no hit either.)
        if t.is_nan() || t > settings.max_distance {
            return None;
        }
        Some(RayHit {
            entity,
            distance: t,
            point: ray.at(t),
            normal: normal.try_normalize()?,
            triangle,
        })
    }
}

/// The nearest triangle of `indices` over `points` that the ray `origin + t·direction`
/// (`t ≥ 0`) meets, as `(triangle, t, e₁ × e₂)` (Möller–Trumbore). `sign` is the sign
/// of the determinant mapping these points to world space: a triangle is front-facing
/// where `sign · det > 0` (its world winding faces the ray); back faces count only when
/// `two_sided`.
fn nearest_triangle(
    points: &[Vec3],
    indices: &[u32],
    origin: Vec3,
    direction: Vec3,
    sign: f32,
    two_sided: bool,
) -> Option<(u32, f32, Vec3)> {
    let mut best: Option<(u32, f32, Vec3)> = None;
    for (k, tri) in indices.chunks_exact(3).enumerate() {
        let [a, b, c] = [tri[0], tri[1], tri[2]].map(|i| points[i as usize]);
        let (e1, e2) = (b - a, c - a);
        let p = direction.cross(e2);
        let det = e1.dot(p);
        // det = −direction · (e₁ × e₂): positive where the ray meets the front face.
        if det == 0.0 || !det.is_finite() || (!two_sided && sign * det < 0.0) {
            continue;
        }
        let inverse = 1.0 / det;
        let s = origin - a;
        let u = s.dot(p) * inverse;
        if !(0.0..=1.0).contains(&u) {
            continue;
        }
        let q = s.cross(e1);
        let v = direction.dot(q) * inverse;
        if v < 0.0 || u + v > 1.0 {
            continue;
        }
        let t = e2.dot(q) * inverse;
        if t >= 0.0 && best.is_none_or(|(_, bt, _)| t < bt) {
            best = Some((k as u32, t, e1.cross(e2)));
        }
    }
    best
}

/// Every hit of `ray` in `world`, nearest first, as [`RayCast::cast`]: builds the
/// hierarchy for this one query (`O(n log n)`); systems should take [`RayCast`],
/// which keeps it.
pub fn ray_cast(world: &mut World, ray: &Ray, settings: &RayCastSettings) -> Vec<RayHit> {
    let mut state = SystemState::<RayCast>::new(world);
    // Every parameter is valid in any world (the mesh store is optional).
    let hits = state
        .get_mut(world)
        .map(|mut rays| rays.cast(ray, settings))
        .unwrap_or_default();
    state.apply(world);
    hits
}

#[cfg(test)]
mod tests;
