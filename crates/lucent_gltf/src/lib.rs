//! # lucent_gltf — glTF 2.0 import into the Lucent scene model
//!
//! [`Model::load`] (a `.gltf` or `.glb` file) or [`Model::from_slice`] (bytes) imports a
//! glTF 2.0 asset as plain data — Lucent [`lucent_scene::Mesh`]es, [`lucent_scene::Material`]s,
//! textures, the node tree, cameras and `KHR_lights_punctual` lights — and
//! [`Model::spawn`] puts it into a bevy_ecs `World`. This crate knows nothing of GPUs.
//!
//! The `gltf` crate parses and validates the JSON (indices, required fields, enums).
//! Everything it does not check is checked here, before use: the GLB container, every
//! byte range (accessor within its buffer view, view within its buffer, in
//! overflow-checked `u64`), buffer lengths against their data, vertex indices against
//! the vertex count, finiteness, the node hierarchy (shared children, cycles, depth),
//! transforms, and every converted material, camera and light against
//! `lucent_scene`'s `validate` rules. No input panics; nothing is allocated by a
//! declared size; decoded accessor data is bounded by [`MAX_ELEMENTS`] and decoded images
//! by [`MAX_IMPORT_TEXELS`] (checked from their headers), so memory stays bounded
//! (within a small multiple of those: texture copies and mipmap chains).
//!
//! ## Conversion rules
//!
//! - **Meshes**: one Lucent mesh per glTF (mesh, primitive), shared by every node that
//!   uses the mesh. TRIANGLES, TRIANGLE_STRIP and TRIANGLE_FAN become triangle lists;
//!   POINTS and LINES* are skipped with a warning. Without NORMAL the triangles are
//!   un-indexed with flat normals (and TANGENT is ignored, as glTF says). TEXCOORD_0,
//!   TEXCOORD_1, TANGENT and COLOR_0 (RGB clamped to [0, 1]; its alpha, when not all 1,
//!   becomes the mesh's vertex alpha) are kept. A primitive whose material has a normal
//!   texture but no TANGENT gets MikkTSpace tangents from the normal texture's
//!   coordinate set (`Mesh::with_generated_tangents`, glTF's rule).
//! - **Materials**: `baseColorFactor` rgb → `ambient` and `diffuse`, alpha → `alpha`;
//!   `baseColorTexture` → `diffuse_texture` (sRGB, the glTF sampler);
//!   `Lighting::CookTorrance { roughness: max(roughnessFactor, 0.01), metallic }` with
//!   `specular = 0.04` (glTF's dielectric `F₀`) and
//!   `shininess = `[`roughness_to_shininess`]`(roughness)` (used if
//!   [`ImportOptions::lighting`] selects Phong or Blinn-Phong); `emissiveFactor` →
//!   `emissive` (times `KHR_materials_emissive_strength`), `emissiveTexture` →
//!   `emissive_texture` (sRGB); `normalTexture` (with `scale`), `occlusionTexture`
//!   (with `strength`) and `metallicRoughnessTexture` → `Material::maps` (linear);
//!   every texture's `texCoord` (0 or 1; others are dropped with a warning) and
//!   `KHR_texture_transform` → its slot's `UvTransform`; `alphaMode`, `alphaCutoff`,
//!   `doubleSided`, `KHR_materials_unlit`. A primitive without the coordinate set a
//!   texture reads is drawn without that texture (a warning says so).
//! - **Images**: PNG, JPEG (baseline and progressive; grey-scale expanded, CMYK
//!   converted to RGB by the decoder) and WebP (lossy and lossless; `EXT_texture_webp`'s
//!   source is preferred over the fallback `source`), from `data:` URIs, buffer views or
//!   files (percent-decoded, inside the model's folder).
//! - **Extensions**: [`SUPPORTED_EXTENSIONS`] are implemented; a file *requiring*
//!   another is an error naming every such extension, one *using* another optionally
//!   loads with a warning per extension ([`Model::extensions_unsupported`]).
//! - **Nodes**: TRS or a decomposed matrix (skew is an error) → `Transform`;
//!   `ChildOf` the parent's entity.
//! - **Cameras** and **lights**: [`Model::cameras`] and [`Model::lights`] hold their
//!   world-space values in the rest pose; spawned, each sits on its node's entity in
//!   the node's frame (looking or shining along its local −Z), so it follows the node;
//!   light intensity is `colour · intensity · `[`KHR_LIGHT_SCALE`].

#![warn(missing_docs)]

mod accessor;
mod animation;
mod buffers;
mod error;
mod extensions;
mod framing;
mod material;
mod mesh;
mod model;
mod nodes;
mod skin;
mod spawn;
mod summary;

pub use animation::ImportedAnimation;
pub use error::{GltfError, Part};
pub use extensions::{SUPPORTED_EXTENSIONS, is_supported as is_supported_extension};
pub use framing::{
    FRAMING_MARGIN, Framing, default_pitch_degrees, frame_camera, frame_camera_with,
};
pub use material::ImportedMaterial;
pub use mesh::Primitive;
pub use model::Model;
pub use nodes::{Light, Node};
pub use skin::Skin;
pub use spawn::Spawned;
pub use summary::{Bounds, MAX_TRANSFORMED_POINTS, Summary};

use lucent_scene::{LightingModel, Shading};

/// Deepest node hierarchy imported: a node more than this many levels below its root
/// is an error. A quarter of the depth `lucent_scene::propagate_transforms` follows, so
/// the levels a scene file and `Model::spawn` add above a model always fit.
pub const MAX_NODE_DEPTH: usize = lucent_scene::MAX_DEPTH / 4;

/// Most accessor elements one import reads, over all accessors (sparse values
/// included): 2²⁵ ≈ 33.5 million. Bounds the memory a small file can make the importer
/// use (many primitives sharing one large accessor each decode it).
pub const MAX_ELEMENTS: u64 = 1 << 25;

/// Most texels all images of one file may decode to, together (2²⁷ ≈ 134 million: 512
/// MiB of RGBA8 before mipmaps), checked from each image's header before decoding, so a
/// few kilobytes of PNG headers cannot make the importer allocate gigabytes.
pub const MAX_IMPORT_TEXELS: u64 = 1 << 27;

/// Most elements of a sparse accessor without a buffer view (whose base is zeros, so
/// its size is not backed by any data): 2²⁰.
pub const MAX_UNBACKED_ELEMENTS: u64 = 1 << 20;

/// The factor from `KHR_lights_punctual` intensities (candela for point and spot
/// lights, lux for directional ones) to Lucent's `I_s`: `I_s = colour · intensity ·
/// KHR_LIGHT_SCALE`, the same for every reflection model (SPEC §6). With `1/π`, a
/// directional light of intensity π on a white Lambertian surface facing it gives
/// `I_s ρ_d = 1`, matching glTF's BRDF `ρ_d/π` times the irradiance π.
pub const KHR_LIGHT_SCALE: f32 = 1.0 / std::f32::consts::PI;

/// How glTF materials are converted.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ImportOptions {
    /// Resolve external URIs outside the model's folder (absolute paths, `..` leaving
    /// it, symlinks pointing out). Default `false`: such URIs are errors.
    pub allow_outside_folder: bool,
    /// Replace every material's reflection model: `Phong` or `BlinnPhong` use the
    /// specular 0.04 and the shininess from [`roughness_to_shininess`];
    /// `CookTorrance` (or `None`, the default) keeps glTF's metallic-roughness.
    pub lighting: Option<LightingModel>,
    /// Every material's [`Shading`] (default `None`: [`Shading::Phong`]).
    pub shading: Option<Shading>,
}

/// The Phong/Blinn-Phong exponent matching a glTF perceptual roughness: with
/// `α = roughness²`, `f = 2/α² − 2` (the Beckmann–Blinn-Phong correspondence),
/// clamped to [1, 10000]. Roughness 1 gives 1 (clamped from 0), 0.5 gives 30, 0.1
/// gives 10000 (clamped from 19998); NaN gives 1.
pub fn roughness_to_shininess(roughness: f32) -> f32 {
    let alpha = roughness * roughness;
    let f = 2.0 / (alpha * alpha) - 2.0;
    if f.is_nan() {
        1.0
    } else {
        f.clamp(1.0, 10_000.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roughness_maps_to_shininess_as_documented() {
        assert_eq!(roughness_to_shininess(1.0), 1.0);
        assert!((roughness_to_shininess(0.5) - 30.0).abs() < 1e-4);
        assert_eq!(roughness_to_shininess(0.1), 10_000.0);
        assert_eq!(roughness_to_shininess(0.0), 10_000.0);
        assert_eq!(roughness_to_shininess(f32::NAN), 1.0);
    }
}
