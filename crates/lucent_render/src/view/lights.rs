//! The frame's lights and uniform: `prepare_lights` writes one storage buffer of every
//! light (grouped by kind) and the frame uniform (view, eye, ambient, light counts),
//! each only when its bytes changed, and the group-0 bind group over both.

use super::frame::PreparedView;
use crate::error::{RenderError, missing};
use crate::gpu::RenderDevice;
use crate::gpu::data::{FrameUniform, LightUniform};
use crate::pipeline::{LightKinds, Pipelines};
use crate::stats::{FrameStats, Reported};
use bevy_ecs::name::Name;
use bevy_ecs::prelude::*;
use lucent_scene::{
    Ambient, DirectionalLight, GlobalTransform, InheritedVisibility, PointLight, SpotLight,
};

/// A light component with the entity's placement, computed visibility and name.
type Placed<'a, L> = (
    Entity,
    &'a L,
    (
        Option<&'a GlobalTransform>,
        Option<&'a lucent_scene::Transform>,
    ),
    Option<&'a InheritedVisibility>,
    Option<&'a Name>,
);

/// The visible lights of a query in world space (SPEC §6: their values are in their
/// entity's frame; a `Hidden` light does not shine) that pass `validate`. One that
/// fails it fails the frame under `strict`; otherwise it is left out and reported.
fn placed<L: Component>(
    query: &Query<Placed<L>>,
    place: impl Fn(&L, &GlobalTransform) -> L,
    validate: impl Fn(&L) -> Result<(), String>,
    checks: &mut Checks,
) -> Result<Vec<L>, RenderError> {
    let mut out = Vec::new();
    for (entity, light, (frame, local), visible, name) in query {
        if visible.is_some_and(|v| !v.0) {
            continue;
        }
        // The light's entity follows a mesh entity's rule for its transforms.
        let frame = frame.copied().unwrap_or_default();
        let placed = lucent_scene::check_placement(local, &frame).map(|()| place(light, &frame));
        match placed.and_then(|light| validate(&light).map(|()| light)) {
            Ok(light) => out.push(light),
            Err(reason) => checks.problem(lucent_scene::entity_label(entity, name), reason)?,
        }
    }
    Ok(out)
}

/// How this frame treats lights (and the ambient value) that break their rules.
struct Checks<'a> {
    strict: bool,
    reported: &'a mut Reported,
    stats: &'a mut FrameStats,
}

impl Checks<'_> {
    /// `who` breaks its rule: the frame's error under `strict`, else left out.
    fn problem(&mut self, who: String, reason: String) -> Result<(), RenderError> {
        if self.strict {
            return Err(RenderError::InvalidComponent {
                entity: who,
                reason,
            });
        }
        self.reported.skip(self.stats, who, reason);
        Ok(())
    }
}

/// Which light kinds this frame has (a pipeline-key axis), set by `prepare_lights`.
#[derive(Resource, Clone, Copy, Default)]
pub(crate) struct FrameLightKinds(pub LightKinds);

/// Frame uniform, light buffer and their bind group (group 0). Each buffer remembers
/// what it holds, so a frame whose camera and lights kept still writes nothing.
#[derive(Resource, Default)]
pub(crate) struct FrameBindings {
    pub uniform: Option<wgpu::Buffer>,
    pub uniform_contents: Vec<u8>,
    pub lights: Option<wgpu::Buffer>,
    pub light_capacity: usize,
    pub light_contents: Vec<u8>,
    pub bind_group: Option<wgpu::BindGroup>,
}

/// Writes `bytes` to `buffer` unless `last` already holds them; returns the bytes sent.
fn write_if_changed(
    queue: &wgpu::Queue,
    buffer: &wgpu::Buffer,
    last: &mut Vec<u8>,
    bytes: &[u8],
) -> u64 {
    if last.as_slice() == bytes {
        return 0;
    }
    queue.write_buffer(buffer, 0, bytes);
    last.clear();
    last.extend_from_slice(bytes);
    bytes.len() as u64
}

/// The lights that ask for shadows, in the buffer's order (points, directionals,
/// spots): at most four keep them; under `strict` more is the frame's error, otherwise
/// the rest are drawn without shadows and reported (SPEC §9).
fn shadow_candidates(
    points: &[PointLight],
    directionals: &[DirectionalLight],
    spots: &[SpotLight],
    checks: &mut Checks,
) -> Result<Vec<super::shadows::Candidate>, RenderError> {
    use lucent_scene::shadow_views::ShadowCaster;
    let mut out = Vec::new();
    let mut index = 0;
    for l in points {
        if let Some(settings) = l.shadows {
            let position = l.position.as_dvec3();
            out.push((index, ShadowCaster::Point { position }, settings));
        }
        index += 1;
    }
    for l in directionals {
        if let Some(settings) = l.shadows {
            let direction = l.direction.as_dvec3().normalize();
            out.push((index, ShadowCaster::Directional { direction }, settings));
        }
        index += 1;
    }
    for l in spots {
        if let Some(settings) = l.shadows {
            let caster = ShadowCaster::Spot {
                position: l.position.as_dvec3(),
                direction: l.direction.as_dvec3().normalize(),
                cutoff_degrees: l.cutoff_degrees,
            };
            out.push((index, caster, settings));
        }
        index += 1;
    }
    let max = lucent_scene::MAX_SHADOWED_LIGHTS;
    if out.len() > max {
        let reason = format!(
            "{} lights have shadows; at most {max} may (the first {max}, points, then \
             directionals, then spots, keep them)",
            out.len()
        );
        checks.problem("the scene's lights".to_owned(), reason)?;
        out.truncate(max);
    }
    Ok(out)
}

#[allow(clippy::too_many_arguments)]
pub(crate) fn prepare_lights(
    device: Res<RenderDevice>,
    pipelines: Res<Pipelines>,
    instances: Res<crate::assets::Instances>,
    mut shadows: ResMut<super::shadows::ShadowInputs>,
    view: Res<PreparedView>,
    ambient: Option<Res<Ambient>>,
    options: Option<Res<crate::options::RenderOptions>>,
    mut reported: ResMut<Reported>,
    points: Query<Placed<PointLight>>,
    directionals: Query<Placed<DirectionalLight>>,
    spots: Query<Placed<SpotLight>>,
    mut kinds: ResMut<FrameLightKinds>,
    mut bindings: ResMut<FrameBindings>,
    mut stats: ResMut<FrameStats>,
) -> Result<(), RenderError> {
    let frame_view = *view.get()?;
    let view = frame_view.camera;
    let gpu = &device.0;
    // One buffer, grouped by kind: points, then directionals, then spots.
    let eye = view.position;
    // Lights made through the API follow the scene file's rules (no NaN reaches a pixel).
    let mut checks = Checks {
        strict: options.is_some_and(|o| o.strict),
        reported: &mut reported,
        stats: &mut stats,
    };
    let points = placed(
        &points,
        PointLight::placed,
        PointLight::validate,
        &mut checks,
    )?;
    let directionals = placed(
        &directionals,
        DirectionalLight::placed,
        DirectionalLight::validate,
        &mut checks,
    )?;
    let spots = placed(&spots, SpotLight::placed, SpotLight::validate, &mut checks)?;
    let ambient = match ambient.as_deref().map(|a| (a.0, a.validate())) {
        Some((value, Ok(()))) => value,
        Some((_, Err(reason))) => {
            checks.problem("the Ambient resource".to_owned(), reason)?;
            glam::Vec3::ZERO
        }
        None => glam::Vec3::ZERO,
    };
    let candidates = shadow_candidates(&points, &directionals, &spots, &mut checks)?;
    // The scene's box and whether a translucent caster casts: only with shadows (each
    // is a pass over every instance).
    // The scene's box and whether a translucent caster casts: passes over every
    // instance, so only with shadows and only when an instance changed since.
    let (scene, translucent) = if candidates.is_empty() {
        (None, false)
    } else {
        match shadows.scene {
            Some(known) if instances.dirty_slots.is_empty() => known,
            _ => {
                let scene = super::shadows::scene_box(
                    instances
                        .cull
                        .iter()
                        .filter(|c| c.kind != crate::assets::instances::SlotKind::Free)
                        .map(|c| c.bounds),
                );
                let translucent = instances.records.iter().flatten().any(|r| {
                    r.blended
                        && r.shadowing.casts_shadows
                        && r.key.alpha != crate::pipeline::Alpha::Add
                });
                shadows.scene = Some((scene, translucent));
                (scene, translucent)
            }
        }
    };
    stats.bytes_uploaded += shadows.prepare(
        &gpu.device,
        &gpu.queue,
        &frame_view,
        &candidates,
        (scene, translucent),
    );
    let mut lights: Vec<LightUniform> =
        points.iter().map(|l| LightUniform::point(l, eye)).collect();
    let point_count = lights.len() as u32;
    lights.extend(directionals.iter().map(LightUniform::directional));
    let directional_count = lights.len() as u32 - point_count;
    lights.extend(spots.iter().map(|l| LightUniform::spot(l, eye)));
    let spot_count = lights.len() as u32 - point_count - directional_count;
    for (slot, shadowed) in shadows.lights.iter().enumerate() {
        lights[shadowed.light].shadow[0] = slot as f32;
    }
    let slots = shadows.lights.len() as u32;
    kinds.0 = LightKinds {
        point: point_count > 0,
        directional: directional_count > 0,
        spot: spot_count > 0,
        shadows: slots > 0,
    };
    stats.lights = lights.len();
    let frame = FrameUniform::new(
        &view,
        ambient,
        [point_count, directional_count, spot_count, slots],
    );

    let bindings = &mut *bindings;
    let new_uniform = bindings.uniform.is_none();
    let uniform = bindings.uniform.get_or_insert_with(|| {
        gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("frame uniform"),
            size: std::mem::size_of::<FrameUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    });
    if new_uniform {
        bindings.uniform_contents.clear();
    }
    stats.bytes_uploaded += write_if_changed(
        &gpu.queue,
        uniform,
        &mut bindings.uniform_contents,
        bytemuck::bytes_of(&frame),
    );

    // A storage binding cannot be empty: keep room for at least one light.
    let needed = lights.len().max(1);
    if bindings.lights.is_none() || bindings.light_capacity < needed {
        let capacity = needed.next_power_of_two();
        bindings.lights = Some(gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("lights"),
            size: (capacity * std::mem::size_of::<LightUniform>()) as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        }));
        bindings.light_capacity = capacity;
        bindings.light_contents.clear();
        bindings.bind_group = None;
    }
    if shadows.replaced {
        bindings.bind_group = None;
    }
    let light_buffer = bindings
        .lights
        .as_ref()
        .ok_or_else(|| missing("the light buffer"))?;
    stats.bytes_uploaded += write_if_changed(
        &gpu.queue,
        light_buffer,
        &mut bindings.light_contents,
        bytemuck::cast_slice(&lights),
    );
    if bindings.bind_group.is_none() {
        let shadow = &*shadows;
        let (Some(maps), Some(sampler), Some(filtered), Some(shadow_lights), Some(shadow_views)) = (
            &shadow.maps,
            &shadow.sampler,
            &shadow.filtered,
            &shadow.light_buffer,
            &shadow.view_buffer,
        ) else {
            return Err(missing("the shadow inputs"));
        };
        bindings.bind_group = Some(gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("frame"),
            layout: &pipelines.0.layouts.frame,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: uniform.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: light_buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::TextureView(&maps.depth.sampled),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::Sampler(sampler),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: shadow_lights.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 5,
                    resource: shadow_views.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 6,
                    resource: wgpu::BindingResource::TextureView(&maps.transmittance.sampled),
                },
                wgpu::BindGroupEntry {
                    binding: 7,
                    resource: wgpu::BindingResource::TextureView(&maps.translucent_depth.sampled),
                },
                wgpu::BindGroupEntry {
                    binding: 8,
                    resource: wgpu::BindingResource::Sampler(filtered),
                },
            ],
        }));
    }
    Ok(())
}
