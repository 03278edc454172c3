//! From a `World` of scene components to an `f64` snapshot of one frame.

use crate::frames::{entity_frame, label, world_matrix};
use bevy_ecs::world::World;
use glam::{DMat4, DVec3, DVec4};
use lucent_scene::{
    AlphaMode, Ambient, Camera, ClearColor, Lighting, Material, MeshHandle, Meshes, OutputEncoding,
    Projection, Shading, Texture, Textures, Transform, TransparencyMode,
};

pub use crate::error::ExtractError;
pub use crate::lights::{AttenuationF64, LightF64};

/// The camera in `f64`.
#[derive(Clone, Copy, Debug)]
pub struct ViewF64 {
    /// World space to clip space: right-handed, reversed-Z (depth 1 at the near plane,
    /// 0 at the far plane).
    pub view_projection: DMat4,
    /// The eye in world space.
    pub position: DVec3,
    /// Unit vector from the eye towards the target, in world space.
    pub forward: DVec3,
    /// Whether the projection is orthographic (then `v̂ = −forward` everywhere).
    pub orthographic: bool,
}

impl ViewF64 {
    /// Same construction as `lucent_scene::Camera::view`, in `f64`.
    pub fn new(camera: &Camera, aspect: f64) -> Self {
        let position = camera.position.as_dvec3();
        let target = camera.target.as_dvec3();
        let view = DMat4::look_at_rh(position, target, camera.up.as_dvec3());
        let (projection, orthographic) = match camera.projection {
            Projection::Perspective {
                fov_y_degrees,
                near,
                far,
            } => (
                // Reversed-Z, as the GPU: depth 1 at the near plane, 0 at the far one.
                if far == f32::INFINITY {
                    DMat4::perspective_infinite_reverse_rh(
                        (fov_y_degrees as f64).to_radians(),
                        aspect,
                        near as f64,
                    )
                } else {
                    DMat4::perspective_rh(
                        (fov_y_degrees as f64).to_radians(),
                        aspect,
                        far as f64,
                        near as f64,
                    )
                },
                false,
            ),
            Projection::Orthographic { height, near, far } => {
                let half_h = height as f64 * 0.5;
                let half_w = half_h * aspect;
                (
                    DMat4::orthographic_rh(
                        -half_w,
                        half_w,
                        -half_h,
                        half_h,
                        far as f64,
                        near as f64,
                    ),
                    true,
                )
            }
        };
        Self {
            view_projection: projection * view,
            position,
            forward: (target - position).normalize(),
            orthographic,
        }
    }

    /// `v̂` of SPEC §2 at `p`: towards the eye, or `−forward` for orthographic cameras.
    /// Zero when `p` is the eye.
    pub fn view_vector(&self, p: DVec3) -> DVec3 {
        if self.orthographic {
            -self.forward
        } else {
            (self.position - p).normalize_or_zero()
        }
    }
}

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
}

/// Everything one frame needs.
#[derive(Clone, Debug)]
pub struct Snapshot {
    /// The camera, for the image's aspect ratio.
    pub view: ViewF64,
    /// The ambient intensity `I_a` (black without an `Ambient` resource).
    pub ambient: DVec3,
    /// The clear colour, RGBA (opaque black without a `ClearColor` resource).
    pub clear: DVec4,
    /// Every light: point lights, then spot lights, then directional lights.
    pub lights: Vec<LightF64>,
    /// Per light (as `lights`), its shadow settings; `None` casts no shadow.
    pub shadows: Vec<Option<lucent_scene::ShadowSettings>>,
    /// What the exact visibility of SPEC §9 casts rays against: the triangles of every
    /// draw that casts shadows, built once per snapshot.
    pub casters: std::sync::Arc<crate::shadow::Casters>,
    /// All opaque draws (in the GPU's opaque order), then all blended draws in the
    /// camera's transparent order.
    pub draws: Vec<DrawF64>,
    /// How the target encodes colour (the camera's output).
    pub output: OutputEncoding,
    /// How textures pick their level of detail (see [`crate::sampling::LodRule`]).
    pub lod: crate::sampling::LodRule,
    /// The camera's transparency mode (`SortedTriangles` reorders triangles in
    /// `raster`).
    pub transparency: TransparencyMode,
    /// Composite blended fragments exactly per pixel (sorted by depth, in f64) instead
    /// of per draw in the camera's order with 8-bit rounding after each.
    pub exact: bool,
    /// Where in each pixel coverage and depth are sampled, from its top-left corner in
    /// pixels: the centre `(½, ½)`, or one of a multisample pattern's positions.
    pub sample: (f64, f64),
}

impl Snapshot {
    /// Per light (as `lights`), its shadow slot: lights with shadows are numbered in
    /// order from 0 (at most `lucent_scene::MAX_SHADOWED_LIGHTS`).
    pub fn shadow_slots(&self) -> Vec<Option<usize>> {
        let mut next = 0;
        self.shadows
            .iter()
            .map(|s| {
                s.map(|_| {
                    next += 1;
                    next - 1
                })
            })
            .collect()
    }
}

/// Reads the scene components of `world` into a snapshot for an image of `aspect`.
pub fn extract(world: &World, aspect: f64) -> Result<Snapshot, ExtractError> {
    let cameras: Vec<(bevy_ecs::entity::Entity, Camera)> =
        match world.try_query::<(bevy_ecs::entity::Entity, &Camera)>() {
            Some(mut q) => q.iter(world).map(|(e, c)| (e, *c)).collect(),
            None => Vec::new(),
        };
    let [(camera_entity, camera)] = cameras[..] else {
        return Err(ExtractError::CameraCount(cameras.len()));
    };
    // The camera's values are in its entity's frame (SPEC §6).
    let frame = entity_frame(world, camera_entity)
        .map_err(|_| ExtractError::BadCamera(lucent_scene::BAD_CAMERA_TRANSFORM))?;
    let camera = camera.placed(&lucent_scene::GlobalTransform(frame.as_mat4()));
    camera.validate().map_err(ExtractError::BadCamera)?;
    let view = ViewF64::new(&camera, aspect);

    let crate::lights::LightList { lights, shadows } = crate::lights::extract_lights(world)?;

    let empty = Meshes::default();
    let meshes = world.get_resource::<Meshes>().unwrap_or(&empty);
    let textures = world.get_resource::<Textures>();
    let mut draws = Vec::new();
    if let Some(mut q) =
        world.try_query::<(bevy_ecs::entity::Entity, &MeshHandle, &Transform, &Material)>()
    {
        for (entity, handle, transform, material) in q.iter(world) {
            // Hidden entities are not drawn (`lucent_scene::Visibility`, from the
            // hierarchy itself).
            if !lucent_scene::is_visible(world, entity) {
                continue;
            }
            let mesh = meshes
                .get(*handle)
                .ok_or(ExtractError::MissingMesh(handle.0))?;
            let shadowing = world
                .get::<lucent_scene::Shadowing>(entity)
                .copied()
                .unwrap_or_default();
            let invalid = |reason| ExtractError::InvalidComponent {
                entity: label(world, entity),
                reason,
            };
            transform
                .validate()
                .and_then(|()| material.validate())
                .map_err(invalid)?;
            let model = world_matrix(world, entity, transform).map_err(invalid)?;
            let deformed =
                crate::deform::deform(world, entity, mesh, model, |e, t| world_matrix(world, e, t))
                    .map_err(invalid)?;
            // The sort key: the centre of the (posed) world box, as the GPU's bounds.
            let center = lucent_scene::deform::deformed_bounds(
                mesh,
                &model.as_mat4(),
                deformed.pose.as_ref(),
                world.get::<lucent_scene::MorphWeights>(entity),
            )
            .center()
            .as_dvec3();
            let needs = material.uv_sets_read();
            let set = |set: u8| match mesh.uv_set(set) {
                Some(uvs) => Ok(uvs.iter().map(|uv| uv.as_dvec2()).collect()),
                None if needs[set as usize] => Err(if set == 0 {
                    ExtractError::MissingUvs(mesh.name().to_owned())
                } else {
                    ExtractError::MissingAttribute {
                        mesh: mesh.name().to_owned(),
                        what: "texture coordinate set 1",
                    }
                }),
                None => Ok(vec![glam::DVec2::ZERO; mesh.positions().len()]),
            };
            let (uvs, uvs1) = (set(0)?, set(1)?);
            let tangents = match (material.maps.normal, deformed.tangents) {
                (None, _) => Vec::new(),
                (Some(_), Some(tangents)) => tangents,
                (Some(_), None) => {
                    return Err(ExtractError::MissingAttribute {
                        mesh: mesh.name().to_owned(),
                        what: "tangents",
                    });
                }
            };
            draws.push(DrawF64 {
                positions: deformed.positions,
                normals: deformed.normals,
                indices: mesh.indices().to_vec(),
                uvs,
                uvs1,
                tangents,
                colors: match mesh.colors() {
                    Some(colors) => colors.iter().map(|c| c.as_dvec3()).collect(),
                    None => vec![DVec3::ONE; mesh.positions().len()],
                },
                alphas: match mesh.alphas() {
                    Some(alphas) => alphas.iter().map(|&a| a as f64).collect(),
                    None => vec![1.0; mesh.positions().len()],
                },
                material: MaterialF64::new(material, textures)?,
                depth: (center - view.position).dot(view.forward),
                entity: entity.index_u32(),
                casts_shadows: shadowing.casts_shadows,
                receives_shadows: shadowing.receives_shadows,
            });
        }
    }
    order_draws(&mut draws, camera.transparency);
    let casters = std::sync::Arc::new(if shadows.iter().any(Option::is_some) {
        crate::shadow::Casters::new(&draws)
    } else {
        crate::shadow::Casters::default()
    });
    Ok(Snapshot {
        shadows,
        casters,
        view,
        ambient: world
            .get_resource::<Ambient>()
            .map(|a| a.0.as_dvec3())
            .unwrap_or_default(),
        clear: world
            .get_resource::<ClearColor>()
            .copied()
            .unwrap_or_default()
            .0
            .as_dvec4(),
        lights,
        draws,
        output: camera.output,
        lod: crate::sampling::LodRule::default(),
        transparency: camera.transparency,
        sample: (0.5, 0.5),
        exact: false,
    })
}

/// SPEC §4's order, by its own rule rather than the GPU's: every opaque draw first, in
/// entity (submission) order — the depth test makes their order invisible except where
/// opaque surfaces coincide exactly, so the GPU may group and sort them as it likes —,
/// then every blended draw back to front by view depth with ties broken by entity, or
/// in entity order for the other modes (`Unsorted`, and those that order per triangle
/// or per fragment).
pub fn order_draws(draws: &mut [DrawF64], mode: TransparencyMode) {
    draws.sort_by(|a, b| {
        let phase = a.material.blend.is_some().cmp(&b.material.blend.is_some());
        let within = if a.material.blend.is_none() {
            a.entity.cmp(&b.entity)
        } else {
            match mode {
                TransparencyMode::SortedBackToFront => {
                    b.depth.total_cmp(&a.depth).then(a.entity.cmp(&b.entity))
                }
                // Per-triangle order is made in `raster`; draws keep entity order, the
                // tie-break of the triangle sort and of equal depths when peeling, and
                // the order in which weighted blending and what follows it draw.
                TransparencyMode::Unsorted
                | TransparencyMode::SortedTriangles
                | TransparencyMode::DepthPeeling { .. }
                | TransparencyMode::WeightedBlended => a.entity.cmp(&b.entity),
            }
        };
        phase.then(within)
    });
}
