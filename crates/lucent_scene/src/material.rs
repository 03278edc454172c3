//! Surface reflection coefficients and the shading model.

use bevy_ecs::component::Component;
use glam::Vec3;
use serde::{Deserialize, Serialize};

/// Where the lighting equation is evaluated (SPEC §3).
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize,
)]
pub enum Shading {
    /// Once per triangle, at its first vertex, with the geometric normal.
    Flat,
    /// Once per vertex; the colour is interpolated.
    Gouraud,
    /// Once per pixel with the interpolated, re-normalised normal.
    #[default]
    Phong,
}

impl Shading {
    pub const ALL: [Shading; 3] = [Shading::Flat, Shading::Gouraud, Shading::Phong];

    pub fn name(self) -> &'static str {
        match self {
            Shading::Flat => "flat",
            Shading::Gouraud => "gouraud",
            Shading::Phong => "phong",
        }
    }
}

/// The lecture's material: `ρ_a`, `ρ_d`, `ρ_sp` (RGB in [0, 1]) and the shininess `f ≥ 0`.
///
/// The default is OpenGL's fixed-function default material (ambient 0.2, diffuse 0.8,
/// no specular), shaded with Phong.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct Material {
    pub ambient: Vec3,
    pub diffuse: Vec3,
    pub specular: Vec3,
    pub shininess: f32,
    pub shading: Shading,
}

impl Default for Material {
    fn default() -> Self {
        Self {
            ambient: Vec3::splat(0.2),
            diffuse: Vec3::splat(0.8),
            specular: Vec3::ZERO,
            shininess: 0.0,
            shading: Shading::Phong,
        }
    }
}

impl Material {
    /// A material whose ambient and diffuse coefficients are both `color`.
    pub fn colored(color: Vec3, shading: Shading) -> Self {
        Self {
            ambient: color,
            diffuse: color,
            shading,
            ..Self::default()
        }
    }

    pub fn with_specular(mut self, specular: Vec3, shininess: f32) -> Self {
        self.specular = specular;
        self.shininess = shininess;
        self
    }
}
