//! View-frustum culling on world-space bounding boxes.
//!
//! The six planes come from the rows of the view-projection matrix (Gribb and
//! Hartmann), for wgpu's clip space `−w ≤ x, y ≤ w`, `0 ≤ z ≤ w` (with either depth
//! convention: under reversed-Z the two depth planes trade names). A box is culled only
//! when it lies entirely on the outer side of one plane, so culling is conservative:
//! it never removes anything that could cover a pixel (a box that straddles a corner
//! outside the frustum may be kept, which only costs a draw).

use glam::{Mat4, Vec3, Vec4};
use lucent_scene::Aabb;

/// Six inward-facing planes `n·p + d ≥ 0` (`xyz = n`, `w = d`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frustum {
    planes: [Vec4; 6],
}

impl Frustum {
    /// The frustum of a view-projection matrix with depth in [0, 1].
    pub fn from_view_projection(m: &Mat4) -> Self {
        let (r0, r1, r2, r3) = (m.row(0), m.row(1), m.row(2), m.row(3));
        Self {
            planes: [
                r3 + r0, // left:   x ≥ −w
                r3 - r0, // right:  x ≤ w
                r3 + r1, // bottom: y ≥ −w
                r3 - r1, // top:    y ≤ w
                r2,      // z ≥ 0: the far plane under reversed-Z (the near one otherwise)
                r3 - r2, // z ≤ w: the near plane under reversed-Z
            ],
        }
    }

    /// Whether any part of `aabb` may lie inside the frustum.
    pub fn intersects(&self, aabb: &Aabb) -> bool {
        self.planes.iter().all(|plane| {
            let n = plane.truncate();
            // The box corner farthest along the plane normal.
            let corner = Vec3::select(n.cmpge(Vec3::ZERO), aabb.max, aabb.min);
            n.dot(corner) + plane.w >= 0.0
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube_at(center: Vec3) -> Aabb {
        Aabb {
            min: center - Vec3::splat(0.5),
            max: center + Vec3::splat(0.5),
        }
    }

    #[test]
    fn keeps_what_is_in_view_and_culls_each_side() {
        // Eye at the origin looking down −z, 90° vertical field of view, square image.
        let view = Mat4::look_at_rh(Vec3::ZERO, -Vec3::Z, Vec3::Y);
        let projection = Mat4::perspective_rh(90f32.to_radians(), 1.0, 1.0, 100.0);
        let frustum = Frustum::from_view_projection(&(projection * view));
        assert!(frustum.intersects(&cube_at(Vec3::new(0.0, 0.0, -10.0))));
        // Straddling the near plane and the left plane: kept.
        assert!(frustum.intersects(&cube_at(Vec3::new(0.0, 0.0, -1.0))));
        assert!(frustum.intersects(&cube_at(Vec3::new(-10.4, 0.0, -10.0))));
        // At depth 10 the frustum spans |x|, |y| ≤ 10.
        for outside in [
            Vec3::new(-12.0, 0.0, -10.0),
            Vec3::new(12.0, 0.0, -10.0),
            Vec3::new(0.0, -12.0, -10.0),
            Vec3::new(0.0, 12.0, -10.0),
            Vec3::new(0.0, 0.0, 5.0),    // behind the eye
            Vec3::new(0.0, 0.0, -0.2),   // between the eye and the near plane
            Vec3::new(0.0, 0.0, -101.0), // past the far plane
        ] {
            assert!(!frustum.intersects(&cube_at(outside)), "{outside}");
        }
    }
}
