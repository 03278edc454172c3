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

/// How a material's alpha is used (SPEC §4).
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize,
)]
pub enum AlphaMode {
    /// Alpha is ignored; drawn in the opaque phase (glTF's `OPAQUE`).
    #[default]
    Opaque,
    /// The "alpha flag": drawn after all opaque geometry, back to front, blended with
    /// `dst ← α·src + (1 − α)·dst` on all four channels, depth writes off.
    Blend,
}

/// The lecture's material: `ρ_a`, `ρ_d`, `ρ_sp` (RGB in [0, 1]) and the shininess `f ≥ 0`,
/// plus its alpha and sidedness.
///
/// The default is OpenGL's fixed-function default material (ambient 0.2, diffuse 0.8,
/// no specular), shaded with Phong, opaque (`alpha` 1) and one-sided.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct Material {
    pub ambient: Vec3,
    pub diffuse: Vec3,
    pub specular: Vec3,
    pub shininess: f32,
    pub shading: Shading,
    /// Opacity in [0, 1]; only used with [`AlphaMode::Blend`].
    pub alpha: f32,
    pub alpha_mode: AlphaMode,
    /// Both faces are drawn and back faces are lit with the negated normal (OpenGL's
    /// `GL_LIGHT_MODEL_TWO_SIDE`). One-sided materials are back-face culled.
    pub two_sided: bool,
}

impl Default for Material {
    fn default() -> Self {
        Self {
            ambient: Vec3::splat(0.2),
            diffuse: Vec3::splat(0.8),
            specular: Vec3::ZERO,
            shininess: 0.0,
            shading: Shading::Phong,
            alpha: 1.0,
            alpha_mode: AlphaMode::Opaque,
            two_sided: false,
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

    /// The same material, blended with opacity `alpha`.
    pub fn blended(mut self, alpha: f32) -> Self {
        self.alpha = alpha;
        self.alpha_mode = AlphaMode::Blend;
        self
    }

    /// Whether the material is drawn in the transparent phase.
    pub fn is_blended(&self) -> bool {
        self.alpha_mode == AlphaMode::Blend
    }

    pub fn with_specular(mut self, specular: Vec3, shininess: f32) -> Self {
        self.specular = specular;
        self.shininess = shininess;
        self
    }
}
