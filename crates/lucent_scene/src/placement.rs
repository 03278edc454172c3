//! Lights and cameras placed by their entity's transform (SPEC §6): a light's
//! `position` and `direction`, and a camera's `position`, `target` and `up`, are in
//! the frame of the entity that carries them. Each of these components requires a
//! [`crate::Transform`] (identity by default, so values written without one are world
//! space), and both renderers read the world values through [`GlobalTransform`]: a
//! light or camera can be a child of a moving entity, be animated by glTF channels or
//! be moved by a system through its `Transform`.
//!
//! Points transform as points (`G · (p, 1)`), directions and `up` by the matrix's
//! linear part (`G₃ₓ₃ · d`, renormalised where used); nothing else is scaled: a spot's
//! cone angle, a light's attenuation and range, and a camera's projection (field of
//! view, near, far, height) keep their values whatever the scale.

use crate::{Camera, DirectionalLight, GlobalTransform, PointLight, SpotLight};
use bevy_ecs::{entity::Entity, world::World};
use glam::Vec3;

impl PointLight {
    /// The light in world space under its entity's `frame`.
    pub fn placed(&self, frame: &GlobalTransform) -> PointLight {
        PointLight {
            position: frame.0.transform_point3(self.position),
            ..*self
        }
    }
}

impl SpotLight {
    /// The light in world space under its entity's `frame`.
    pub fn placed(&self, frame: &GlobalTransform) -> SpotLight {
        SpotLight {
            position: frame.0.transform_point3(self.position),
            direction: frame.0.transform_vector3(self.direction),
            ..*self
        }
    }

    /// A spot light at its entity's origin shining along the entity's local −Z (glTF's
    /// convention): a 30° cone without falloff exponent, unattenuated. Aim it with the
    /// entity's `Transform` ([`crate::Transform::looking_at`]).
    pub fn along_local_z(intensity: Vec3, cutoff_degrees: f32) -> SpotLight {
        SpotLight {
            shadows: None,
            position: Vec3::ZERO,
            direction: Vec3::NEG_Z,
            cutoff_degrees,
            exponent: 0.0,
            intensity,
            attenuation: crate::Attenuation::NONE,
            inner_cutoff_degrees: None,
        }
    }
}

impl DirectionalLight {
    /// The light in world space under its entity's `frame`.
    pub fn placed(&self, frame: &GlobalTransform) -> DirectionalLight {
        DirectionalLight {
            direction: frame.0.transform_vector3(self.direction),
            ..*self
        }
    }

    /// A directional light shining along its entity's local −Z (glTF's convention);
    /// aim it with the entity's `Transform`.
    pub fn along_local_z(intensity: Vec3) -> DirectionalLight {
        DirectionalLight {
            shadows: None,
            direction: Vec3::NEG_Z,
            intensity,
        }
    }
}

impl Camera {
    /// The camera in world space under its entity's `frame`: the view both renderers
    /// use, and the one to cast rays from (`camera.placed(frame).ray_from_screen(..)`).
    pub fn placed(&self, frame: &GlobalTransform) -> Camera {
        Camera {
            position: frame.0.transform_point3(self.position),
            target: frame.0.transform_point3(self.target),
            up: frame.0.transform_vector3(self.up),
            ..*self
        }
    }

    /// A camera at its entity's origin looking along the entity's local −Z with +Y up
    /// (glTF's convention), otherwise [`Camera::default`]: place and aim it with the
    /// entity's `Transform` (`Transform::from_translation(eye).looking_at(target, up)`)
    /// or make it a child of what it follows.
    pub fn at_entity() -> Camera {
        Camera {
            position: Vec3::ZERO,
            target: Vec3::NEG_Z,
            up: Vec3::Y,
            ..Camera::default()
        }
    }
}

/// Why a camera whose entity's world transform fails `GlobalTransform::validate`
/// cannot be used (both renderers' message).
pub const BAD_CAMERA_TRANSFORM: &str = "its entity's world transform is not finite or is singular";

/// The world-space camera of `entity` (its [`Camera`] under the transforms of its
/// `ChildOf` chain, composed now rather than read from a `GlobalTransform` that may
/// not be propagated yet); `None` without a camera or for a chain deeper than
/// [`crate::MAX_DEPTH`].
pub fn world_camera(world: &World, entity: Entity) -> Option<Camera> {
    let camera = world.get::<Camera>(entity)?;
    let frame = crate::compose_world_matrix(world, entity)?;
    Some(camera.placed(&GlobalTransform(frame)))
}
