//! [`Aabb`]: the axis-aligned box of meshes, world bounds and the sort key.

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
}
