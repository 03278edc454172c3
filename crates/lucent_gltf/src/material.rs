//! glTF materials, textures, samplers and images → Lucent [`Material`]s and
//! [`Texture`]s.

use crate::accessor::Reader;
use crate::buffers::Source;
use crate::error::GltfError;
use crate::{ImportOptions, roughness_to_shininess};
use gltf::json;
use gltf::json::texture::{MagFilter, MinFilter, WrappingMode};
use gltf::json::validation::Checked;
use lucent_scene::glam::Vec3;
use lucent_scene::{
    AddressMode, AlphaMode, ColorSpace, Filter, Lighting, LightingModel, Material, Sampler, Texture,
};
use std::collections::HashMap;
use std::sync::Arc;

/// A material as imported: the Lucent [`Material`] (its `diffuse_texture` and
/// `emissive_texture` are `None` here; [`crate::Model::spawn`] fills them in) and the
/// textures it samples.
#[derive(Clone, Debug, PartialEq)]
pub struct ImportedMaterial {
    /// The glTF name; `None` for unnamed materials and for the glTF default material.
    pub name: Option<String>,
    /// The Lucent material (no texture handles yet).
    pub material: Material,
    /// Index into [`crate::Model::textures`] of the base colour texture, if any.
    pub texture: Option<usize>,
    /// Index into [`crate::Model::textures`] of the emissive texture, if any.
    pub emissive_texture: Option<usize>,
}

/// The converted materials (the glTF default material last) and the textures they use.
pub(crate) struct Materials {
    pub materials: Vec<ImportedMaterial>,
    pub textures: Vec<Arc<Texture>>,
}

fn address(mode: &Checked<WrappingMode>) -> AddressMode {
    match mode {
        Checked::Valid(WrappingMode::ClampToEdge) => AddressMode::ClampToEdge,
        Checked::Valid(WrappingMode::MirroredRepeat) => AddressMode::MirroredRepeat,
        // REPEAT, and (unreachable after validation) an invalid value.
        _ => AddressMode::Repeat,
    }
}

/// glTF sampler → Lucent [`Sampler`]. An absent `magFilter` is linear; an absent
/// `minFilter` is linear with linear mipmaps (trilinear); the `*_MIPMAP_*` minification
/// filters set both the in-level and the between-level filter.
pub(crate) fn sampler(json: Option<&json::texture::Sampler>) -> Sampler {
    let Some(s) = json else {
        return Sampler::default();
    };
    let mag_filter = match s.mag_filter {
        Some(Checked::Valid(MagFilter::Nearest)) => Filter::Nearest,
        _ => Filter::Linear,
    };
    use Filter::{Linear, Nearest};
    let (min_filter, mipmap_filter) = match s.min_filter {
        Some(Checked::Valid(MinFilter::Nearest)) => (Nearest, None),
        Some(Checked::Valid(MinFilter::Linear)) => (Linear, None),
        Some(Checked::Valid(MinFilter::NearestMipmapNearest)) => (Nearest, Some(Nearest)),
        Some(Checked::Valid(MinFilter::LinearMipmapNearest)) => (Linear, Some(Nearest)),
        Some(Checked::Valid(MinFilter::NearestMipmapLinear)) => (Nearest, Some(Linear)),
        Some(Checked::Valid(MinFilter::LinearMipmapLinear)) | None | Some(Checked::Invalid) => {
            (Linear, Some(Linear))
        }
    };
    Sampler {
        address_u: address(&s.wrap_s),
        address_v: address(&s.wrap_t),
        mag_filter,
        min_filter,
        mipmap_filter,
    }
}

/// Converts every material, decoding the images their base colour textures use.
pub(crate) struct Converter<'r, 'a> {
    pub reader: &'r Reader<'a>,
    pub source: &'r Source<'a>,
    pub options: &'r ImportOptions,
    pub model_name: &'r str,
    pub warnings: &'r mut Vec<String>,
    /// Decoded images (sRGB), by image index.
    images: HashMap<usize, Texture>,
    /// Texture index by (image, sampler).
    keys: HashMap<(usize, Sampler), usize>,
    textures: Vec<Arc<Texture>>,
    /// Texels of the images decoded so far (against [`crate::MAX_IMPORT_TEXELS`]).
    texels: u64,
}

fn unit(values: &[f32]) -> bool {
    values.iter().all(|v| (0.0..=1.0).contains(v))
}

impl<'r, 'a> Converter<'r, 'a> {
    pub fn new(
        reader: &'r Reader<'a>,
        source: &'r Source<'a>,
        options: &'r ImportOptions,
        model_name: &'r str,
        warnings: &'r mut Vec<String>,
    ) -> Self {
        Self {
            reader,
            source,
            options,
            model_name,
            warnings,
            images: HashMap::new(),
            keys: HashMap::new(),
            textures: Vec::new(),
            texels: 0,
        }
    }

    fn file(&self) -> String {
        self.reader.file.to_owned()
    }

    /// Every glTF material, then the glTF default material (base colour 1, metallic 1,
    /// roughness 1), for primitives without one.
    pub fn convert(mut self) -> Result<Materials, GltfError> {
        let root = self.reader.root;
        let mut materials = Vec::with_capacity(root.materials.len() + 1);
        for (i, m) in root.materials.iter().enumerate() {
            materials.push(self.material(i, m)?);
        }
        let default = self.finish(
            Material {
                ambient: Vec3::ONE,
                diffuse: Vec3::ONE,
                ..Material::default()
            },
            1.0,
            1.0,
        );
        materials.push(ImportedMaterial {
            name: None,
            material: default,
            texture: None,
            emissive_texture: None,
        });
        Ok(Materials {
            materials,
            textures: self.textures,
        })
    }

    /// Sets the reflection model (Cook-Torrance with glTF's dielectric `F₀ = 0.04`, or
    /// the override), shininess and shading.
    fn finish(&self, mut material: Material, roughness: f32, metallic: f32) -> Material {
        let roughness = roughness.max(0.01);
        material.specular = Vec3::splat(0.04);
        material.shininess = roughness_to_shininess(roughness);
        material.lighting = match self.options.lighting {
            Some(LightingModel::Phong) => Lighting::Phong,
            Some(LightingModel::BlinnPhong) => Lighting::BlinnPhong,
            Some(LightingModel::CookTorrance) | None => Lighting::CookTorrance {
                roughness,
                metallic,
            },
        };
        material.shading = self.options.shading.unwrap_or_default();
        material
    }

    fn material(&mut self, i: usize, m: &json::Material) -> Result<ImportedMaterial, GltfError> {
        let error = |reason: String| GltfError::Material {
            file: self.file(),
            material: i,
            name: m.name.clone(),
            reason,
        };
        let pbr = &m.pbr_metallic_roughness;
        let base = pbr.base_color_factor.0;
        let (metallic, roughness) = (pbr.metallic_factor.0, pbr.roughness_factor.0);
        let emissive = m.emissive_factor.0;
        for (what, values) in [
            ("baseColorFactor", &base[..]),
            ("metallicFactor", &[metallic][..]),
            ("roughnessFactor", &[roughness][..]),
            ("emissiveFactor", &emissive[..]),
        ] {
            if !unit(values) {
                return Err(error(format!("{what} {values:?} must lie in [0, 1]")));
            }
        }
        let alpha_mode = match m.alpha_mode {
            Checked::Valid(json::material::AlphaMode::Opaque) => AlphaMode::Opaque,
            Checked::Valid(json::material::AlphaMode::Blend) => AlphaMode::Blend,
            Checked::Valid(json::material::AlphaMode::Mask) => {
                AlphaMode::Mask(m.alpha_cutoff.map_or(0.5, |c| c.0))
            }
            Checked::Invalid => return Err(error("invalid alphaMode".to_owned())),
        };
        let color = Vec3::new(base[0], base[1], base[2]);
        let material = self.finish(
            Material {
                ambient: color,
                diffuse: color,
                emissive: Vec3::from(emissive),
                alpha: base[3],
                alpha_mode,
                two_sided: m.double_sided,
                unlit: m.extensions.as_ref().is_some_and(|e| e.unlit.is_some()),
                ..Material::default()
            },
            roughness,
            metallic,
        );
        material.validate().map_err(error)?;
        let label = match &m.name {
            Some(name) => format!("material {i} `{name}`"),
            None => format!("material {i}"),
        };
        for (what, present) in [
            (
                "metallicRoughnessTexture",
                pbr.metallic_roughness_texture.is_some(),
            ),
            ("normalTexture", m.normal_texture.is_some()),
            ("occlusionTexture", m.occlusion_texture.is_some()),
        ] {
            if present {
                self.warnings
                    .push(format!("{label}: {what} not supported; ignored"));
            }
        }
        let texture =
            self.texture_info(&label, "baseColorTexture", pbr.base_color_texture.as_ref())?;
        let emissive_texture =
            self.texture_info(&label, "emissiveTexture", m.emissive_texture.as_ref())?;
        Ok(ImportedMaterial {
            name: m.name.clone(),
            material,
            texture,
            emissive_texture,
        })
    }

    /// The model texture of a material's texture reference (both kinds are sRGB);
    /// `None` (with a warning) for coordinate sets other than TEXCOORD_0.
    fn texture_info(
        &mut self,
        label: &str,
        what: &str,
        info: Option<&json::texture::Info>,
    ) -> Result<Option<usize>, GltfError> {
        match info {
            Some(info) if info.tex_coord != 0 => {
                self.warnings.push(format!(
                    "{label}: {what} uses TEXCOORD_{}; only TEXCOORD_0 is supported; texture dropped",
                    info.tex_coord
                ));
                Ok(None)
            }
            Some(info) => Ok(Some(self.texture(info.index.value())?)),
            None => Ok(None),
        }
    }

    /// The model texture for glTF texture `t`: one per distinct (image, sampler).
    fn texture(&mut self, t: usize) -> Result<usize, GltfError> {
        let root = self.reader.root;
        let texture = root.textures.get(t).ok_or_else(|| GltfError::Validation {
            file: self.file(),
            message: format!("texture {t} does not exist"),
        })?;
        let image = texture.source.value();
        let sampler_json = match texture.sampler {
            Some(s) => Some(
                root.samplers
                    .get(s.value())
                    .ok_or_else(|| GltfError::Validation {
                        file: self.file(),
                        message: format!("texture {t}: sampler {} does not exist", s.value()),
                    })?,
            ),
            None => None,
        };
        let sampler = sampler(sampler_json);
        if let Some(&index) = self.keys.get(&(image, sampler)) {
            return Ok(index);
        }
        if !self.images.contains_key(&image) {
            let decoded = self.decode(image)?;
            self.images.insert(image, decoded);
        }
        let decoded = self
            .images
            .get(&image)
            .cloned()
            .ok_or_else(|| GltfError::Image {
                file: self.file(),
                image,
                reason: "not decoded".to_owned(),
            })?;
        let index = self.textures.len();
        self.textures.push(Arc::new(decoded.with_sampler(sampler)));
        self.keys.insert((image, sampler), index);
        Ok(index)
    }

    fn decode(&mut self, i: usize) -> Result<Texture, GltfError> {
        let root = self.reader.root;
        let image = root.images.get(i).ok_or_else(|| GltfError::Validation {
            file: self.file(),
            message: format!("image {i} does not exist"),
        })?;
        let owned;
        let bytes: &[u8] = match (&image.buffer_view, &image.uri) {
            (Some(view), _) => self.reader.view(view.value())?.0,
            (None, Some(uri)) => {
                owned = self.source.image_uri(i, uri)?;
                &owned
            }
            (None, None) => {
                return Err(GltfError::Image {
                    file: self.file(),
                    image: i,
                    reason: "has neither uri nor bufferView".to_owned(),
                });
            }
        };
        let name = match &image.name {
            Some(name) => format!("{}/{name}", self.model_name),
            None => format!("{}/image {i}", self.model_name),
        };
        let file = self.file();
        let image_error = |reason: String| GltfError::Image {
            file: file.clone(),
            image: i,
            reason,
        };
        // Every image of the file shares one texel budget, checked from the headers
        // before anything is decoded.
        let (w, h) =
            lucent_scene::image_dimensions(&name, bytes).map_err(|e| image_error(e.to_string()))?;
        let texels = self.texels.saturating_add(w as u64 * h as u64);
        if texels > crate::MAX_IMPORT_TEXELS {
            return Err(image_error(format!(
                "{w}×{h} would bring the file's images to {texels} texels, above the limit of {}",
                crate::MAX_IMPORT_TEXELS
            )));
        }
        self.texels = texels;
        lucent_scene::decode_image(&name, bytes, ColorSpace::Srgb)
            .map_err(|e| image_error(e.to_string()))
    }
}
