//! [`frame_camera`]: the camera that shows a model without one.

use crate::Bounds;
use lucent_scene::glam::Vec3;
use lucent_scene::{Camera, Projection};

/// Where a framing camera looks from, and the image it frames for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Framing {
    /// Turn about the vertical axis through the box's centre, in degrees: 0 looks from
    /// the +Z side, 90 from +X, 180 from −Z (the back of a glTF model, whose front
    /// faces +Z).
    pub yaw_degrees: f32,
    /// Elevation above the horizontal plane through the centre, in degrees, in
    /// (−90, 90): positive looks down on the model.
    pub pitch_degrees: f32,
    /// The image's width over its height.
    pub aspect: f32,
}

/// The default elevation: the direction `normalize(0, 0.35, 1)`, about 19.3°.
pub fn default_pitch_degrees() -> f32 {
    0.35f32.atan().to_degrees()
}

impl Default for Framing {
    fn default() -> Self {
        Self {
            yaw_degrees: 0.0,
            pitch_degrees: default_pitch_degrees(),
            aspect: 4.0 / 3.0,
        }
    }
}

/// How much of the image the framed box may span: its projection fits inside the
/// central `1 / FRAMING_MARGIN` of the image's width and height (10 % margin), touching
/// that limit on at least one side.
pub const FRAMING_MARGIN: f32 = 1.1;

/// [`frame_camera_with`] from the default direction, for a 4:3 image.
pub fn frame_camera(bounds: &Bounds) -> Camera {
    frame_camera_with(bounds, &Framing::default())
}

/// A camera showing `bounds` as large as the image allows: it looks at the box's centre
/// from `framing`'s direction with a 45° vertical field of view, at the nearest
/// distance where all eight corners of the box project inside the central
/// `1 / `[`FRAMING_MARGIN`] of the image (width and height, by `framing.aspect`), so
/// the model fills the view with a 10 % margin whatever its shape (a box's bounding
/// sphere, which this never cuts, would leave a flat model small). `near` is
/// `min(d / 100, half the distance to the nearest corner)`, `far = 100 d`. A box of
/// zero size is framed as a box of half-size 1; non-finite corners, an aspect that is
/// not positive and finite, or a pitch outside (−90°, 90°) give `Camera::default()`.
pub fn frame_camera_with(bounds: &Bounds, framing: &Framing) -> Camera {
    let (mut min, mut max) = (Vec3::from(bounds.min), Vec3::from(bounds.max));
    let center = (min + max) * 0.5;
    let radius = (max - min).length() * 0.5;
    let (yaw, pitch) = (framing.yaw_degrees, framing.pitch_degrees);
    let usable = center.is_finite()
        && radius.is_finite()
        && framing.aspect.is_finite()
        && framing.aspect > 0.0
        && yaw.is_finite()
        && pitch.is_finite()
        && pitch.abs() < 90.0;
    if !usable {
        return Camera::default();
    }
    if radius <= f32::EPSILON * center.length().max(1.0) {
        (min, max) = (center - Vec3::ONE, center + Vec3::ONE);
    }
    let fov_y_degrees = 45.0f32;
    let tan_y = (fov_y_degrees.to_radians() * 0.5).tan();
    let tan_x = tan_y * framing.aspect;
    let (yaw, pitch) = (yaw.to_radians(), pitch.to_radians());
    // From the centre towards the eye.
    let back = Vec3::new(
        pitch.cos() * yaw.sin(),
        pitch.sin(),
        pitch.cos() * yaw.cos(),
    );
    let forward = -back;
    let right = forward.cross(Vec3::Y).normalize();
    let up = right.cross(forward);
    let mut distance = 0.0f32;
    let mut nearest = f32::NEG_INFINITY;
    for i in 0..8 {
        let corner = Vec3::new(
            if i & 1 == 0 { min.x } else { max.x },
            if i & 2 == 0 { min.y } else { max.y },
            if i & 4 == 0 { min.z } else { max.z },
        ) - center;
        // Towards the eye: the corner's depth is `distance − z`.
        let z = corner.dot(back);
        let need_x = z + FRAMING_MARGIN * corner.dot(right).abs() / tan_x;
        let need_y = z + FRAMING_MARGIN * corner.dot(up).abs() / tan_y;
        distance = distance.max(need_x).max(need_y);
        nearest = nearest.max(z);
    }
    // Never inside the box, even for a box seen end-on.
    let extent = (max - min).length() * 0.5;
    distance = distance.max(nearest + 0.1 * extent);
    let near = (distance / 100.0).min(0.5 * (distance - nearest));
    Camera {
        projection: Projection::Perspective {
            fov_y_degrees,
            near,
            far: distance * 100.0,
        },
        position: center + back * distance,
        target: center,
        up: Vec3::Y,
        ..Camera::default()
    }
}
