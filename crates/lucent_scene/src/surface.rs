//! The textures of a material beyond its base colour and emissive ones — normal,
//! metallic-roughness and occlusion maps — and, for every texture, which texture
//! coordinates it reads and how they are transformed (glTF's `texCoord` and
//! `KHR_texture_transform`). SPEC §6 gives the rules both renderers follow.

use crate::TextureHandle;
use glam::{Vec2, Vec3};

/// A texture slot of a [`crate::Material`]: the index into [`SurfaceMaps::uv`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum TextureSlot {
    /// `diffuse_texture` (glTF's base colour texture).
    Diffuse = 0,
    /// `emissive_texture`.
    Emissive = 1,
    /// [`SurfaceMaps::normal`].
    Normal = 2,
    /// [`SurfaceMaps::metallic_roughness`].
    MetallicRoughness = 3,
    /// [`SurfaceMaps::occlusion`].
    Occlusion = 4,
}

impl TextureSlot {
    /// Every slot, in index order.
    pub const ALL: [TextureSlot; 5] = [
        TextureSlot::Diffuse,
        TextureSlot::Emissive,
        TextureSlot::Normal,
        TextureSlot::MetallicRoughness,
        TextureSlot::Occlusion,
    ];

    /// The slot's name in messages (glTF's, for the maps).
    pub fn name(self) -> &'static str {
        match self {
            TextureSlot::Diffuse => "diffuse texture",
            TextureSlot::Emissive => "emissive texture",
            TextureSlot::Normal => "normal texture",
            TextureSlot::MetallicRoughness => "metallic-roughness texture",
            TextureSlot::Occlusion => "occlusion texture",
        }
    }
}

/// Which texture coordinates a texture reads, and their affine transform
/// (`KHR_texture_transform`): `uv' = T(offset) · R(rotation) · S(scale) · uv`, with
/// `R(r) = [[cos r, sin r], [−sin r, cos r]]` (a counter-clockwise rotation of the UVs
/// in glTF's top-left-origin convention), applied to the interpolated coordinates before
/// sampling (the GPU transforms per vertex, which is the same for an affine map), so the
/// level of detail follows the transformed coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UvTransform {
    /// Added last, in UV units.
    pub offset: Vec2,
    /// In radians.
    pub rotation: f32,
    /// Applied first, per axis.
    pub scale: Vec2,
    /// The mesh's coordinate set: 0 (`Mesh::uvs`) or 1 (`Mesh::uvs1`).
    pub set: u8,
}

impl Default for UvTransform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl UvTransform {
    /// Set 0, untransformed.
    pub const IDENTITY: UvTransform = UvTransform {
        offset: Vec2::ZERO,
        rotation: 0.0,
        scale: Vec2::ONE,
        set: 0,
    };

    /// The two rows of the 2×3 matrix `T R S`: `u' = r0 · (u, v, 1)`, `v' = r1 · (u, v, 1)`.
    pub fn rows(&self) -> [Vec3; 2] {
        let (s, c) = self.rotation.sin_cos();
        [
            Vec3::new(c * self.scale.x, s * self.scale.y, self.offset.x),
            Vec3::new(-s * self.scale.x, c * self.scale.y, self.offset.y),
        ]
    }

    /// `uv` transformed.
    pub fn apply(&self, uv: Vec2) -> Vec2 {
        let [r0, r1] = self.rows();
        Vec2::new(r0.dot(uv.extend(1.0)), r1.dot(uv.extend(1.0)))
    }

    /// Whether this is [`UvTransform::IDENTITY`] (set 0, no transform).
    pub fn is_identity(&self) -> bool {
        *self == Self::IDENTITY
    }

    fn validate(&self, slot: TextureSlot) -> Result<(), String> {
        if !(self.offset.is_finite() && self.rotation.is_finite() && self.scale.is_finite()) {
            return Err(format!("{}: UV transform must be finite", slot.name()));
        }
        if self.set > 1 {
            return Err(format!(
                "{}: texture coordinate set {} does not exist (0 or 1)",
                slot.name(),
                self.set
            ));
        }
        Ok(())
    }
}

/// A material's normal, metallic-roughness and occlusion textures and the UV transform
/// of every texture slot (SPEC §6). They change the equation's inputs per fragment, so
/// only Phong shading reads the three maps; flat and Gouraud evaluate the equation at
/// a face or a vertex, with the material's factors and the geometric or vertex normal
/// (the lecture's shading frequency). The transforms apply in all three models.
///
/// - **Normal**: the texel's RGB `t` gives the tangent-space normal
///   `n_t = (2t − 1) · (scale, scale, 1)`; with the interpolated unit normal `n̂`, the
///   interpolated tangent made unit `t̂` and `b = w · (n̂ × t̂)` (`w` the tangent's sign;
///   `b` points up the image, glTF's green axis),
///   the shading normal is `m = normalize(n_t.x t̂ + n_t.y b + n_t.z n̂)` (a zero vector
///   falls back to `n̂`). Back faces of two-sided materials use `−m`. Needs the mesh's
///   tangents ([`crate::Mesh::with_tangents`] or
///   [`crate::Mesh::with_generated_tangents`]).
/// - **Metallic-roughness** (Cook-Torrance only): roughness `max(0.01, r · G)` and
///   metallic `m · B`, with `r`, `m` the material's factors, `G`, `B` the linear texel.
/// - **Occlusion**: the ambient term `I_a ρ_a` is multiplied by
///   `1 + strength · (R − 1)`; nothing else is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceMaps {
    /// The tangent-space normal map (linear RGB).
    pub normal: Option<TextureHandle>,
    /// Scales the map's X and Y (glTF's `normalTexture.scale`, default 1).
    pub normal_scale: f32,
    /// G = roughness, B = metallic, linear (glTF's `metallicRoughnessTexture`).
    pub metallic_roughness: Option<TextureHandle>,
    /// R = ambient occlusion, linear.
    pub occlusion: Option<TextureHandle>,
    /// In [0, 1] (glTF's `occlusionTexture.strength`, default 1).
    pub occlusion_strength: f32,
    /// The coordinate set and transform of each [`TextureSlot`], by its index.
    pub uv: [UvTransform; 5],
}

impl Default for SurfaceMaps {
    fn default() -> Self {
        Self {
            normal: None,
            normal_scale: 1.0,
            metallic_roughness: None,
            occlusion: None,
            occlusion_strength: 1.0,
            uv: [UvTransform::IDENTITY; 5],
        }
    }
}

impl SurfaceMaps {
    /// The coordinate set and transform of `slot`.
    pub fn uv(&self, slot: TextureSlot) -> &UvTransform {
        &self.uv[slot as usize]
    }

    /// Whether any map is set or any slot is transformed or reads set 1: what the
    /// renderers' extended path (more textures, a second vertex stream) is needed for.
    pub fn is_extended(&self) -> bool {
        self.normal.is_some()
            || self.metallic_roughness.is_some()
            || self.occlusion.is_some()
            || self.uv.iter().any(|t| !t.is_identity())
    }

    /// The maps' handles with their slots.
    pub fn handles(&self) -> impl Iterator<Item = (TextureSlot, TextureHandle)> {
        [
            (TextureSlot::Normal, self.normal),
            (TextureSlot::MetallicRoughness, self.metallic_roughness),
            (TextureSlot::Occlusion, self.occlusion),
        ]
        .into_iter()
        .filter_map(|(slot, h)| h.map(|h| (slot, h)))
    }

    /// The checks of [`crate::Material::validate`]: scale finite, strength in [0, 1],
    /// transforms finite, sets 0 or 1.
    pub fn validate(&self) -> Result<(), String> {
        if !self.normal_scale.is_finite() {
            return Err(format!("normal scale {} must be finite", self.normal_scale));
        }
        if !(0.0..=1.0).contains(&self.occlusion_strength) {
            return Err(format!(
                "occlusion strength {} must lie in [0, 1]",
                self.occlusion_strength
            ));
        }
        for slot in TextureSlot::ALL {
            self.uv(slot).validate(slot)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_transform_is_translation_after_rotation_after_scale() {
        // KHR_texture_transform's example: rotation π/2 turns (1, 0) into (0, −1).
        let t = UvTransform {
            rotation: std::f32::consts::FRAC_PI_2,
            ..UvTransform::IDENTITY
        };
        assert!(t.apply(Vec2::X).abs_diff_eq(Vec2::new(0.0, -1.0), 1e-6));
        let t = UvTransform {
            offset: Vec2::new(0.5, 0.25),
            rotation: std::f32::consts::FRAC_PI_2,
            scale: Vec2::new(2.0, 3.0),
            set: 1,
        };
        // S: (1, 1) → (2, 3); R: (x, y) → (y, −x) = (3, −2); T: (3.5, −1.75).
        assert!(t.apply(Vec2::ONE).abs_diff_eq(Vec2::new(3.5, -1.75), 1e-6));
        assert!(!t.is_identity());
        assert!(UvTransform::IDENTITY.is_identity());
    }

    #[test]
    fn validation_names_the_slot() {
        let mut maps = SurfaceMaps::default();
        maps.uv[TextureSlot::Occlusion as usize].set = 2;
        assert!(maps.validate().unwrap_err().contains("occlusion texture"));
        let maps = SurfaceMaps {
            occlusion_strength: 1.5,
            ..SurfaceMaps::default()
        };
        assert!(maps.validate().is_err());
        assert!(!SurfaceMaps::default().is_extended());
    }
}
