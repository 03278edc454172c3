//! glTF materials, textures, samplers and images → Lucent [`Material`]s and
//! [`Texture`]s.

use crate::accessor::Reader;
use crate::buffers::Source;
use crate::error::GltfError;
use crate::{ImportOptions, roughness_to_shininess};
use gltf::json;
use gltf::json::Value;
use gltf::json::texture::{MagFilter, MinFilter, WrappingMode};
use gltf::json::validation::Checked;
use lucent_scene::glam::Vec2;
use lucent_scene::glam::Vec3;
use lucent_scene::{
    AddressMode, AlphaMode, ColorSpace, Filter, Lighting, LightingModel, Material, Sampler,
    Texture, TextureSlot, UvTransform,
};
use std::collections::HashMap;
use std::sync::Arc;

/// A material as imported: the Lucent [`Material`] (its texture handles are `None`
/// here; [`crate::Model::spawn`] fills them in; its `maps` hold the UV transforms,
/// normal scale and occlusion strength) and the textures it samples.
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
    /// Index into [`crate::Model::textures`] of the normal texture (linear), if any.
    pub normal_texture: Option<usize>,
    /// Index into [`crate::Model::textures`] of the metallic-roughness texture (linear).
    pub metallic_roughness_texture: Option<usize>,
    /// Index into [`crate::Model::textures`] of the occlusion texture (linear), if any.
    pub occlusion_texture: Option<usize>,
}

impl ImportedMaterial {
    /// The model texture of each slot that has one.
    pub fn textures(&self) -> impl Iterator<Item = (TextureSlot, usize)> {
        [
            (TextureSlot::Diffuse, self.texture),
            (TextureSlot::Emissive, self.emissive_texture),
            (TextureSlot::Normal, self.normal_texture),
            (
                TextureSlot::MetallicRoughness,
                self.metallic_roughness_texture,
            ),
            (TextureSlot::Occlusion, self.occlusion_texture),
        ]
        .into_iter()
        .filter_map(|(slot, t)| t.map(|t| (slot, t)))
    }

    /// Whether `mesh` can carry the texture of `slot`: it has the slot's texture
    /// coordinate set (and, for the normal map, tangents). A primitive is drawn without
    /// the textures it cannot carry (the import warns).
    pub fn can_draw(&self, slot: TextureSlot, mesh: &lucent_scene::Mesh) -> bool {
        mesh.uv_set(self.material.maps.uv(slot).set).is_some()
            && (slot != TextureSlot::Normal || mesh.tangents().is_some())
    }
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
    /// Decoded images (width, height, RGBA8), by image index.
    images: HashMap<usize, Arc<(u32, u32, Vec<u8>)>>,
    /// Texture index by (image, sampler, colour space).
    keys: HashMap<(usize, Sampler, ColorSpace), usize>,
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
            normal_texture: None,
            metallic_roughness_texture: None,
            occlusion_texture: None,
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
        let file = self.file();
        let error = |reason: String| GltfError::Material {
            file: file.clone(),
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
        let strength = emissive_strength(m).map_err(&error)?;
        let color = Vec3::new(base[0], base[1], base[2]);
        let mut material = self.finish(
            Material {
                ambient: color,
                diffuse: color,
                emissive: Vec3::from(emissive) * strength,
                alpha: base[3],
                alpha_mode,
                two_sided: m.double_sided,
                unlit: m.extensions.as_ref().is_some_and(|e| e.unlit.is_some()),
                ..Material::default()
            },
            roughness,
            metallic,
        );
        let label = match &m.name {
            Some(name) => format!("material {i} `{name}`"),
            None => format!("material {i}"),
        };
        // (texture index, texCoord, the reference's extensions) of each slot's texture:
        // the glTF reference types differ, so a macro reads the fields they share.
        macro_rules! reference {
            ($t:expr) => {
                $t.as_ref().map(|t| {
                    (
                        t.index.value(),
                        t.tex_coord,
                        t.extensions.as_ref().map(|e| &e.others),
                    )
                })
            };
        }
        use ColorSpace::{Linear, Srgb};
        let refs = [
            (
                TextureSlot::Diffuse,
                "baseColorTexture",
                reference!(pbr.base_color_texture),
                Srgb,
            ),
            (
                TextureSlot::Emissive,
                "emissiveTexture",
                reference!(m.emissive_texture),
                Srgb,
            ),
            (
                TextureSlot::Normal,
                "normalTexture",
                reference!(m.normal_texture),
                Linear,
            ),
            (
                TextureSlot::MetallicRoughness,
                "metallicRoughnessTexture",
                reference!(pbr.metallic_roughness_texture),
                Linear,
            ),
            (
                TextureSlot::Occlusion,
                "occlusionTexture",
                reference!(m.occlusion_texture),
                Linear,
            ),
        ];
        let mut found = [None; 5];
        for (slot, what, reference, space) in refs {
            let Some((texture, tex_coord, extensions)) = reference else {
                continue;
            };
            let transform = texture_transform(tex_coord, extensions)
                .map_err(|reason| error(format!("{what}: {reason}")))?;
            if transform.set > 1 {
                self.warnings.push(format!(
                    "{label}: {what} uses TEXCOORD_{}; only TEXCOORD_0 and TEXCOORD_1 are supported; texture dropped",
                    transform.set
                ));
                continue;
            }
            material.maps.uv[slot as usize] = transform;
            found[slot as usize] = Some(self.texture(texture, space)?);
        }
        if let Some(normal) = &m.normal_texture {
            material.maps.normal_scale = normal.scale;
        }
        if let Some(occlusion) = &m.occlusion_texture {
            material.maps.occlusion_strength = occlusion.strength.0;
        }
        if found[TextureSlot::MetallicRoughness as usize].is_some()
            && material.lighting.model() != LightingModel::CookTorrance
        {
            self.warnings.push(format!(
                "{label}: metallicRoughnessTexture is read by Cook-Torrance only; ignored under the {:?} model",
                material.lighting.model()
            ));
        }
        material.validate().map_err(&error)?;
        Ok(ImportedMaterial {
            name: m.name.clone(),
            material,
            texture: found[TextureSlot::Diffuse as usize],
            emissive_texture: found[TextureSlot::Emissive as usize],
            normal_texture: found[TextureSlot::Normal as usize],
            metallic_roughness_texture: found[TextureSlot::MetallicRoughness as usize],
            occlusion_texture: found[TextureSlot::Occlusion as usize],
        })
    }

    /// The model texture for glTF texture `t` in `space`: one per distinct (image,
    /// sampler, colour space). `EXT_texture_webp`'s source is preferred over the
    /// fallback `source` (Lucent decodes WebP).
    fn texture(&mut self, t: usize, space: ColorSpace) -> Result<usize, GltfError> {
        let root = self.reader.root;
        let texture = root.textures.get(t).ok_or_else(|| GltfError::Validation {
            file: self.file(),
            message: format!("texture {t} does not exist"),
        })?;
        let webp = texture
            .extensions
            .as_ref()
            .and_then(|e| e.others.get("EXT_texture_webp"))
            .map(|e| {
                e.get("source")
                    .and_then(Value::as_u64)
                    .ok_or_else(|| GltfError::Validation {
                        file: self.file(),
                        message: format!("texture {t}: EXT_texture_webp has no integer `source`"),
                    })
            })
            .transpose()?;
        let image = match webp {
            Some(source) => usize::try_from(source).unwrap_or(usize::MAX),
            None if texture.source.value() != u32::MAX as usize => texture.source.value(),
            None => {
                let names: Vec<&String> = texture
                    .extensions
                    .as_ref()
                    .map(|e| e.others.keys().collect())
                    .unwrap_or_default();
                return Err(GltfError::Validation {
                    file: self.file(),
                    message: format!(
                        "texture {t} has no image Lucent can decode (no `source`; extensions: {names:?})"
                    ),
                });
            }
        };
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
        if let Some(&index) = self.keys.get(&(image, sampler, space)) {
            return Ok(index);
        }
        let decoded = match self.images.get(&image) {
            Some(decoded) => {
                // The same image in another colour space is another texture (and mipmap
                // chain) in memory: it counts against the texel budget again.
                let texels = self
                    .texels
                    .saturating_add(decoded.0 as u64 * decoded.1 as u64);
                if texels > crate::MAX_IMPORT_TEXELS {
                    return Err(GltfError::Image {
                        file: self.file(),
                        image,
                        reason: format!(
                            "a second colour space would bring the file's textures to {texels} texels, above the limit of {}",
                            crate::MAX_IMPORT_TEXELS
                        ),
                    });
                }
                self.texels = texels;
                decoded.clone()
            }
            None => {
                let decoded = Arc::new(self.decode(image)?);
                self.images.insert(image, decoded.clone());
                decoded
            }
        };
        let name = self.image_name(image);
        let (w, h, rgba) = &*decoded;
        let texture =
            Texture::with_color_space(&name, *w, *h, rgba.clone(), space).map_err(|e| {
                GltfError::Image {
                    file: self.file(),
                    image,
                    reason: e.to_string(),
                }
            })?;
        let index = self.textures.len();
        self.textures.push(Arc::new(texture.with_sampler(sampler)));
        self.keys.insert((image, sampler, space), index);
        Ok(index)
    }

    fn image_name(&self, i: usize) -> String {
        match self
            .reader
            .root
            .images
            .get(i)
            .and_then(|image| image.name.as_ref())
        {
            Some(name) => format!("{}/{name}", self.model_name),
            None => format!("{}/image {i}", self.model_name),
        }
    }

    fn decode(&mut self, i: usize) -> Result<(u32, u32, Vec<u8>), GltfError> {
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
        let name = self.image_name(i);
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
        lucent_scene::decode_rgba8(&name, bytes).map_err(|e| image_error(e.to_string()))
    }
}

/// `KHR_materials_emissive_strength`'s factor (1 without the extension); finite, ≥ 0.
fn emissive_strength(m: &json::Material) -> Result<f32, String> {
    let Some(extension) = m
        .extensions
        .as_ref()
        .and_then(|e| e.others.get("KHR_materials_emissive_strength"))
    else {
        return Ok(1.0);
    };
    let value = match extension.get("emissiveStrength") {
        None => 1.0,
        Some(v) => v
            .as_f64()
            .ok_or("KHR_materials_emissive_strength: emissiveStrength is not a number")?,
    };
    if !(value.is_finite() && value >= 0.0) {
        return Err(format!(
            "KHR_materials_emissive_strength: emissiveStrength {value} must be finite and ≥ 0"
        ));
    }
    Ok(value as f32)
}

/// A texture reference's coordinate set and `KHR_texture_transform` (its `texCoord`
/// overrides the reference's).
fn texture_transform(
    tex_coord: u32,
    extensions: Option<&serde_json::Map<String, Value>>,
) -> Result<UvTransform, String> {
    let set = |n: u64| u8::try_from(n).unwrap_or(u8::MAX);
    let mut transform = UvTransform {
        set: set(tex_coord as u64),
        ..UvTransform::IDENTITY
    };
    let Some(t) = extensions.and_then(|e| e.get("KHR_texture_transform")) else {
        return Ok(transform);
    };
    let pair = |name: &str, default: Vec2| -> Result<Vec2, String> {
        match t.get(name) {
            None => Ok(default),
            Some(v) => match v
                .as_array()
                .map(|a| a.iter().map(Value::as_f64).collect::<Vec<_>>())
            {
                Some(values)
                    if values.len() == 2
                        && values.iter().all(|x| x.is_some_and(f64::is_finite)) =>
                {
                    Ok(Vec2::new(
                        values[0].unwrap_or(0.0) as f32,
                        values[1].unwrap_or(0.0) as f32,
                    ))
                }
                _ => Err(format!(
                    "KHR_texture_transform: {name} must be two finite numbers"
                )),
            },
        }
    };
    transform.offset = pair("offset", Vec2::ZERO)?;
    transform.scale = pair("scale", Vec2::ONE)?;
    if let Some(r) = t.get("rotation") {
        transform.rotation = r
            .as_f64()
            .filter(|r| r.is_finite())
            .ok_or("KHR_texture_transform: rotation must be a finite number")?
            as f32;
    }
    if let Some(n) = t.get("texCoord") {
        transform.set = set(n
            .as_u64()
            .ok_or("KHR_texture_transform: texCoord must be a non-negative integer")?);
    }
    Ok(transform)
}
