//! From a `World` of scene components to an `f64` snapshot of one frame.

use crate::frames::{entity_frame, label, world_matrix};
use bevy_ecs::world::World;
use glam::{DVec3, DVec4};
use lucent_scene::{
    Ambient, Camera, ClearColor, Material, MeshHandle, Meshes, OutputEncoding, RenderLayers,
    Textures, Transform, TransparencyMode,
};

pub use crate::draws::{DrawF64, MaterialF64};
pub use crate::error::ExtractError;
pub use crate::lights::{AttenuationF64, LightF64};
pub use crate::view::ViewF64;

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
    /// Per shadow slot, the maps the GPU fits for that light (the same
    /// `lucent_scene::shadow_views` fitting): what sizes SPEC §9's band.
    pub shadow_maps: Vec<lucent_scene::shadow_views::ShadowLayout>,
    /// SPEC §9's shadow-map model: where set, `V` is what these maps give (see
    /// [`crate::render_shadow_model`]) instead of the exact answer.
    pub shadow_model: Option<std::sync::Arc<crate::shadow_map::MapModel>>,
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
    /// What the image starts from, per pixel (row-major, linear RGBA), instead of
    /// `clear`: a view that does not clear starts from what earlier views left
    /// (SPEC §11).
    pub background: Option<std::sync::Arc<Vec<[f64; 4]>>>,
}

/// Reads the scene components of `world` into a snapshot for an image of `aspect`,
/// seen by its one camera (an error for none or several: see [`extract_view`]).
pub fn extract(world: &World, aspect: f64) -> Result<Snapshot, ExtractError> {
    let cameras: Vec<bevy_ecs::entity::Entity> = match world
        .try_query_filtered::<bevy_ecs::entity::Entity, bevy_ecs::query::With<Camera>>()
    {
        Some(mut q) => q.iter(world).collect(),
        None => Vec::new(),
    };
    let [camera] = cameras[..] else {
        return Err(ExtractError::CameraCount(cameras.len()));
    };
    extract_view(world, camera, aspect)
}

/// [`extract`] through the camera of entity `camera_entity` (SPEC §11): only the
/// entities on a layer of its `RenderLayers` are drawn, though every shadow caster
/// casts.
pub fn extract_view(
    world: &World,
    camera_entity: bevy_ecs::entity::Entity,
    aspect: f64,
) -> Result<Snapshot, ExtractError> {
    let camera = *world
        .get::<Camera>(camera_entity)
        .ok_or(ExtractError::CameraCount(0))?;
    let layers = world
        .get::<RenderLayers>(camera_entity)
        .copied()
        .unwrap_or_default();
    let mut hidden = std::collections::HashSet::new();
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
    let mut scene_box = None;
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
            // As the GPU's key: skinned or morphed (the mesh has what the entity asks).
            let deforms = (world.get::<lucent_scene::SkinnedMesh>(entity).is_some()
                && mesh.skin().is_some())
                || (world.get::<lucent_scene::MorphWeights>(entity).is_some()
                    && !mesh.morph_targets().is_empty());
            let deformed =
                crate::deform::deform(world, entity, mesh, model, |e, t| world_matrix(world, e, t))
                    .map_err(invalid)?;
            // The sort key: the centre of the (posed) world box, as the GPU's bounds.
            let bounds = lucent_scene::deform::deformed_bounds(
                mesh,
                &model.as_mat4(),
                deformed.pose.as_ref(),
                world.get::<lucent_scene::MorphWeights>(entity),
            );
            scene_box =
                Some(
                    scene_box.map_or(bounds, |b: lucent_scene::Aabb| lucent_scene::Aabb {
                        min: b.min.min(bounds.min),
                        max: b.max.max(bounds.max),
                    }),
                );
            let center = bounds.center().as_dvec3();
            let on_layers = world
                .get::<RenderLayers>(entity)
                .copied()
                .unwrap_or_default();
            if !on_layers.intersects(layers) {
                hidden.insert(entity.index_u32());
            }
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
                closed: mesh.is_closed() && !deforms,
            });
        }
    }
    order_draws(&mut draws, camera.transparency);
    let shadow_maps = crate::lights::fit_shadow_maps(&lights, &shadows, &camera, aspect, scene_box);
    let casters = std::sync::Arc::new(if shadows.iter().any(Option::is_some) {
        crate::shadow::Casters::new(&draws)
    } else {
        crate::shadow::Casters::default()
    });
    // Off the camera's layers: casting, but not drawn.
    draws.retain(|d| !hidden.contains(&d.entity));
    Ok(Snapshot {
        shadows,
        casters,
        shadow_maps,
        shadow_model: None,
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
        background: None,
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
