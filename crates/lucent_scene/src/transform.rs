//! Placement of an entity in the world.

use bevy_ecs::component::Component;
use glam::{Mat3, Mat4, Quat, Vec3};

/// Translation, rotation and scale of an entity: `world = T · R · S · local`.
///
/// Rotations built by [`Transform::from_euler_degrees`] use a fixed order, written down
/// because scene files depend on it: first about the X axis, then Y, then Z, all about
/// the fixed world axes (so `R = Rz · Ry · Rx`).
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    pub translation: Vec3,
    pub rotation: Quat,
    pub scale: Vec3,
}

impl Default for Transform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Transform {
    pub const IDENTITY: Self = Self {
        translation: Vec3::ZERO,
        rotation: Quat::IDENTITY,
        scale: Vec3::ONE,
    };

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

    pub fn with_rotation(mut self, rotation: Quat) -> Self {
        self.rotation = rotation;
        self
    }

    pub fn with_scale(mut self, scale: Vec3) -> Self {
        self.scale = scale;
        self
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
