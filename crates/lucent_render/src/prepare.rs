//! The `Prepare` systems: frame statistics, render target, camera view, light buffer
//! and frame uniform.

use crate::RenderError;
use crate::gpu_types::{FrameUniform, LightUniform};
use crate::pipeline::LightKinds;
use crate::resources::{
    ExtractedView, FrameBindings, FrameClock, FrameCount, FrameLightKinds, FrameRequest, Pipelines,
    RenderDevice, Target, missing,
};
use crate::stats::FrameStats;
use crate::target::RenderTarget;
use bevy_ecs::prelude::*;
use lucent_scene::{Ambient, Camera, DirectionalLight, PointLight, SpotLight};

/// Starts the frame's statistics and its CPU clock.
pub(crate) fn begin_frame(
    mut count: ResMut<FrameCount>,
    mut stats: ResMut<FrameStats>,
    mut clock: ResMut<FrameClock>,
) {
    *stats = FrameStats {
        frame: count.0,
        ..FrameStats::default()
    };
    count.0 += 1;
    clock.0 = std::time::Instant::now();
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

pub(crate) fn prepare_target(
    request: Res<FrameRequest>,
    device: Res<RenderDevice>,
    cameras: Query<&Camera>,
    mut pipelines: ResMut<Pipelines>,
    mut visibility: ResMut<crate::queue::Visibility>,
    mut order: ResMut<crate::queue::TransparentOrder>,
    mut target: ResMut<Target>,
) -> Result<(), RenderError> {
    let FrameRequest { width, height } = *request;
    let max = device.0.device.limits().max_texture_dimension_2d;
    if width == 0 || height == 0 || width > max || height > max {
        return Err(RenderError::BadSize {
            width,
            height,
            reason: format!("each side must lie in 1..={max} on this adapter"),
        });
    }
    // The camera count is checked by `prepare_view`; without one camera, keep linear.
    let output = cameras.single().map(|c| c.output).unwrap_or_default();
    let samples = cameras.single().map(|c| c.msaa).unwrap_or(1);
    let format = crate::pipeline::color_format(output);
    if pipelines.0.set_color_format(format, samples) {
        // Draws were prepared for the other format: regroup so each finds (or builds)
        // its pipeline for this one.
        visibility.forget();
        order.forget();
    }
    let reuse = target.0.as_ref().is_some_and(|t| {
        t.width == width && t.height == height && t.format == format && t.samples == samples
    });
    if !reuse {
        target.0 = Some(RenderTarget::new(
            &device.0.device,
            width,
            height,
            format,
            samples,
        ));
    }
    Ok(())
}

pub(crate) fn prepare_view(
    mut extracted: ResMut<ExtractedView>,
    request: Res<FrameRequest>,
    cameras: Query<&Camera>,
) -> Result<(), RenderError> {
    let count = cameras.iter().len();
    let camera = match cameras.single() {
        Ok(camera) => camera,
        Err(_) => return Err(RenderError::CameraCount { count }),
    };
    camera
        .validate()
        .map_err(|reason| RenderError::BadCamera { reason })?;
    let aspect = request.width as f32 / request.height as f32;
    extracted.0 = Some(camera.view(aspect));
    Ok(())
}

#[allow(clippy::too_many_arguments)]
pub(crate) fn prepare_lights(
    device: Res<RenderDevice>,
    pipelines: Res<Pipelines>,
    view: Res<ExtractedView>,
    ambient: Option<Res<Ambient>>,
    points: Query<(Entity, &PointLight)>,
    directionals: Query<(Entity, &DirectionalLight)>,
    spots: Query<(Entity, &SpotLight)>,
    mut kinds: ResMut<FrameLightKinds>,
    mut bindings: ResMut<FrameBindings>,
    mut stats: ResMut<FrameStats>,
) -> Result<(), RenderError> {
    let view = view.0.ok_or_else(|| missing("the camera view"))?;
    let gpu = &device.0;
    // One buffer, grouped by kind: points, then directionals, then spots.
    let eye = view.position;
    // Lights made through the API follow the scene file's rules (no NaN reaches a pixel).
    if let Some((entity, reason)) = lucent_scene::invalid_light(
        points.iter(),
        directionals.iter(),
        spots.iter(),
        ambient.as_deref(),
    ) {
        return Err(RenderError::InvalidComponent { entity, reason });
    }
    let mut lights: Vec<LightUniform> = points
        .iter()
        .map(|(_, l)| LightUniform::point(l, eye))
        .collect();
    let point_count = lights.len() as u32;
    lights.extend(
        directionals
            .iter()
            .map(|(_, l)| LightUniform::directional(l)),
    );
    let directional_count = lights.len() as u32 - point_count;
    lights.extend(spots.iter().map(|(_, l)| LightUniform::spot(l, eye)));
    let spot_count = lights.len() as u32 - point_count - directional_count;
    kinds.0 = LightKinds {
        point: point_count > 0,
        directional: directional_count > 0,
        spot: spot_count > 0,
    };
    stats.lights = lights.len();
    let ambient = ambient.map(|a| a.0).unwrap_or_default();
    let frame = FrameUniform::new(&view, ambient, [point_count, directional_count, spot_count]);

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
        bindings.bind_group = Some(gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("frame"),
            layout: &pipelines.0.frame_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: uniform.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: light_buffer.as_entire_binding(),
                },
            ],
        }));
    }
    Ok(())
}
