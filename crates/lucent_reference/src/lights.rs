//! The frame's lights in `f64`, placed by their entities (SPEC §6), with their shadow
//! settings (SPEC §9).

use crate::error::ExtractError;
use crate::frames::{entity_frame, label};
use bevy_ecs::world::World;
use glam::{DMat4, DVec3, DVec4};
use lucent_scene::{Ambient, Attenuation, DirectionalLight, PointLight, ShadowSettings, SpotLight};

/// `(k_c, k_l, k_q, range)` in `f64`; a range of 0 means none.
pub type AttenuationF64 = DVec4;

/// A light in `f64`.
#[derive(Clone, Copy, Debug)]
pub enum LightF64 {
    /// A point light: attenuated, `spot = 1`.
    Point {
        /// Position in world space.
        position: DVec3,
        /// RGB intensity `I_s` (≥ 0).
        intensity: DVec3,
        /// `(k_c, k_l, k_q, range)` of `att = window/(k_c + k_l d + k_q d²)`.
        attenuation: AttenuationF64,
    },
    /// A directional light: `ŝ = −direction`, `att = 1`, `spot = 1`.
    Directional {
        /// Unit direction the light travels along.
        direction: DVec3,
        /// RGB intensity `I_s` (≥ 0).
        intensity: DVec3,
    },
    /// A spot light: a point light limited to a cone around `direction`.
    Spot {
        /// Apex of the cone in world space.
        position: DVec3,
        /// Unit axis of the cone.
        direction: DVec3,
        /// Cosine of the cone's half-angle; no light where `−ŝ·axis` is below it.
        cos_cutoff: f64,
        /// OpenGL's spot exponent `e ≥ 0`: `spot = max(0, −ŝ·axis)^e` inside the cone.
        exponent: f64,
        /// glTF's smooth cone instead: the cosine of the inner angle (SPEC §6).
        cos_inner: Option<f64>,
        /// RGB intensity `I_s` (≥ 0).
        intensity: DVec3,
        /// `(k_c, k_l, k_q, range)` of `att = window/(k_c + k_l d + k_q d²)`.
        attenuation: AttenuationF64,
    },
}

fn attenuation(a: &Attenuation) -> AttenuationF64 {
    DVec4::new(
        a.constant as f64,
        a.linear as f64,
        a.quadratic as f64,
        a.range.unwrap_or(0.0) as f64,
    )
}

/// The frame's lights and which of them have shadows.
#[derive(Clone, Debug, Default)]
pub struct LightList {
    /// Every light: point lights, then spot lights, then directional lights.
    pub lights: Vec<LightF64>,
    /// Per light, its shadow settings (`None`: it casts no shadow).
    pub shadows: Vec<Option<ShadowSettings>>,
}

/// Every visible light of `world` in world space; a hidden light does not shine. They
/// follow the scene file's rules, as on the GPU; more than
/// [`lucent_scene::MAX_SHADOWED_LIGHTS`] lights with shadows is an error (SPEC §9: the
/// reference is strict).
pub fn extract_lights(world: &World) -> Result<LightList, ExtractError> {
    let points = placed_lights(world, PointLight::placed, PointLight::validate)?;
    let directionals = placed_lights(world, DirectionalLight::placed, DirectionalLight::validate)?;
    let spots = placed_lights(world, SpotLight::placed, SpotLight::validate)?;
    if let Some(Err(reason)) = world.get_resource::<Ambient>().map(Ambient::validate) {
        return Err(ExtractError::InvalidComponent {
            entity: "the Ambient resource".to_owned(),
            reason,
        });
    }
    // Placed again in f64 from the f64 frame (the f32 copies above are for the checks).
    let mut lights = Vec::new();
    let mut shadows = Vec::new();
    shadows.extend(points.iter().map(|(l, _)| l.shadows));
    shadows.extend(spots.iter().map(|(l, _)| l.shadows));
    shadows.extend(directionals.iter().map(|(l, _)| l.shadows));
    lights.extend(points.iter().map(|(l, frame)| LightF64::Point {
        position: frame.transform_point3(l.position.as_dvec3()),
        intensity: l.intensity.as_dvec3(),
        attenuation: attenuation(&l.attenuation),
    }));
    lights.extend(spots.iter().map(|(l, frame)| {
        LightF64::Spot {
            position: frame.transform_point3(l.position.as_dvec3()),
            direction: frame
                .transform_vector3(l.direction.as_dvec3())
                .normalize_or_zero(),
            cos_cutoff: (l.cutoff_degrees as f64).to_radians().cos(),
            exponent: l.exponent as f64,
            cos_inner: l
                .inner_cutoff_degrees
                .map(|inner| (inner as f64).to_radians().cos()),
            intensity: l.intensity.as_dvec3(),
            attenuation: attenuation(&l.attenuation),
        }
    }));
    lights.extend(directionals.iter().map(|(l, frame)| {
        LightF64::Directional {
            direction: frame
                .transform_vector3(l.direction.as_dvec3())
                .normalize_or_zero(),
            intensity: l.intensity.as_dvec3(),
        }
    }));
    let shadowed = shadows.iter().flatten().count();
    if shadowed > lucent_scene::MAX_SHADOWED_LIGHTS {
        return Err(ExtractError::InvalidComponent {
            entity: "the scene's lights".to_owned(),
            reason: format!(
                "{shadowed} lights have shadows; at most {} may",
                lucent_scene::MAX_SHADOWED_LIGHTS
            ),
        });
    }
    Ok(LightList { lights, shadows })
}

/// Every visible light of kind `L` as written, with its entity's f64 frame; each is
/// placed in f32 and checked by `validate` as on the GPU first (an error names the
/// entity).
fn placed_lights<L: bevy_ecs::component::Component + Copy>(
    world: &World,
    place: impl Fn(&L, &lucent_scene::GlobalTransform) -> L,
    validate: impl Fn(&L) -> Result<(), String>,
) -> Result<Vec<(L, DMat4)>, ExtractError> {
    let Some(mut query) = world.try_query::<(bevy_ecs::entity::Entity, &L)>() else {
        return Ok(Vec::new());
    };
    let mut out = Vec::new();
    for (entity, light) in query.iter(world) {
        if !lucent_scene::is_visible(world, entity) {
            continue;
        }
        let invalid = |reason| ExtractError::InvalidComponent {
            entity: label(world, entity),
            reason,
        };
        let frame = entity_frame(world, entity).map_err(invalid)?;
        validate(&place(
            light,
            &lucent_scene::GlobalTransform(frame.as_mat4()),
        ))
        .map_err(invalid)?;
        out.push((*light, frame));
    }
    Ok(out)
}

/// Per shadow slot, the maps the GPU fits for that light (`lucent_scene::shadow_views`)
/// with the box of everything drawn; none for an empty scene.
pub fn fit_shadow_maps(
    lights: &[LightF64],
    shadows: &[Option<ShadowSettings>],
    camera: &lucent_scene::Camera,
    aspect: f64,
    scene: Option<lucent_scene::Aabb>,
) -> Vec<lucent_scene::shadow_views::ShadowLayout> {
    use lucent_scene::shadow_views::{ShadowCaster, ShadowLayout};
    let Some(scene) = scene else {
        return Vec::new();
    };
    lights
        .iter()
        .zip(shadows)
        .filter_map(|(light, settings)| {
            let settings = settings.as_ref()?;
            // As on the GPU: the f32 light placed, then widened.
            let caster = match *light {
                LightF64::Point { position, .. } => ShadowCaster::Point {
                    position: position.as_vec3().as_dvec3(),
                },
                LightF64::Directional { direction, .. } => ShadowCaster::Directional {
                    direction: direction.as_vec3().as_dvec3().normalize(),
                },
                LightF64::Spot {
                    position,
                    direction,
                    cos_cutoff,
                    ..
                } => ShadowCaster::Spot {
                    position: position.as_vec3().as_dvec3(),
                    direction: direction.as_vec3().as_dvec3().normalize(),
                    cutoff_degrees: cos_cutoff.acos().to_degrees() as f32,
                },
            };
            Some(ShadowLayout::fit(caster, settings, camera, aspect, &scene))
        })
        .collect()
}
