//! Placement of an entity in the world.

use bevy_ecs::component::Component;
use glam::{Mat3, Mat4, Quat, Vec3};

/// Translation, rotation and scale of an entity relative to its parent (or the world,
/// for a root): `parent space = T · R · S · local` (SPEC §6). The composed world matrix
/// is [`crate::GlobalTransform`], inserted with it and kept current by
/// [`crate::propagate_transforms`].
///
/// Rotations built by [`Transform::from_euler_degrees`] use a fixed order, written down
/// because scene files depend on it: first about the X axis, then Y, then Z, all about
/// the fixed world axes (so `R = Rz · Ry · Rx`).
#[derive(Component, Clone, Copy, Debug, PartialEq)]
#[require(crate::GlobalTransform, crate::InheritedVisibility)]
pub struct Transform {
    /// Translation `T`, in world units.
    pub translation: Vec3,
    /// Rotation `R`, a unit quaternion.
    pub rotation: Quat,
    /// Per-axis scale `S`; every factor must be non-zero.
    pub scale: Vec3,
}

impl Default for Transform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Transform {
    /// No translation, no rotation, unit scale.
    pub const IDENTITY: Self = Self {
        translation: Vec3::ZERO,
        rotation: Quat::IDENTITY,
        scale: Vec3::ONE,
    };

    /// A pure translation by `translation`.
    pub fn from_translation(translation: Vec3) -> Self {
        Self {
            translation,
            ..Self::IDENTITY
        }
    }

    /// `R = Rz(z) · Ry(y) · Rx(x)`: X first, then Y, then Z, about the world axes.
    pub fn from_euler_degrees(degrees: Vec3) -> Quat {
        Quat::from_rotation_z(degrees.z.to_radians())
            * Quat::from_rotation_y(degrees.y.to_radians())
            * Quat::from_rotation_x(degrees.x.to_radians())
    }

    /// The same transform with `rotation` (a unit quaternion) in place of its own.
    pub fn with_rotation(mut self, rotation: Quat) -> Self {
        self.rotation = rotation;
        self
    }

    /// The same transform turned so that its local −Z points from its translation at
    /// `target` and its local +Y lies in the plane of −Z and `up` (Bevy's `looking_at`):
    /// how a camera (`Camera::at_entity`) or a spot or directional light
    /// (`along_local_z`) is aimed. Unchanged when `target` is the translation or `up` is
    /// parallel to the direction (no such turn exists).
    pub fn looking_at(self, target: Vec3, up: Vec3) -> Self {
        self.looking_to(target - self.translation, up)
    }

    /// The same transform turned so that its local −Z points along `direction` (see
    /// [`Transform::looking_at`]).
    pub fn looking_to(mut self, direction: Vec3, up: Vec3) -> Self {
        let (Some(back), Some(up)) = ((-direction).try_normalize(), up.try_normalize()) else {
            return self;
        };
        let Some(right) = up.cross(back).try_normalize() else {
            return self;
        };
        let up = back.cross(right);
        self.rotation = Quat::from_mat3(&Mat3::from_cols(right, up, back));
        self
    }

    /// The same transform with `scale` in place of its own.
    pub fn with_scale(mut self, scale: Vec3) -> Self {
        self.scale = scale;
        self
    }

    /// Checks that the transform maps space invertibly: finite values, a unit rotation
    /// quaternion (within 1e-3; glam's constructors make them), every scale factor
    /// non-zero, and a model and normal matrix that are finite in f32 (a scale of 1e-16
    /// is non-zero yet its inverse overflows). Both renderers apply it where an entity
    /// enters a frame.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.translation.is_finite() && self.rotation.is_finite() && self.scale.is_finite()) {
            return Err("transform values must be finite".into());
        }
        if (self.rotation.length() - 1.0).abs() > 1e-3 {
            return Err(format!(
                "transform rotation {} is not a unit quaternion",
                self.rotation
            ));
        }
        if self.scale.abs().min_element() <= f32::MIN_POSITIVE {
            return Err(format!(
                "transform scale {} has a zero factor: the normal matrix is singular",
                self.scale
            ));
        }
        if !(self.matrix().is_finite() && self.normal_matrix().is_finite()) {
            return Err(format!(
                "transform scale {} is too extreme: its normal matrix is not finite in f32",
                self.scale
            ));
        }
        Ok(())
    }

    /// The model matrix `T · R · S`.
    pub fn matrix(&self) -> Mat4 {
        Mat4::from_scale_rotation_translation(self.scale, self.rotation, self.translation)
    }

    /// The normal matrix: inverse transpose of the model matrix's upper 3×3 (SPEC §3).
    /// Not normalised; shaders normalise the transformed normal.
    pub fn normal_matrix(&self) -> Mat3 {
        Mat3::from_mat4(self.matrix()).inverse().transpose()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn looking_at_points_local_minus_z_at_the_target_with_up_kept_upright() {
        let eye = Vec3::new(1.0, 2.0, 3.0);
        let target = Vec3::new(-2.0, 0.5, -1.0);
        let t = Transform::from_translation(eye).looking_at(target, Vec3::Y);
        let forward = t.rotation * Vec3::NEG_Z;
        assert!(
            (forward - (target - eye).normalize()).length() < 1e-6,
            "{forward}"
        );
        // Local +Y has no sideways tilt: it lies in the plane of forward and world up.
        let up = t.rotation * Vec3::Y;
        assert!(up.y > 0.0 && up.dot(forward).abs() < 1e-6);
        assert!(up.dot(forward.cross(Vec3::Y)).abs() < 1e-6, "{up}");
        assert!((t.rotation.length() - 1.0).abs() < 1e-6);
        // Straight down with up along −Z; degenerate cases leave the rotation alone.
        let down = Transform::IDENTITY.looking_to(Vec3::NEG_Y, Vec3::NEG_Z);
        assert!((down.rotation * Vec3::NEG_Z - Vec3::NEG_Y).length() < 1e-6);
        assert_eq!(
            Transform::IDENTITY.looking_to(Vec3::Y, Vec3::Y),
            Transform::IDENTITY
        );
        assert_eq!(
            Transform::IDENTITY.looking_at(Vec3::ZERO, Vec3::Y),
            Transform::IDENTITY
        );
    }
}
