//! The render graph: a frame is a fixed sequence of plain ECS systems.
//!
//! ```text
//! RenderSet::Prepare   prepare_target, prepare_view, prepare_lights
//! RenderSet::Queue     queue_opaque      (uploads meshes, builds pipelines, object slots)
//! RenderSet::Opaque    opaque_pass       (clear, depth Less + writes on, draws)
//! RenderSet::Readback  readback          (copy to a buffer, map, un-pad into an image)
//! ```
//!
//! Systems return `Result<(), RenderError>`; [`record_error`] stores the first failure in
//! [`FrameErrors`] and every later system is skipped by the [`frame_ok`] run condition,
//! so one error yields one clear message instead of a cascade. The transparent phase
//! will sit between `Opaque` and `Readback`.

use crate::RenderError;
use crate::gpu::GpuContext;
use crate::gpu_types::{FrameUniform, LightUniform, ObjectUniform};
use crate::mesh_buffers::{GpuMeshes, MeshStream};
use crate::pipeline::{PipelineCache, PipelineKey};
use crate::target::RenderTarget;
use bevy_ecs::prelude::*;
use bevy_ecs::schedule::{ScheduleLabel, SingleThreadedExecutor};
use image::RgbaImage;
use lucent_scene::{
    Ambient, Camera, ClearColor, DirectionalLight, Material, MeshHandle, Meshes, PointLight,
    Transform, View,
};

/// The schedule that draws one frame.
#[derive(ScheduleLabel, Debug, Clone, PartialEq, Eq, Hash)]
pub struct RenderFrame;

/// The phases of a frame, run in this order.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RenderSet {
    /// Targets, camera matrices, light list.
    Prepare,
    /// Per-entity work: mesh uploads, pipelines, object uniforms, the sorted draw list.
    Queue,
    /// The opaque phase.
    Opaque,
    /// Copy the colour target back to the CPU.
    Readback,
}

/// The GPU device, as a resource of the world being rendered.
#[derive(Resource, Clone)]
pub struct RenderDevice(pub GpuContext);

/// Size of the image the next frame renders.
#[derive(Resource, Clone, Copy, Debug)]
pub struct FrameRequest {
    pub width: u32,
    pub height: u32,
}

/// The first error of the current frame, if any.
#[derive(Resource, Default, Debug)]
pub struct FrameErrors(pub Option<RenderError>);

/// The image the last frame produced.
#[derive(Resource, Default)]
pub struct FrameOutput(pub Option<RgbaImage>);

/// What the last frame did, to show which work was skipped.
#[derive(Resource, Default, Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameStats {
    /// Entities drawn in the opaque phase.
    pub opaque_draws: usize,
    /// Pipelines bound (a change of pipeline between consecutive draws counts once).
    pub pipeline_switches: usize,
    /// Pipelines built so far (lazily, on first use).
    pub pipelines_built: usize,
    /// Mesh streams uploaded this frame.
    pub mesh_uploads: usize,
    /// Lights in the frame's light buffer.
    pub lights: usize,
}

#[derive(Resource)]
pub(crate) struct Pipelines(pub PipelineCache);

#[derive(Resource, Default)]
pub(crate) struct MeshBuffers(pub GpuMeshes);

#[derive(Resource, Default)]
pub(crate) struct Target(pub Option<RenderTarget>);

/// The camera of this frame, derived in `prepare_view`.
#[derive(Resource, Clone, Copy, Default)]
pub(crate) struct ExtractedView(pub Option<View>);

/// Frame uniform, light buffer and their bind group (group 0).
#[derive(Resource, Default)]
pub(crate) struct FrameBindings {
    uniform: Option<wgpu::Buffer>,
    lights: Option<wgpu::Buffer>,
    light_capacity: usize,
    pub bind_group: Option<wgpu::BindGroup>,
}

/// One uniform slot per drawn entity, addressed by dynamic offset (group 1).
#[derive(Resource, Default)]
pub(crate) struct ObjectBindings {
    buffer: Option<wgpu::Buffer>,
    capacity: usize,
    pub stride: u64,
    pub bind_group: Option<wgpu::BindGroup>,
    staging: Vec<u8>,
}

/// One draw of the opaque phase.
#[derive(Clone, Copy, Debug)]
pub(crate) struct DrawItem {
    pub key: PipelineKey,
    pub mesh: MeshHandle,
    /// Slot in the object uniform buffer.
    pub slot: u32,
}

#[derive(Resource, Default)]
pub(crate) struct OpaquePhase(pub Vec<DrawItem>);

/// The command encoder the passes of this frame record into.
#[derive(Resource, Default)]
pub(crate) struct FrameEncoder(pub Option<wgpu::CommandEncoder>);

/// An internal ordering bug (a system ran before what it needs), never user error.
fn missing(what: &str) -> RenderError {
    RenderError::Validation(format!(
        "internal: {what} is missing; the render graph ran out of order"
    ))
}

/// Run condition: no system of this frame has failed yet.
pub fn frame_ok(errors: Res<FrameErrors>) -> bool {
    errors.0.is_none()
}

/// Keeps the first error of the frame.
pub fn record_error(In(result): In<Result<(), RenderError>>, mut errors: ResMut<FrameErrors>) {
    if let Err(e) = result
        && errors.0.is_none()
    {
        errors.0 = Some(e);
    }
}

/// Builds the frame schedule.
pub fn build_schedule() -> Schedule {
    let mut schedule = Schedule::new(RenderFrame);
    // wgpu error scopes are thread-local and passes share one encoder: run in order on
    // the calling thread.
    schedule.set_executor(SingleThreadedExecutor::new());
    schedule.configure_sets(
        (
            RenderSet::Prepare,
            RenderSet::Queue,
            RenderSet::Opaque,
            RenderSet::Readback,
        )
            .chain(),
    );
    schedule.add_systems(
        (
            prepare_target.pipe(record_error),
            prepare_view.pipe(record_error),
            prepare_lights.pipe(record_error),
        )
            .chain()
            .distributive_run_if(frame_ok)
            .in_set(RenderSet::Prepare),
    );
    schedule.add_systems(
        queue_opaque
            .pipe(record_error)
            .run_if(frame_ok)
            .in_set(RenderSet::Queue),
    );
    schedule.add_systems(
        opaque_pass
            .pipe(record_error)
            .run_if(frame_ok)
            .in_set(RenderSet::Opaque),
    );
    schedule.add_systems(
        readback
            .pipe(record_error)
            .run_if(frame_ok)
            .in_set(RenderSet::Readback),
    );
    schedule
}

fn prepare_target(
    request: Res<FrameRequest>,
    device: Res<RenderDevice>,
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
    let reuse = target
        .0
        .as_ref()
        .is_some_and(|t| t.width == width && t.height == height);
    if !reuse {
        target.0 = Some(RenderTarget::new(&device.0.device, width, height));
    }
    Ok(())
}

fn prepare_view(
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
fn prepare_lights(
    device: Res<RenderDevice>,
    pipelines: Res<Pipelines>,
    view: Res<ExtractedView>,
    ambient: Option<Res<Ambient>>,
    points: Query<&PointLight>,
    directionals: Query<&DirectionalLight>,
    mut bindings: ResMut<FrameBindings>,
    mut stats: ResMut<FrameStats>,
) -> Result<(), RenderError> {
    let view = view.0.ok_or_else(|| missing("the camera view"))?;
    let gpu = &device.0;
    let mut lights: Vec<LightUniform> = points.iter().map(LightUniform::point).collect();
    lights.extend(directionals.iter().map(LightUniform::directional));
    stats.lights = lights.len();
    let ambient = ambient.map(|a| a.0).unwrap_or_default();
    let frame = FrameUniform::new(&view, ambient, lights.len() as u32);

    let bindings = &mut *bindings;
    let uniform = bindings.uniform.get_or_insert_with(|| {
        gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("frame uniform"),
            size: std::mem::size_of::<FrameUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    });
    gpu.queue
        .write_buffer(uniform, 0, bytemuck::bytes_of(&frame));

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
        bindings.bind_group = None;
    }
    let light_buffer = bindings
        .lights
        .as_ref()
        .ok_or_else(|| missing("the light buffer"))?;
    if !lights.is_empty() {
        gpu.queue
            .write_buffer(light_buffer, 0, bytemuck::cast_slice(&lights));
    }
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

/// View depth of a world point: distance along the camera's forward axis.
fn view_depth(view: &View, point: glam::Vec3) -> f32 {
    (point - view.position).dot(view.forward)
}

#[allow(clippy::too_many_arguments)]
fn queue_opaque(
    device: Res<RenderDevice>,
    meshes: Option<Res<Meshes>>,
    view: Res<ExtractedView>,
    entities: Query<(Entity, &MeshHandle, &Transform, &Material)>,
    mut pipelines: ResMut<Pipelines>,
    mut mesh_buffers: ResMut<MeshBuffers>,
    mut objects: ResMut<ObjectBindings>,
    mut phase: ResMut<OpaquePhase>,
    mut stats: ResMut<FrameStats>,
) -> Result<(), RenderError> {
    let gpu = &device.0;
    let view = view.0.ok_or_else(|| missing("the camera view"))?;
    let empty = Meshes::default();
    let meshes = meshes.as_deref().unwrap_or(&empty);
    let uploads_before = mesh_buffers.0.uploads;

    let stride = {
        let align = gpu.device.limits().min_uniform_buffer_offset_alignment as u64;
        (std::mem::size_of::<ObjectUniform>() as u64).div_ceil(align) * align
    };
    objects.stride = stride;
    objects.staging.clear();

    let mut items: Vec<(DrawItem, f32, Entity)> = Vec::new();
    for (entity, &handle, transform, material) in &entities {
        let Some(mesh) = meshes.get(handle) else {
            return Err(RenderError::MissingMesh {
                entity: format!("{entity}"),
                mesh: handle.0,
            });
        };
        let key = PipelineKey {
            shading: material.shading,
        };
        mesh_buffers
            .0
            .ensure(&gpu.device, handle, mesh, material.shading);
        pipelines.0.get(&gpu.device, key);
        let slot = items.len() as u32;
        let uniform = ObjectUniform::new(transform, material);
        objects
            .staging
            .extend_from_slice(bytemuck::bytes_of(&uniform));
        let pad = stride as usize - std::mem::size_of::<ObjectUniform>();
        objects.staging.extend(std::iter::repeat_n(0u8, pad));
        let center = mesh.bounds().transformed(&transform.matrix()).center();
        items.push((
            DrawItem {
                key,
                mesh: handle,
                slot,
            },
            view_depth(&view, center),
            entity,
        ));
    }

    // Group by pipeline to save state changes, then front to back so early depth
    // rejection culls hidden fragments; the entity breaks ties so the order is stable.
    items.sort_unstable_by(|a, b| {
        a.0.key
            .cmp(&b.0.key)
            .then(a.1.total_cmp(&b.1))
            .then(a.2.cmp(&b.2))
    });
    phase.0.clear();
    phase.0.extend(items.iter().map(|(item, _, _)| *item));

    let needed = items.len().max(1);
    let objects = &mut *objects;
    if objects.buffer.is_none() || objects.capacity < needed {
        let capacity = needed.next_power_of_two();
        let buffer = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("object uniforms"),
            size: capacity as u64 * stride,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        objects.bind_group = Some(gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("object"),
            layout: &pipelines.0.object_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &buffer,
                    offset: 0,
                    size: wgpu::BufferSize::new(std::mem::size_of::<ObjectUniform>() as u64),
                }),
            }],
        }));
        objects.buffer = Some(buffer);
        objects.capacity = capacity;
    }
    if !objects.staging.is_empty()
        && let Some(buffer) = &objects.buffer
    {
        gpu.queue.write_buffer(buffer, 0, &objects.staging);
    }
    stats.mesh_uploads = mesh_buffers.0.uploads - uploads_before;
    stats.pipelines_built = pipelines.0.built_count();
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn opaque_pass(
    device: Res<RenderDevice>,
    clear: Option<Res<ClearColor>>,
    target: Res<Target>,
    pipelines: Res<Pipelines>,
    mesh_buffers: Res<MeshBuffers>,
    frame: Res<FrameBindings>,
    objects: Res<ObjectBindings>,
    phase: Res<OpaquePhase>,
    mut encoder: ResMut<FrameEncoder>,
    mut stats: ResMut<FrameStats>,
) -> Result<(), RenderError> {
    let target = target.0.as_ref().ok_or_else(|| missing("target"))?;
    let frame_group = frame
        .bind_group
        .as_ref()
        .ok_or_else(|| missing("frame bind group"))?;
    let object_group = objects
        .bind_group
        .as_ref()
        .ok_or_else(|| missing("object bind group"))?;
    let c = clear.map(|c| c.0).unwrap_or(ClearColor::default().0);
    let encoder = encoder.0.get_or_insert_with(|| {
        device
            .0
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame"),
            })
    });
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("opaque"),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: &target.color_view,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Clear(wgpu::Color {
                    r: c.x as f64,
                    g: c.y as f64,
                    b: c.z as f64,
                    a: c.w as f64,
                }),
                store: wgpu::StoreOp::Store,
            },
        })],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: &target.depth_view,
            depth_ops: Some(wgpu::Operations {
                load: wgpu::LoadOp::Clear(1.0),
                store: wgpu::StoreOp::Store,
            }),
            stencil_ops: None,
        }),
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    });
    pass.set_bind_group(0, frame_group, &[]);
    let mut bound: Option<PipelineKey> = None;
    stats.pipeline_switches = 0;
    for item in &phase.0 {
        if bound != Some(item.key) {
            let pipeline = pipelines
                .0
                .built(item.key)
                .ok_or_else(|| missing("pipeline"))?;
            pass.set_pipeline(pipeline);
            bound = Some(item.key);
            stats.pipeline_switches += 1;
        }
        let offset = (item.slot as u64 * objects.stride) as u32;
        pass.set_bind_group(1, object_group, &[offset]);
        match mesh_buffers.0.stream(item.mesh, item.key.shading) {
            Some(MeshStream::Smooth(b)) => {
                pass.set_vertex_buffer(0, b.vertices.slice(..));
                pass.set_index_buffer(b.indices.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..b.index_count, 0, 0..1);
            }
            Some(MeshStream::Flat(b)) => {
                pass.set_vertex_buffer(0, b.vertices.slice(..));
                pass.draw(0..b.vertex_count, 0..1);
            }
            None => return Err(missing("mesh stream")),
        }
    }
    stats.opaque_draws = phase.0.len();
    Ok(())
}

fn readback(
    device: Res<RenderDevice>,
    target: Res<Target>,
    mut encoder: ResMut<FrameEncoder>,
    mut output: ResMut<FrameOutput>,
) -> Result<(), RenderError> {
    let gpu = &device.0;
    let target = target
        .0
        .as_ref()
        .ok_or_else(|| RenderError::Readback("no render target".into()))?;
    let mut encoder = encoder.0.take().unwrap_or_else(|| {
        gpu.device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame"),
            })
    });
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture: &target.color,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &target.readback,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(target.padded_row),
                rows_per_image: Some(target.height),
            },
        },
        wgpu::Extent3d {
            width: target.width,
            height: target.height,
            depth_or_array_layers: 1,
        },
    );
    gpu.queue.submit([encoder.finish()]);

    let slice = target.readback.slice(..);
    let (sender, receiver) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |result| {
        let _ = sender.send(result);
    });
    gpu.device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| RenderError::Readback(e.to_string()))?;
    receiver
        .recv()
        .map_err(|e| RenderError::Readback(e.to_string()))?
        .map_err(|e| RenderError::Readback(e.to_string()))?;
    let row = (4 * target.width) as usize;
    let mut pixels = Vec::with_capacity(row * target.height as usize);
    {
        let mapped = slice
            .get_mapped_range()
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        for chunk in mapped.chunks_exact(target.padded_row as usize) {
            pixels.extend_from_slice(&chunk[..row]);
        }
    }
    target.readback.unmap();
    let image = RgbaImage::from_raw(target.width, target.height, pixels)
        .ok_or_else(|| RenderError::Readback("pixel count does not match the image size".into()))?;
    output.0 = Some(image);
    Ok(())
}
