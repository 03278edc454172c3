//! Typed pipeline variants and the cache that builds each one on first use.
//!
//! A [`PipelineKey`] names everything that makes two pipelines differ. Variants are
//! chosen by WGSL entry point (never by editing shader text), and a pipeline is built
//! only when a visible entity needs it: a scene without flat materials never compiles
//! the flat pipeline.

use crate::pipeline_state::{Layouts, build_pipeline};
use lucent_scene::{AlphaMode, LightingModel, Material, OutputEncoding, Shading};
use std::collections::HashMap;

/// The WGSL source of the lit shader: `shaders/lit.wgsl`, then `lit_deform.wgsl`
/// (skinning, morph targets) and `lit_oit.wgsl` (depth peeling, weighted blending).
pub const LIT_WGSL: &str = concat!(
    include_str!("../../../shaders/lit.wgsl"),
    "\n",
    include_str!("../../../shaders/lit_deform.wgsl"),
    "\n",
    include_str!("../../../shaders/lit_oit.wgsl"),
);

/// Colour target format by default: linear 8-bit, no sRGB encoding (SPEC §1).
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// The colour target format for a camera's output encoding: `Rgba8Unorm`, or
/// `Rgba8UnormSrgb` for [`OutputEncoding::Srgb`] (blending on linear values, each
/// write encoded with the sRGB transfer function; SPEC §6).
pub fn color_format(output: OutputEncoding) -> wgpu::TextureFormat {
    match output {
        OutputEncoding::Linear => COLOR_FORMAT,
        OutputEncoding::Srgb => wgpu::TextureFormat::Rgba8UnormSrgb,
    }
}

/// How a pipeline treats alpha: the pipeline-key axis of [`AlphaMode`] (the cutoff of
/// `Mask` travels in the material buffer, so every cutoff shares a pipeline).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Alpha {
    /// Writes alpha 1 and depth; no discard, so early depth testing stays possible.
    Opaque,
    /// Discards fragments whose alpha is below the material's cutoff; the rest opaque.
    Mask,
    /// Blends `α·src + (1 − α)·dst` and does not write depth.
    Blend,
    /// Blends `src + (1 − α)·dst` (premultiplied colour), no depth writes.
    Premultiplied,
    /// Blends `α·src + dst`, no depth writes.
    Add,
    /// Blends `src·dst`, no depth writes.
    Multiply,
}

impl Alpha {
    /// The pipeline axis of a material's alpha mode.
    pub fn of(mode: AlphaMode) -> Alpha {
        match mode {
            AlphaMode::Opaque => Alpha::Opaque,
            AlphaMode::Mask(_) => Alpha::Mask,
            AlphaMode::Blend => Alpha::Blend,
            AlphaMode::Premultiplied => Alpha::Premultiplied,
            AlphaMode::Add => Alpha::Add,
            AlphaMode::Multiply => Alpha::Multiply,
        }
    }

    /// Whether the pipeline blends (the transparent phase: depth test, no writes).
    pub fn is_blended(self) -> bool {
        !matches!(self, Alpha::Opaque | Alpha::Mask)
    }
}
/// Depth target format: 32-bit float, used reversed-Z (1 at the near plane).
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// Which faces a pipeline rasterises.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Faces {
    /// Front faces only (back faces culled): one-sided materials.
    Front,
    /// Back faces only: the first of the two draws of a two-sided transparent mesh.
    Back,
    /// Both faces in one draw: two-sided opaque materials.
    Both,
}

impl Faces {
    /// Every variant.
    pub const ALL: [Faces; 3] = [Faces::Front, Faces::Back, Faces::Both];

    pub(crate) fn cull_mode(self) -> Option<wgpu::Face> {
        match self {
            Faces::Front => Some(wgpu::Face::Back),
            Faces::Back => Some(wgpu::Face::Front),
            Faces::Both => None,
        }
    }

    /// Whether back faces may be drawn, so the shader must light them (`TWO_SIDED`).
    pub fn two_sided(self) -> bool {
        self != Faces::Front
    }
}

/// Which kinds of light the frame has. A kind that is absent is compiled out of the
/// shader (override constants `HAS_POINT`, `HAS_DIRECTIONAL`, `HAS_SPOT`), so it costs
/// nothing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct LightKinds {
    /// At least one point light.
    pub point: bool,
    /// At least one directional light.
    pub directional: bool,
    /// At least one spot light.
    pub spot: bool,
}

impl LightKinds {
    /// No light at all (the key of unlit pipelines).
    pub const NONE: LightKinds = LightKinds {
        point: false,
        directional: false,
        spot: false,
    };

    /// All eight combinations.
    pub fn all() -> impl Iterator<Item = LightKinds> {
        (0..8u8).map(|bits| LightKinds {
            point: bits & 1 != 0,
            directional: bits & 2 != 0,
            spot: bits & 4 != 0,
        })
    }
}

/// Which pass of the frame a pipeline draws in (see `TransparencyMode`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Pass {
    /// The opaque pass, and the transparent pass of the sorting modes.
    #[default]
    Main,
    /// Depth peeling: finds a layer's depth (no colour); `first` has no previous layer.
    PeelDepth {
        /// The first layer (no previous-layer test).
        first: bool,
    },
    /// Depth peeling: blends the fragments at a layer's depth into the target.
    PeelColor,
    /// Weighted blended OIT: accumulates into its two targets.
    WeightedAccum,
}

/// Everything that distinguishes one render pipeline from another. Ordered so that
/// sorting draws by key groups them by pipeline.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct PipelineKey {
    /// Where the equation is evaluated (entry points).
    pub shading: Shading,
    /// The reflection model (`LIGHTING`).
    pub lighting: LightingModel,
    /// Unlit pipelines output `ρ_d` and ignore `lighting` and `lights`.
    pub unlit: bool,
    /// The light kinds compiled in.
    pub lights: LightKinds,
    /// Samples the material's diffuse texture (`TEXTURED`).
    pub textured: bool,
    /// Samples the material's emissive texture (`EMISSIVE_TEXTURED`).
    pub emissive_textured: bool,
    /// Evaluates a specular term (`SPECULAR`): false for unlit materials and for
    /// Phong and Blinn-Phong materials with `ρ_sp = 0`, whose specular term is exactly 0.
    /// Cook-Torrance always has one (its Fresnel term is non-zero even for `F₀ = 0`).
    pub specular: bool,
    /// Opaque, alpha-tested or blended (`ALPHA`).
    pub alpha: Alpha,
    /// Which faces are rasterised (cull mode, `TWO_SIDED`).
    pub faces: Faces,
    /// Skinned by joint matrices (`SKINNED`, the `*_deformed` entry points).
    pub skinned: bool,
    /// Morphed by weighted targets (`MORPHED`, the `*_deformed` entry points).
    pub morphed: bool,
    /// The pass it draws in.
    pub pass: Pass,
}

impl PipelineKey {
    /// A key for the given material axes. Keys are canonical: unlit keys have no light
    /// kinds, the Phong model and no specular term, and Cook-Torrance keys always have
    /// a specular term, so materials that draw alike share one pipeline.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        shading: Shading,
        lighting: LightingModel,
        unlit: bool,
        lights: LightKinds,
        textured: bool,
        emissive_textured: bool,
        specular: bool,
        alpha: Alpha,
        faces: Faces,
    ) -> Self {
        let (lighting, lights, specular) = if unlit {
            (LightingModel::Phong, LightKinds::NONE, false)
        } else {
            (
                lighting,
                lights,
                specular || lighting == LightingModel::CookTorrance,
            )
        };
        Self {
            shading,
            lighting,
            unlit,
            lights,
            textured,
            emissive_textured,
            specular,
            alpha,
            faces,
            skinned: false,
            morphed: false,
            pass: Pass::Main,
        }
    }

    /// This key in `pass`. Depth peeling's depth passes write no colour, so their
    /// keys keep only what places a vertex (shading — the vertex stream —, faces,
    /// deformation): every material shares one depth pipeline.
    pub fn in_pass(mut self, pass: Pass) -> Self {
        self.pass = pass;
        if let Pass::PeelDepth { .. } = pass {
            self.lighting = LightingModel::Phong;
            self.unlit = true;
            self.lights = LightKinds::NONE;
            self.textured = false;
            self.emissive_textured = false;
            self.specular = false;
            self.alpha = Alpha::Blend;
        }
        self
    }

    /// This key, skinned and/or morphed (see `lucent_scene::deform`).
    pub fn with_deform(mut self, skinned: bool, morphed: bool) -> Self {
        self.skinned = skinned;
        self.morphed = morphed;
        self
    }

    /// Whether the key draws through the `*_deformed` entry points (group 3 bound).
    pub fn deformed(&self) -> bool {
        self.skinned || self.morphed
    }

    /// The key that draws `material` with the frame's light kinds, as `alpha` and `faces`.
    pub fn for_material(
        material: &Material,
        lights: LightKinds,
        alpha: Alpha,
        faces: Faces,
    ) -> Self {
        Self::new(
            material.shading,
            material.lighting.model(),
            material.unlit,
            lights,
            material.diffuse_texture.is_some(),
            material.emissive_texture.is_some(),
            material.specular != glam::Vec3::ZERO,
            alpha,
            faces,
        )
    }

    /// Every distinct key the renderer can ask for (naga validates each in a CPU test).
    pub fn all() -> impl Iterator<Item = PipelineKey> {
        crate::pipeline_state::all_keys().into_iter()
    }

    /// The (vertex, fragment) entry points of `lit.wgsl` for this key.
    pub fn entry_points(&self) -> (&'static str, &'static str) {
        let vs = match (self.shading, self.deformed()) {
            (Shading::Flat, false) => "vs_flat",
            (Shading::Gouraud, false) => "vs_gouraud",
            (Shading::Phong, false) => "vs_phong",
            (Shading::Flat, true) => "vs_flat_deformed",
            (Shading::Gouraud, true) => "vs_gouraud_deformed",
            (Shading::Phong, true) => "vs_phong_deformed",
        };
        let fs = match (self.pass, self.shading) {
            (Pass::PeelDepth { first: true }, _) => "fs_peel_first",
            (Pass::PeelDepth { first: false }, _) => "fs_peel",
            (Pass::WeightedAccum, Shading::Flat) => "fs_flat_weighted",
            (Pass::WeightedAccum, Shading::Gouraud) => "fs_gouraud_weighted",
            (Pass::WeightedAccum, Shading::Phong) => "fs_phong_weighted",
            (_, Shading::Flat) => "fs_flat",
            (_, Shading::Gouraud) => "fs_gouraud",
            (_, Shading::Phong) => "fs_phong",
        };
        (vs, fs)
    }

    /// The pipeline-overridable constants of `lit.wgsl` for this key.
    pub fn constants(&self) -> [(&'static str, f64); 13] {
        let flag = |b: bool| if b { 1.0 } else { 0.0 };
        [
            ("TWO_SIDED", flag(self.faces.two_sided())),
            ("HAS_POINT", flag(self.lights.point)),
            ("HAS_DIRECTIONAL", flag(self.lights.directional)),
            ("HAS_SPOT", flag(self.lights.spot)),
            (
                "LIGHTING",
                match self.lighting {
                    LightingModel::Phong => 0.0,
                    LightingModel::BlinnPhong => 1.0,
                    LightingModel::CookTorrance => 2.0,
                },
            ),
            ("UNLIT", flag(self.unlit)),
            ("TEXTURED", flag(self.textured)),
            ("EMISSIVE_TEXTURED", flag(self.emissive_textured)),
            ("SPECULAR", flag(self.specular)),
            ("SKINNED", flag(self.skinned)),
            ("MORPHED", flag(self.morphed)),
            ("PREMULTIPLIED", flag(self.alpha == Alpha::Premultiplied)),
            (
                "ALPHA",
                match self.alpha {
                    Alpha::Opaque => 0.0,
                    Alpha::Mask => 1.0,
                    // The fragment writes (colour, α) for every blend function.
                    Alpha::Blend | Alpha::Premultiplied | Alpha::Add | Alpha::Multiply => 2.0,
                },
            ),
        ]
    }

    pub(crate) fn label(&self) -> String {
        format!(
            "lit/{}/{:?}/unlit={}/{:?}/textured={}/emissive_textured={}/specular={}/{:?}/{:?}/skinned={}/morphed={}/{:?}",
            self.shading.name(),
            self.lighting,
            self.unlit,
            self.lights,
            self.textured,
            self.emissive_textured,
            self.specular,
            self.alpha,
            self.faces,
            self.skinned,
            self.morphed,
            self.pass
        )
    }
}

/// Builds pipelines on demand and keeps them; holds the layouts they share.
pub struct PipelineCache {
    module: wgpu::ShaderModule,
    pub(crate) frame_layout: wgpu::BindGroupLayout,
    pub(crate) instance_layout: wgpu::BindGroupLayout,
    pub(crate) texture_layout: wgpu::BindGroupLayout,
    /// Group 3 of deformed pipelines: a mesh's deformation data.
    pub(crate) deform_layout: wgpu::BindGroupLayout,
    /// Group 4 of depth peeling's depth passes: the opaque depth and the previous layer.
    pub(crate) peel_layout: wgpu::BindGroupLayout,
    layout: wgpu::PipelineLayout,
    deformed_layout: wgpu::PipelineLayout,
    peel_pipeline_layout: wgpu::PipelineLayout,
    peel_deformed_layout: wgpu::PipelineLayout,
    /// By target format and key: switching a camera's output encoding back and forth
    /// builds each pipeline once per format.
    pipelines: HashMap<(wgpu::TextureFormat, u32, PipelineKey), wgpu::RenderPipeline>,
    format: wgpu::TextureFormat,
    /// Samples per pixel of the target the pipelines draw into.
    samples: u32,
}

impl PipelineCache {
    /// Compiles `lit.wgsl` and creates the bind-group layouts; builds no pipeline yet.
    pub fn new(device: &wgpu::Device) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("lit.wgsl"),
            source: wgpu::ShaderSource::Wgsl(LIT_WGSL.into()),
        });
        let frame_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("frame"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Storage { read_only: true },
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
            ],
        });
        // Instances and the draw list are read per vertex, materials also per fragment.
        let storage = |binding, visibility| wgpu::BindGroupLayoutEntry {
            binding,
            visibility,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only: true },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let instance_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("instances"),
            entries: &[
                storage(0, wgpu::ShaderStages::VERTEX),
                storage(1, wgpu::ShaderStages::VERTEX_FRAGMENT),
                storage(2, wgpu::ShaderStages::VERTEX),
                storage(3, wgpu::ShaderStages::VERTEX),
            ],
        });
        let deform_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("deform"),
            entries: &[
                storage(0, wgpu::ShaderStages::VERTEX),
                storage(1, wgpu::ShaderStages::VERTEX),
                storage(2, wgpu::ShaderStages::VERTEX),
            ],
        });
        // Diffuse texture and sampler, emissive texture and sampler.
        let texture = |binding| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: true },
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: false,
            },
            count: None,
        };
        let sampler = |binding| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
            count: None,
        };
        let texture_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("textures"),
            entries: &[texture(0), sampler(1), texture(2), sampler(3)],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("lit"),
            bind_group_layouts: &[
                Some(&frame_layout),
                Some(&instance_layout),
                Some(&texture_layout),
            ],
            immediate_size: 0,
        });
        let deformed_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("lit/deformed"),
            bind_group_layouts: &[
                Some(&frame_layout),
                Some(&instance_layout),
                Some(&texture_layout),
                Some(&deform_layout),
            ],
            immediate_size: 0,
        });
        // Depth targets read as unfilterable floats: GLSL has no `textureLoad` of a
        // depth texture.
        let depth_texture = |binding| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: false },
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: false,
            },
            count: None,
        };
        let peel_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("peel"),
            entries: &[depth_texture(0), depth_texture(1)],
        });
        let peel_layouts = |deform: Option<&wgpu::BindGroupLayout>, label| {
            device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(label),
                bind_group_layouts: &[
                    Some(&frame_layout),
                    Some(&instance_layout),
                    Some(&texture_layout),
                    deform,
                    Some(&peel_layout),
                ],
                immediate_size: 0,
            })
        };
        let peel_pipeline_layout = peel_layouts(None, "lit/peel");
        let peel_deformed_layout = peel_layouts(Some(&deform_layout), "lit/peel/deformed");
        Self {
            module,
            frame_layout,
            instance_layout,
            texture_layout,
            deform_layout,
            peel_layout,
            layout,
            deformed_layout,
            peel_pipeline_layout,
            peel_deformed_layout,
            pipelines: HashMap::new(),
            format: COLOR_FORMAT,
            samples: 1,
        }
    }

    /// Makes [`PipelineCache::ensure`] and [`PipelineCache::built`] use pipelines that
    /// draw into `format` with `samples` per pixel (a camera switched its output
    /// encoding or multisampling); those built for others are kept. Returns whether it
    /// changed.
    pub fn set_color_format(&mut self, format: wgpu::TextureFormat, samples: u32) -> bool {
        if self.format == format && self.samples == samples {
            return false;
        }
        self.format = format;
        self.samples = samples;
        true
    }

    /// Builds the pipeline for `key` unless it exists; returns whether it was built now.
    pub fn ensure(&mut self, device: &wgpu::Device, key: PipelineKey) -> bool {
        if self
            .pipelines
            .contains_key(&(self.format, self.samples, key))
        {
            return false;
        }
        let layouts = Layouts {
            lit: &self.layout,
            deformed: &self.deformed_layout,
            peel: &self.peel_pipeline_layout,
            peel_deformed: &self.peel_deformed_layout,
        };
        let pipeline = build_pipeline(
            device,
            &self.module,
            &layouts,
            key,
            self.format,
            self.samples,
        );
        self.pipelines
            .insert((self.format, self.samples, key), pipeline);
        true
    }

    /// The pipeline for `key` if it has been built.
    pub fn built(&self, key: PipelineKey) -> Option<&wgpu::RenderPipeline> {
        self.pipelines.get(&(self.format, self.samples, key))
    }

    /// The keys of the pipelines built so far for the current target format, sorted.
    pub fn keys(&self) -> Vec<PipelineKey> {
        let mut keys: Vec<PipelineKey> = self
            .pipelines
            .keys()
            .filter(|(format, samples, _)| *format == self.format && *samples == self.samples)
            .map(|(_, _, key)| *key)
            .collect();
        keys.sort();
        keys
    }

    /// How many pipelines have been built so far, for every format.
    pub fn built_count(&self) -> usize {
        self.pipelines.len()
    }
}
