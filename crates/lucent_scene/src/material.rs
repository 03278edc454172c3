//! Surface reflection coefficients and the shading model.

use crate::{SurfaceMaps, TextureHandle};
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
    /// Every shading model: flat, Gouraud, Phong.
    pub const ALL: [Shading; 3] = [Shading::Flat, Shading::Gouraud, Shading::Phong];

    /// Lower-case name (`flat`, `gouraud`, `phong`), for labels and messages.
    pub fn name(self) -> &'static str {
        match self {
            Shading::Flat => "flat",
            Shading::Gouraud => "gouraud",
            Shading::Phong => "phong",
        }
    }
}

/// The reflection model, independent of where it is evaluated ([`Shading`]).
///
/// With `ŝ`, `m̂`, `v̂` as in SPEC §2 and `g = 1` iff `ŝ·m̂ > 0`, each light contributes
/// `att · spot · (diffuse + g · specular)`:
///
/// - `Phong` (the lecture's): diffuse `max(0, I_s ρ_d (ŝ·m̂))`, specular
///   `I_s ρ_sp pow+(r̂·v̂, f)` with `r = −ŝ + 2(ŝ·m̂)m̂`.
/// - `BlinnPhong`: the same diffuse, specular `I_s ρ_sp pow+(m̂·ĥ, f)` with the half
///   vector `ĥ = normalize(ŝ + v̂)`; no specular where `ŝ + v̂ = 0` (light exactly
///   opposite the viewer), so no NaN.
/// - `CookTorrance { roughness, metallic }`: diffuse `max(0, I_s ρ_d (1 − metallic)(ŝ·m̂))`;
///   where `ŝ·m̂ > 0` and `n_v = m̂·v̂ > 0`, specular `I_s · D · G · F / (4 n_v)` with
///   `α = roughness²`, `n_h = max(0, m̂·ĥ)`, `n_l = ŝ·m̂`,
///   GGX `D = α² / (π (n_h² (α² − 1) + 1)²)`,
///   Smith `G = G₁(n_l) G₁(n_v)`, `G₁(x) = 2x / (x + √(α² + (1 − α²) x²))`,
///   Schlick `F = F₀ + (1 − F₀)(1 − clamp(ĥ·v̂, 0, 1))⁵` per channel with
///   `F₀ = (1 − metallic) ρ_sp + metallic ρ_d`. (`D G F / (4 n_l n_v)` is the BRDF;
///   times the cosine `n_l` it leaves `/(4 n_v)`.) Shininess is not used.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Lighting {
    /// The lecture's reflected-ray specular `pow+(r̂·v̂, f)` (the default).
    #[default]
    Phong,
    /// Blinn's half-vector specular `pow+(m̂·ĥ, f)`.
    BlinnPhong,
    /// GGX microfacet specular with Smith shadowing and Schlick's Fresnel; no shininess.
    CookTorrance {
        /// In [0.01, 1]: perceptual roughness; `α = roughness²`.
        roughness: f32,
        /// In [0, 1]: 0 dielectric, 1 metal.
        metallic: f32,
    },
}

/// The reflection model without its parameters: a pipeline-key axis.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum LightingModel {
    /// [`Lighting::Phong`] (the default).
    #[default]
    Phong,
    /// [`Lighting::BlinnPhong`].
    BlinnPhong,
    /// [`Lighting::CookTorrance`], whatever its parameters.
    CookTorrance,
}

impl Lighting {
    /// The reflection model without its parameters.
    pub fn model(&self) -> LightingModel {
        match self {
            Lighting::Phong => LightingModel::Phong,
            Lighting::BlinnPhong => LightingModel::BlinnPhong,
            Lighting::CookTorrance { .. } => LightingModel::CookTorrance,
        }
    }

    /// `(roughness, metallic)`; `(1, 0)` for the models that have none.
    pub fn parameters(&self) -> (f32, f32) {
        match *self {
            Lighting::CookTorrance {
                roughness,
                metallic,
            } => (roughness, metallic),
            _ => (1.0, 0.0),
        }
    }
}

/// How a material's alpha is used (SPEC §4, §6). Alpha is the material's `alpha` times
/// the texture's alpha.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub enum AlphaMode {
    /// Alpha is ignored; drawn in the opaque phase (glTF's `OPAQUE`).
    #[default]
    Opaque,
    /// Alpha test (glTF's `MASK`): drawn in the opaque phase, fragments whose alpha is
    /// below the cutoff (in [0, 1]) are discarded, the rest are opaque.
    Mask(f32),
    /// The "alpha flag": drawn after all opaque geometry, back to front, blended with
    /// `dst ← α·src + (1 − α)·dst` on all four channels, depth writes off.
    Blend,
    /// Premultiplied alpha, drawn like `Blend`: `dst ← src + (1 − α)·dst` on all four
    /// channels (the colour, alpha included, is taken as already multiplied by α).
    Premultiplied,
    /// Additive, drawn like `Blend` (glows, fire): `dst ← α·src + dst` on all four
    /// channels, clamped to 1 by the 8-bit target.
    Add,
    /// Multiplicative, drawn like `Blend` (tinted glass, stained-window shadows):
    /// `dst ← src·dst` on the colour channels; α is not used and the target's alpha
    /// is kept.
    Multiply,
}

impl AlphaMode {
    /// Whether the blend is the "over" operator, whose result depends on the order of the
    /// draws (`Blend`, `Premultiplied`); `Add` and `Multiply` commute.
    pub fn is_order_dependent(self) -> bool {
        matches!(self, AlphaMode::Blend | AlphaMode::Premultiplied)
    }

    /// Whether the mode is drawn in the transparent phase (sorted, depth writes off).
    pub fn is_blended(self) -> bool {
        matches!(
            self,
            AlphaMode::Blend | AlphaMode::Premultiplied | AlphaMode::Add | AlphaMode::Multiply
        )
    }
}

/// The lecture's material: `ρ_a`, `ρ_d`, `ρ_sp` (RGB in [0, 1]) and the shininess `f ≥ 0`,
/// plus its alpha and sidedness.
///
/// The default is OpenGL's fixed-function default material (ambient 0.2, diffuse 0.8,
/// no specular), shaded with Phong, opaque (`alpha` 1) and one-sided.
///
/// **Modulation by vertex colours and the texture.** Vertex colours `c` (when the mesh
/// has them) replace `ρ_a` and `ρ_d` by `c·ρ_a` and `c·ρ_d` wherever the equation is
/// evaluated: at the first vertex (flat), at each vertex (Gouraud), or per fragment with
/// `c` interpolated (Phong). The diffuse texture `t`, sampled per fragment, multiplies
/// the ambient-plus-diffuse part of the result; the specular part is added after
/// (OpenGL's `GL_MODULATE` with a separate specular colour):
/// `I = ρ_e·e + t · [I_a c ρ_a + Σ att·spot·max(0, I_s c ρ_d (ŝ·m̂))] + Σ att·spot·g·specular`,
/// with `e` the emissive texture (1 without one). For Phong this is exactly the
/// equation with `ρ` multiplied by `c·t`. Unlit materials output `ρ_e·e + t · c · ρ_d`.
/// Cook-Torrance's `F₀ = (1 − metallic) ρ_sp + metallic · c · t · ρ_d` takes the texture
/// with Phong shading, which samples it where it evaluates the equation, so a textured
/// metal's highlight has its texture's colour (glTF's BRDF). Flat and Gouraud evaluate
/// the equation at a face or a vertex, where no texel is defined: their `F₀` uses
/// `c · ρ_d` (the factor's colour).
///
/// **Alpha** (used by `Mask` and `Blend` only) is `alpha` × the diffuse texture's alpha
/// × the vertex alpha (flat shading: the first vertex's).
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Ambient reflection coefficient `ρ_a`, RGB in [0, 1].
    pub ambient: Vec3,
    /// Diffuse reflection coefficient `ρ_d`, RGB in [0, 1].
    pub diffuse: Vec3,
    /// Specular reflection coefficient `ρ_sp`, RGB in [0, 1].
    pub specular: Vec3,
    /// Emitted colour `ρ_e`, RGB ≥ 0 (not limited to 1), added before clamping:
    /// `I = ρ_e · e + …` (SPEC §6), `e` the emissive texture's colour (1 without one).
    /// Not lit; default black.
    pub emissive: Vec3,
    /// Specular exponent `f ≥ 0` (Phong and Blinn-Phong; unused by Cook-Torrance).
    pub shininess: f32,
    /// Where the lighting equation is evaluated (default: Phong).
    pub shading: Shading,
    /// Opacity in [0, 1], times the texture's alpha; used by [`AlphaMode::Mask`] and the
    /// blended modes.
    pub alpha: f32,
    /// Whether the material is drawn opaque or blended in the transparent phase.
    pub alpha_mode: AlphaMode,
    /// Both faces are drawn and back faces are lit with the negated normal (OpenGL's
    /// `GL_LIGHT_MODEL_TWO_SIDE`). One-sided materials are back-face culled.
    pub two_sided: bool,
    /// The reflection model (default: the lecture's Phong).
    pub lighting: Lighting,
    /// No lighting at all: the output is `ρ_d` (times the texture and vertex colour).
    pub unlit: bool,
    /// A texture whose colour, sampled per fragment at the interpolated texture
    /// coordinates, multiplies `ρ_a` and `ρ_d` (see [`Material`] for where).
    pub diffuse_texture: Option<TextureHandle>,
    /// A texture whose colour, sampled per fragment at the same texture coordinates,
    /// multiplies `emissive` (glTF's `emissiveTexture`, usually sRGB).
    pub emissive_texture: Option<TextureHandle>,
    /// Normal, metallic-roughness and occlusion textures (Phong only) and every
    /// texture's coordinate set and transform (default: none, set 0, untransformed).
    pub maps: SurfaceMaps,
}

impl Default for Material {
    fn default() -> Self {
        Self {
            ambient: Vec3::splat(0.2),
            diffuse: Vec3::splat(0.8),
            specular: Vec3::ZERO,
            emissive: Vec3::ZERO,
            shininess: 0.0,
            shading: Shading::Phong,
            alpha: 1.0,
            alpha_mode: AlphaMode::Opaque,
            two_sided: false,
            lighting: Lighting::Phong,
            unlit: false,
            diffuse_texture: None,
            emissive_texture: None,
            maps: SurfaceMaps::default(),
        }
    }
}

impl Material {
    /// Checks the values a renderer relies on: reflection coefficients finite and in
    /// [0, 1], emissive finite and ≥ 0, shininess finite and ≥ 0, alpha and a mask cutoff
    /// in [0, 1], Cook-Torrance roughness in
    /// [0.01, 1] (0 would divide 0 by 0 in GGX) and metallic in [0, 1], and the
    /// [`SurfaceMaps`] rules. Scene files are
    /// checked field by field when loaded; this is the same rule for components made
    /// through the API, applied by both renderers where an entity enters a frame.
    pub fn validate(&self) -> Result<(), String> {
        for (name, v) in [
            ("ambient", self.ambient),
            ("diffuse", self.diffuse),
            ("specular", self.specular),
        ] {
            if !v.is_finite() || v.min_element() < 0.0 || v.max_element() > 1.0 {
                return Err(format!("material {name} {v} must lie in [0, 1]"));
            }
        }
        if !self.emissive.is_finite() || self.emissive.min_element() < 0.0 {
            return Err(format!(
                "material emissive {} must be finite and ≥ 0",
                self.emissive
            ));
        }
        if let AlphaMode::Mask(cutoff) = self.alpha_mode
            && !(0.0..=1.0).contains(&cutoff)
        {
            return Err(format!("alpha cutoff {cutoff} must lie in [0, 1]"));
        }
        if !(self.shininess.is_finite() && self.shininess >= 0.0) {
            return Err(format!(
                "material shininess {} must be finite and ≥ 0",
                self.shininess
            ));
        }
        if !(0.0..=1.0).contains(&self.alpha) {
            return Err(format!("material alpha {} must lie in [0, 1]", self.alpha));
        }
        if let Lighting::CookTorrance {
            roughness,
            metallic,
        } = self.lighting
        {
            if !(0.01..=1.0).contains(&roughness) {
                return Err(format!(
                    "Cook-Torrance roughness {roughness} must lie in [0.01, 1]"
                ));
            }
            if !(0.0..=1.0).contains(&metallic) {
                return Err(format!(
                    "Cook-Torrance metallic {metallic} must lie in [0, 1]"
                ));
            }
        }
        self.maps.validate()
    }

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

    /// Which texture-coordinate sets the material's textures read, `[set 0, set 1]`
    /// (a slot without a texture reads none, whatever its transform says).
    pub fn uv_sets_read(&self) -> [bool; 2] {
        use crate::TextureSlot as S;
        let mut reads = [false; 2];
        for (slot, present) in [
            (S::Diffuse, self.diffuse_texture.is_some()),
            (S::Emissive, self.emissive_texture.is_some()),
            (S::Normal, self.maps.normal.is_some()),
            (S::MetallicRoughness, self.maps.metallic_roughness.is_some()),
            (S::Occlusion, self.maps.occlusion.is_some()),
        ] {
            if present {
                reads[(self.maps.uv(slot).set as usize).min(1)] = true;
            }
        }
        reads
    }

    /// Whether the material is drawn in the transparent phase.
    pub fn is_blended(&self) -> bool {
        self.alpha_mode.is_blended()
    }

    /// The same material with specular coefficient `specular` (RGB in [0, 1]) and
    /// shininess `f ≥ 0`.
    pub fn with_specular(mut self, specular: Vec3, shininess: f32) -> Self {
        self.specular = specular;
        self.shininess = shininess;
        self
    }
}
