//! The camera in `f64`: the view, its projection and a pixel's world size.

use glam::{DMat4, DVec3};
use lucent_scene::{Camera, Projection};

/// The camera in `f64`.
#[derive(Clone, Copy, Debug)]
pub struct ViewF64 {
    /// World space to clip space: right-handed, reversed-Z (depth 1 at the near plane,
    /// 0 at the far plane).
    pub view_projection: DMat4,
    /// The eye in world space.
    pub position: DVec3,
    /// Unit vector from the eye towards the target, in world space.
    pub forward: DVec3,
    /// Whether the projection is orthographic (then `v̂ = −forward` everywhere).
    pub orthographic: bool,
    /// The projection's `P[1][1]`: `1/tan(fov_y/2)` (perspective) or `2/height`
    /// (orthographic), which sizes a pixel in the world.
    pub y_scale: f64,
}

impl ViewF64 {
    /// The world size of a pixel of an image `height` pixels high at `p`.
    pub fn pixel_size(&self, p: DVec3, height: f64) -> f64 {
        let depth = if self.orthographic {
            1.0
        } else {
            (p - self.position).dot(self.forward).max(1e-12)
        };
        2.0 * depth / (self.y_scale * height)
    }
}

impl ViewF64 {
    /// Same construction as `lucent_scene::Camera::view`, in `f64`.
    pub fn new(camera: &Camera, aspect: f64) -> Self {
        let position = camera.position.as_dvec3();
        let target = camera.target.as_dvec3();
        let view = DMat4::look_at_rh(position, target, camera.up.as_dvec3());
        let (projection, orthographic) = match camera.projection {
            Projection::Perspective {
                fov_y_degrees,
                near,
                far,
            } => (
                // Reversed-Z, as the GPU: depth 1 at the near plane, 0 at the far one.
                if far == f32::INFINITY {
                    DMat4::perspective_infinite_reverse_rh(
                        (fov_y_degrees as f64).to_radians(),
                        aspect,
                        near as f64,
                    )
                } else {
                    DMat4::perspective_rh(
                        (fov_y_degrees as f64).to_radians(),
                        aspect,
                        far as f64,
                        near as f64,
                    )
                },
                false,
            ),
            Projection::Orthographic { height, near, far } => {
                let half_h = height as f64 * 0.5;
                let half_w = half_h * aspect;
                (
                    DMat4::orthographic_rh(
                        -half_w,
                        half_w,
                        -half_h,
                        half_h,
                        far as f64,
                        near as f64,
                    ),
                    true,
                )
            }
        };
        Self {
            view_projection: projection * view,
            position,
            forward: (target - position).normalize(),
            orthographic,
            y_scale: projection.y_axis.y,
        }
    }

    /// `v̂` of SPEC §2 at `p`: towards the eye, or `−forward` for orthographic cameras.
    /// Zero when `p` is the eye.
    pub fn view_vector(&self, p: DVec3) -> DVec3 {
        if self.orthographic {
            -self.forward
        } else {
            (self.position - p).normalize_or_zero()
        }
    }
}
