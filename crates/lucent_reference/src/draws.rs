//! What the reference draws: each entity's material and triangles in `f64`, world space.

use crate::error::ExtractError;
use glam::{DVec3, DVec4};
use lucent_scene::{AlphaMode, Lighting, Material, Shading, Texture, Textures};

/// Material coefficients in `f64`.
#[derive(Clone, Debug)]
pub struct MaterialF64 {
    /// `ρ_a`, RGB in [0, 1].
    pub ambient: DVec3,
    /// `ρ_d`, RGB in [0, 1].
    pub diffuse: DVec3,
    /// `ρ_sp`, RGB in [0, 1]; Cook-Torrance's `F₀` for non-metals.
    pub specular: DVec3,
    /// The Phong and Blinn-Phong exponent `f ≥ 0` (unused by Cook-Torrance).
    pub shininess: f64,
    /// Where the equation is evaluated: flat, Gouraud or Phong (SPEC §3).
    pub shading: Shading,
    /// `Some((α, mode))` for the blended alpha modes, `None` otherwise.
    pub blend: Option<(f64, AlphaMode)>,
    /// `Some((α, cutoff))` for `AlphaMode::Mask`.
    pub mask: Option<(f64, f64)>,
    /// `ρ_e`, RGB ≥ 0, added after the texture (SPEC §6).
    pub emissive: DVec3,
    /// Back faces are drawn and lit with the negated normal; else they are culled.
    pub two_sided: bool,
    /// The reflection model: Phong, Blinn-Phong or Cook-Torrance.
    pub lighting: Lighting,
    /// No lighting: the colour is `ρ_d` times the vertex colour and the texture.
    pub unlit: bool,
    /// The diffuse texture, copied out of the scene's store.
    pub texture: Option<std::sync::Arc<Texture>>,
    /// The emissive texture (multiplies `emissive`), copied out of the scene's store.
    pub emissive_texture: Option<std::sync::Arc<Texture>>,
    /// The UV transforms and the normal, metallic-roughness and occlusion maps.
    pub maps: crate::surface::MapsF64,
}

impl MaterialF64 {
    /// The material with its texture looked up in `textures`.
    pub fn new(m: &Material, textures: Option<&Textures>) -> Result<Self, ExtractError> {
        let lookup = |handle: Option<lucent_scene::TextureHandle>| match handle {
            None => Ok(None),
            Some(handle) => textures
                .and_then(|t| t.shared(handle))
                .map(Some)
                .ok_or(ExtractError::MissingTexture(handle.0)),
        };
        Ok(Self {
            texture: lookup(m.diffuse_texture)?,
            emissive_texture: lookup(m.emissive_texture)?,
            maps: crate::surface::MapsF64 {
                normal: lookup(m.maps.normal)?,
                metallic_roughness: lookup(m.maps.metallic_roughness)?,
                occlusion: lookup(m.maps.occlusion)?,
                ..crate::surface::MapsF64::plain(m)
            },
            ..Self::from(m)
        })
    }
}

impl From<&Material> for MaterialF64 {
    /// The material without its texture.
    fn from(m: &Material) -> Self {
        Self {
            ambient: m.ambient.as_dvec3(),
            diffuse: m.diffuse.as_dvec3(),
            specular: m.specular.as_dvec3(),
            shininess: m.shininess as f64,
            shading: m.shading,
            blend: m.is_blended().then_some((m.alpha as f64, m.alpha_mode)),
            mask: match m.alpha_mode {
                AlphaMode::Mask(cutoff) => Some((m.alpha as f64, cutoff as f64)),
                _ => None,
            },
            emissive: m.emissive.as_dvec3(),
            two_sided: m.two_sided,
            lighting: m.lighting,
            unlit: m.unlit,
            texture: None,
            emissive_texture: None,
            maps: crate::surface::MapsF64::plain(m),
        }
    }
}

/// One entity to draw, in world space.
#[derive(Clone, Debug)]
pub struct DrawF64 {
    /// Vertex positions in world space.
    pub positions: Vec<DVec3>,
    /// Vertex normals times the normal matrix, not normalised.
    pub normals: Vec<DVec3>,
    /// Triangle list: three vertex indices per triangle, counter-clockwise = front.
    pub indices: Vec<u32>,
    /// Texture coordinates, one per vertex (zero without them).
    pub uvs: Vec<glam::DVec2>,
    /// The second texture-coordinate set, one per vertex (zero without it).
    pub uvs1: Vec<glam::DVec2>,
    /// World-space tangents (xyz, not normalised) with the bitangent sign `w` (times
    /// the sign of the transform's determinant), one per vertex; empty unless the
    /// material has a normal map.
    pub tangents: Vec<DVec4>,
    /// Vertex colours (RGB), one per vertex (white without them).
    pub colors: Vec<DVec3>,
    /// Vertex alphas, one per vertex (1 without them).
    pub alphas: Vec<f64>,
    /// The entity's material, with its texture looked up.
    pub material: MaterialF64,
    /// View depth of the centre of the world-space bounding box.
    pub depth: f64,
    /// The entity's index, the tie-break of both phases' orders.
    pub entity: u32,
    /// Its surfaces cast shadows (SPEC §9; `lucent_scene::Shadowing`).
    pub casts_shadows: bool,
    /// Shadows fall on it: each shadowed light's `V` multiplies its terms.
    pub receives_shadows: bool,
    /// Its mesh closes a surface (`lucent_scene::Mesh::is_closed`) and is neither
    /// skinned nor morphed: as a caster other than `Mask` the GPU draws only the faces
    /// turned from the light into its depth maps (the shadow-map model does the same).
    pub closed: bool,
}
