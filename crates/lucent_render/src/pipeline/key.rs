//! [`PipelineKey`]: everything that makes two render pipelines differ, as typed axes.
//!
//! Variants are chosen by WGSL entry point and override constants (never by editing
//! shader text); [`PipelineKey::entry_points`] and [`PipelineKey::constants`] say which.

use lucent_scene::{AlphaMode, LightingModel, Material, Shading};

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

    /// Whether the blend is the "over" operator, whose result depends on the order of
    /// the draws (`Blend`, `Premultiplied`): what weighted blending approximates. `Add`
    /// and `Multiply` commute, so any order gives the same image.
    pub fn is_order_dependent(self) -> bool {
        match self {
            Alpha::Blend => AlphaMode::Blend.is_order_dependent(),
            Alpha::Premultiplied => AlphaMode::Premultiplied.is_order_dependent(),
            _ => false,
        }
    }
}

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
    /// At least one light with shadows (the `SHADOWS` axis of receiving keys; never in
    /// a key's own `lights`).
    pub shadows: bool,
}

impl LightKinds {
    /// No light at all (the key of unlit pipelines).
    pub const NONE: LightKinds = LightKinds {
        point: false,
        directional: false,
        spot: false,
        shadows: false,
    };

    /// All eight combinations of the kinds (without shadows).
    pub fn all() -> impl Iterator<Item = LightKinds> {
        (0..8u8).map(|bits| LightKinds {
            point: bits & 1 != 0,
            directional: bits & 2 != 0,
            spot: bits & 4 != 0,
            shadows: false,
        })
    }
}

/// Which variant of a material's draw a pipeline is: the ordinary draw, or one of the
/// draws an order-independent transparency technique makes of it (see
/// `TransparencyMode`). Not a render pass: depth peeling's K layers all use the same
/// few variants.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum DrawVariant {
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
    /// The shadow pass: a caster's depth into a shadow map (SPEC §9), both faces, no
    /// colour; `Mask` casters discard by their cutoff.
    Shadow,
    /// The shadow pass of translucent casters: their transmittance (`1 − α`, or the
    /// colour for `Multiply`) multiplied into a transmittance map, depth tested against
    /// the opaque casters' map, not written.
    ShadowTransmit,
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
    /// The material has surface maps or UV transforms (`MAPS`, the `*_maps` vertex
    /// entry points and the second vertex buffer; see `lucent_scene::SurfaceMaps`).
    pub maps: bool,
    /// The variant of the draw (ordinary, or an order-independent technique's).
    pub variant: DrawVariant,
    /// Receives shadows (`SHADOWS`): the frame has lights with shadows and the entity
    /// is not `receives_shadows: false` (SPEC §9).
    pub shadows: bool,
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
            maps: false,
            variant: DrawVariant::Main,
            shadows: false,
        }
    }

    /// This key as `variant`. Depth peeling's depth draws write no colour, so their
    /// keys keep only what places a vertex (shading — the vertex stream —, faces,
    /// deformation): every material shares one depth pipeline.
    pub fn in_variant(mut self, variant: DrawVariant) -> Self {
        self.variant = variant;
        if let DrawVariant::PeelDepth { .. } = variant {
            self.lighting = LightingModel::Phong;
            self.unlit = true;
            self.lights = LightKinds::NONE;
            self.textured = false;
            self.emissive_textured = false;
            self.specular = false;
            self.alpha = Alpha::Blend;
            self.maps = false;
            self.shadows = false;
        }
        if variant == DrawVariant::ShadowTransmit {
            // What places a vertex and what the transmittance reads (alpha or colour).
            self.shading = Shading::Phong;
            self.lighting = LightingModel::Phong;
            self.unlit = true;
            self.lights = LightKinds::NONE;
            self.emissive_textured = false;
            self.specular = false;
            self.alpha = if self.alpha == Alpha::Multiply {
                Alpha::Multiply
            } else {
                Alpha::Blend
            };
            self.maps = self.textured && self.maps;
            self.faces = Faces::Both;
            self.shadows = false;
        }
        if variant == DrawVariant::Shadow {
            // Only what places a vertex and what a Mask caster's cut-out reads.
            let mask = self.alpha == Alpha::Mask;
            self.shading = Shading::Phong;
            self.lighting = LightingModel::Phong;
            self.unlit = true;
            self.lights = LightKinds::NONE;
            self.textured = mask && self.textured;
            self.emissive_textured = false;
            self.specular = false;
            self.alpha = if mask { Alpha::Mask } else { Alpha::Opaque };
            self.maps = self.textured && self.maps;
            // Both faces, or the back faces only of a closed caster (an entity's own
            // key is never `Back`; the shadow pass sets it).
            if self.faces != Faces::Back {
                self.faces = Faces::Both;
            }
            self.shadows = false;
        }
        self
    }

    /// This key receiving shadows or not (unlit keys never do: `V` does not apply).
    pub fn with_shadows(mut self, shadows: bool) -> Self {
        self.shadows = shadows && !self.unlit;
        self
    }

    /// This key, skinned and/or morphed (see `lucent_scene::deform`).
    pub fn with_deform(mut self, skinned: bool, morphed: bool) -> Self {
        self.skinned = skinned;
        self.morphed = morphed;
        self
    }

    /// This key with or without the surface-maps path.
    pub fn with_maps(mut self, maps: bool) -> Self {
        self.maps = maps;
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
        .with_maps(material.maps.is_extended())
    }

    /// The (vertex, fragment) entry points of `lit.wgsl` for this key.
    pub fn entry_points(&self) -> (&'static str, &'static str) {
        if let DrawVariant::Shadow | DrawVariant::ShadowTransmit = self.variant {
            let vs = match (self.deformed(), self.maps) {
                (false, false) => "vs_shadow",
                (false, true) => "vs_shadow_maps",
                (true, false) => "vs_shadow_deformed",
                (true, true) => "vs_shadow_deformed_maps",
            };
            let fs = if self.variant == DrawVariant::Shadow {
                "fs_shadow_mask"
            } else {
                "fs_shadow_transmit"
            };
            return (vs, fs);
        }
        // Flat and Gouraud receivers draw through entry points of their own, which
        // carry each shadowed light's share (lit_flat_gouraud.wgsl).
        let shadowed = self.shadows && self.shading != Shading::Phong;
        let vs = match (self.shading, self.deformed(), self.maps, shadowed) {
            (Shading::Flat, false, false, false) => "vs_flat",
            (Shading::Gouraud, false, false, false) => "vs_gouraud",
            (Shading::Phong, false, false, _) => "vs_phong",
            (Shading::Flat, true, false, false) => "vs_flat_deformed",
            (Shading::Gouraud, true, false, false) => "vs_gouraud_deformed",
            (Shading::Phong, true, false, _) => "vs_phong_deformed",
            (Shading::Flat, false, true, false) => "vs_flat_maps",
            (Shading::Gouraud, false, true, false) => "vs_gouraud_maps",
            (Shading::Phong, false, true, _) => "vs_phong_maps",
            (Shading::Flat, true, true, false) => "vs_flat_deformed_maps",
            (Shading::Gouraud, true, true, false) => "vs_gouraud_deformed_maps",
            (Shading::Phong, true, true, _) => "vs_phong_deformed_maps",
            (Shading::Flat, false, false, true) => "vs_flat_shadowed",
            (Shading::Gouraud, false, false, true) => "vs_gouraud_shadowed",
            (Shading::Flat, true, false, true) => "vs_flat_deformed_shadowed",
            (Shading::Gouraud, true, false, true) => "vs_gouraud_deformed_shadowed",
            (Shading::Flat, false, true, true) => "vs_flat_maps_shadowed",
            (Shading::Gouraud, false, true, true) => "vs_gouraud_maps_shadowed",
            (Shading::Flat, true, true, true) => "vs_flat_deformed_maps_shadowed",
            (Shading::Gouraud, true, true, true) => "vs_gouraud_deformed_maps_shadowed",
        };
        // Phong's MAPS pipelines have varyings of their own (every slot's coordinates).
        let maps = self.maps && self.shading == Shading::Phong;
        let fs = match (self.variant, self.shading, shadowed) {
            (DrawVariant::PeelDepth { first: true }, _, _) => "fs_peel_first",
            (DrawVariant::PeelDepth { first: false }, _, _) => "fs_peel",
            (DrawVariant::WeightedAccum, Shading::Flat, false) => "fs_flat_weighted",
            (DrawVariant::WeightedAccum, Shading::Gouraud, false) => "fs_gouraud_weighted",
            (DrawVariant::WeightedAccum, Shading::Flat, true) => "fs_flat_shadowed_weighted",
            (DrawVariant::WeightedAccum, Shading::Gouraud, true) => "fs_gouraud_shadowed_weighted",
            (DrawVariant::WeightedAccum, Shading::Phong, _) if maps => "fs_phong_maps_weighted",
            (DrawVariant::WeightedAccum, Shading::Phong, _) => "fs_phong_weighted",
            (_, Shading::Flat, false) => "fs_flat",
            (_, Shading::Gouraud, false) => "fs_gouraud",
            (_, Shading::Flat, true) => "fs_flat_shadowed",
            (_, Shading::Gouraud, true) => "fs_gouraud_shadowed",
            (_, Shading::Phong, _) if maps => "fs_phong_maps",
            (_, Shading::Phong, _) => "fs_phong",
        };
        (vs, fs)
    }

    /// The pipeline-overridable constants of `lit.wgsl` for this key.
    pub fn constants(&self) -> [(&'static str, f64); 16] {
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
            ("MAPS", flag(self.maps)),
            ("SHADOWS", flag(self.shadows)),
            ("PREMULTIPLIED", flag(self.alpha == Alpha::Premultiplied)),
            ("MULTIPLY", flag(self.alpha == Alpha::Multiply)),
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
            "lit/{}/{:?}/unlit={}/{:?}/textured={}/emissive_textured={}/specular={}/{:?}/{:?}/skinned={}/morphed={}/maps={}/shadows={}/{:?}",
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
            self.maps,
            self.shadows,
            self.variant
        )
    }
}
