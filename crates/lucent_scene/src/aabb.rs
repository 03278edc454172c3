//! [`Aabb`]: the axis-aligned box of meshes, world bounds and the sort key, with the
//! overlap and ray queries a game uses for collisions and picking; [`Ray`].

use glam::{Mat4, Vec3};

/// An axis-aligned bounding box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// The corner with the smallest coordinates.
    pub min: Vec3,
    /// The corner with the largest coordinates.
    pub max: Vec3,
}

impl Aabb {
    /// The smallest box enclosing `points`; a zero-size box at the origin when there
    /// are none.
    pub fn from_points(points: &[Vec3]) -> Self {
        let mut min = Vec3::splat(f32::INFINITY);
        let mut max = Vec3::splat(f32::NEG_INFINITY);
        for &p in points {
            min = min.min(p);
            max = max.max(p);
        }
        if points.is_empty() {
            min = Vec3::ZERO;
            max = Vec3::ZERO;
        }
        Self { min, max }
    }

    /// The centre of the box, halfway between `min` and `max`.
    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }

    /// The world-space box enclosing this box after `matrix` (Arvo's method).
    pub fn transformed(&self, matrix: &Mat4) -> Aabb {
        let center = matrix.transform_point3(self.center());
        let half = (self.max - self.min) * 0.5;
        let abs = glam::Mat3::from_cols(
            matrix.x_axis.truncate().abs(),
            matrix.y_axis.truncate().abs(),
            matrix.z_axis.truncate().abs(),
        );
        let extent = abs * half;
        Aabb {
            min: center - extent,
            max: center + extent,
        }
    }

    /// Whether the boxes overlap (touching counts).
    pub fn intersects(&self, other: &Aabb) -> bool {
        self.min.cmple(other.max).all() && other.min.cmple(self.max).all()
    }

    /// Whether `point` lies inside the box or on its surface.
    pub fn contains(&self, point: Vec3) -> bool {
        self.min.cmple(point).all() && point.cmple(self.max).all()
    }

    /// Whether the sphere of `center` and `radius` overlaps the box (touching counts):
    /// the box's nearest point to the centre is within `radius` of it.
    pub fn intersects_sphere(&self, center: Vec3, radius: f32) -> bool {
        let nearest = center.clamp(self.min, self.max);
        nearest.distance_squared(center) <= radius * radius
    }

    /// The distance along `ray` (in units of its unit direction) at which it enters the
    /// box — 0 when its origin is inside —, or `None` when it misses or the box lies
    /// behind it (the slab method; a direction component of 0 is handled by IEEE
    /// infinities).
    pub fn ray_distance(&self, ray: &Ray) -> Option<f32> {
        self.slab(ray.origin, ray.direction.recip())
    }

    /// [`Aabb::ray_distance`] for a ray from `origin` whose direction's reciprocal is
    /// `inverse` (computed once per ray by the ray-cast tree).
    pub(crate) fn slab(&self, origin: Vec3, inverse: Vec3) -> Option<f32> {
        let t0 = (self.min - origin) * inverse;
        let t1 = (self.max - origin) * inverse;
        let near = t0.min(t1);
        let far = t0.max(t1);
        // A NaN slab (origin on a face plane, direction 0 along it) does not limit.
        let enter = [near.x, near.y, near.z]
            .into_iter()
            .filter(|t| !t.is_nan())
            .fold(0.0f32, f32::max);
        let exit = [far.x, far.y, far.z]
            .into_iter()
            .filter(|t| !t.is_nan())
            .fold(f32::INFINITY, f32::min);
        (enter <= exit).then_some(enter)
    }
}

/// A half-line: points `origin + t · direction` for `t ≥ 0`, `direction` of unit length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Where it starts.
    pub origin: Vec3,
    /// Unit direction.
    pub direction: Vec3,
}

impl Ray {
    /// The ray from `origin` along `direction` (normalised); `None` for a zero or
    /// non-finite direction or origin.
    pub fn new(origin: Vec3, direction: Vec3) -> Option<Ray> {
        let direction = direction.try_normalize()?;
        origin.is_finite().then_some(Ray { origin, direction })
    }

    /// The point at distance `t`.
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + t * self.direction
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit() -> Aabb {
        Aabb {
            min: Vec3::ZERO,
            max: Vec3::ONE,
        }
    }

    #[test]
    fn overlaps_containment_and_spheres_by_hand() {
        let b = unit();
        let moved = |d: Vec3| Aabb {
            min: b.min + d,
            max: b.max + d,
        };
        assert!(b.intersects(&moved(Vec3::splat(0.5))));
        assert!(b.intersects(&moved(Vec3::X)), "touching faces");
        assert!(!b.intersects(&moved(Vec3::new(1.01, 0.0, 0.0))));
        assert!(b.contains(Vec3::splat(0.5)) && b.contains(Vec3::ONE));
        assert!(!b.contains(Vec3::new(0.5, 1.5, 0.5)));
        // Nearest point of the box to (2, 0.5, 0.5) is (1, 0.5, 0.5): distance 1.
        assert!(b.intersects_sphere(Vec3::new(2.0, 0.5, 0.5), 1.0));
        assert!(!b.intersects_sphere(Vec3::new(2.0, 0.5, 0.5), 0.99));
        // Corner (1, 1, 1) to (2, 2, 2): √3.
        assert!(!b.intersects_sphere(Vec3::splat(2.0), 1.73));
        assert!(b.intersects_sphere(Vec3::splat(2.0), 1.7321));
    }

    #[test]
    fn rays_enter_at_the_slab_distance_and_miss_what_lies_behind() {
        let b = unit();
        let ray = Ray::new(Vec3::new(-2.0, 0.5, 0.5), Vec3::X).unwrap();
        assert_eq!(b.ray_distance(&ray), Some(2.0));
        let inside = Ray::new(Vec3::splat(0.5), Vec3::Y).unwrap();
        assert_eq!(b.ray_distance(&inside), Some(0.0));
        let behind = Ray::new(Vec3::new(2.0, 0.5, 0.5), Vec3::X).unwrap();
        assert_eq!(b.ray_distance(&behind), None);
        let beside = Ray::new(Vec3::new(-2.0, 1.5, 0.5), Vec3::X).unwrap();
        assert_eq!(b.ray_distance(&beside), None);
        // Diagonal from (-1, -1, -1): enters at the corner (0, 0, 0), √3 away.
        let diagonal = Ray::new(Vec3::splat(-1.0), Vec3::ONE).unwrap();
        let t = b.ray_distance(&diagonal).unwrap();
        assert!((t - 3f32.sqrt()).abs() < 1e-6, "{t}");
        assert!(Ray::new(Vec3::ZERO, Vec3::ZERO).is_none());
    }
}
