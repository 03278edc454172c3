//! Light sources and the scene-wide light and background resources.

use bevy_ecs::{component::Component, resource::Resource};
use glam::{Vec3, Vec4};

/// A point light at `position` with RGB intensity `I_s` (SPEC §2, `att = 1`).
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct PointLight {
    pub position: Vec3,
    pub intensity: Vec3,
}

/// A light infinitely far away shining along `direction` (need not be unit length;
/// renderers normalise it). `ŝ = −normalize(direction)`.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct DirectionalLight {
    pub direction: Vec3,
    pub intensity: Vec3,
}

/// The ambient intensity `I_a` of the scene. Defaults to black (no ambient light).
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct Ambient(pub Vec3);

/// The colour every frame is cleared to (RGBA). Defaults to opaque black.
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct ClearColor(pub Vec4);

impl Default for ClearColor {
    fn default() -> Self {
        Self(Vec4::new(0.0, 0.0, 0.0, 1.0))
    }
}
