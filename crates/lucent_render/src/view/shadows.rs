//! The frame's shadow inputs (SPEC §9), made by `prepare_lights`: which lights have
//! shadows (at most [`MAX_SHADOWED_LIGHTS`] slots), where their maps look
//! (`lucent_scene::shadow_views`, the fitting the reference shares), the array of maps,
//! its comparison sampler, and the two buffers the lit shader reads. The shadow
//! technique (`techniques/shadows.rs`) renders into the maps; nothing here draws.
//!
//! A frame without lights with shadows keeps only a two-layer 1 × 1 placeholder array
//! and one-element buffers, which group 0 needs bound.

use crate::gpu::data::{ShadowLightData, ShadowViewData};
use crate::gpu::formats::DEPTH_FORMAT;
use bevy_ecs::prelude::*;
use glam::{DMat4, Mat4};
use lucent_scene::shadow_views::{ShadowCaster, ShadowLayout, ShadowLayoutKind};
use lucent_scene::{Aabb, MAX_SHADOWED_LIGHTS, ShadowBias, ShadowSettings};

/// One light with shadows this frame, by slot.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct ShadowedLight {
    /// Its index in the light buffer.
    pub light: usize,
    pub settings: ShadowSettings,
    pub layout: ShadowLayout,
    /// Its first layer in the map array (one layer per view).
    pub first_layer: u32,
    /// Per view: world to clip (f32), what a map's content depends on.
    pub world: Vec<Mat4>,
    /// Per view: camera-relative position to clip, what the passes draw with.
    pub relative: Vec<Mat4>,
}

/// One array of layers, each `size` texels square: sampled whole, drawn per layer.
pub(crate) struct LayerArray {
    pub sampled: wgpu::TextureView,
    /// One render-attachment view per layer.
    pub layers: Vec<wgpu::TextureView>,
}

/// The map arrays: per view, the opaque casters' depth, and — while a translucent
/// caster casts — the translucent casters' transmittance (their product, RGB) and the
/// nearest one's depth; 1 × 1 placeholders otherwise.
pub(crate) struct ShadowMaps {
    pub size: u32,
    pub count: u32,
    /// Counts the arrays made: a new one holds nothing yet.
    pub generation: u64,
    pub depth: LayerArray,
    /// Whether `transmittance` and `translucent_depth` are real (not placeholders).
    pub translucent: bool,
    pub transmittance: LayerArray,
    pub translucent_depth: LayerArray,
}

/// What group 0 binds for shadows, and the shadowed lights the technique renders.
#[derive(Resource, Default)]
pub(crate) struct ShadowInputs {
    pub lights: Vec<ShadowedLight>,
    pub maps: Option<ShadowMaps>,
    pub sampler: Option<wgpu::Sampler>,
    /// The same comparison filtered bilinearly (the PCF taps).
    pub filtered: Option<wgpu::Sampler>,
    pub light_buffer: Option<wgpu::Buffer>,
    pub view_buffer: Option<wgpu::Buffer>,
    light_contents: Vec<u8>,
    view_contents: Vec<u8>,
    /// A texture or buffer was replaced this frame: group 0 must be rebuilt.
    pub replaced: bool,
    /// The box of everything drawn and whether a translucent caster casts, as of the
    /// last frame an instance changed (`prepare_lights` keeps it).
    pub scene: Option<(Option<Aabb>, bool)>,
}

/// A light that asks for shadows: its index in the light buffer, what it is, and its
/// settings (in the buffer's order: points, directionals, spots).
pub(crate) type Candidate = (usize, ShadowCaster, ShadowSettings);

/// `bounds`' world box of everything drawn, or `None` for an empty scene.
pub(crate) fn scene_box(bounds: impl Iterator<Item = Aabb>) -> Option<Aabb> {
    bounds.reduce(|a, b| Aabb {
        min: a.min.min(b.min),
        max: a.max.max(b.max),
    })
}

impl ShadowInputs {
    /// Fits the maps of (at most four) `candidates` for `view`, sizes the array and
    /// writes the buffers that changed; returns the bytes written.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        view: &super::frame::FrameView,
        candidates: &[Candidate],
        (scene, translucent): (Option<Aabb>, bool),
    ) -> u64 {
        self.replaced = false;
        self.lights.clear();
        let eye = view.camera.position.as_dvec3();
        // A map no larger than the adapter's textures (2048 on downlevel ones).
        let largest = device.limits().max_texture_dimension_2d;
        if let Some(scene) = scene {
            let mut first_layer = 0;
            for &(light, caster, mut settings) in candidates.iter().take(MAX_SHADOWED_LIGHTS) {
                while settings.resolution > largest && settings.resolution > 1 {
                    settings.resolution /= 2;
                }
                let layout =
                    ShadowLayout::fit(caster, &settings, &view.placed, view.aspect as f64, &scene);
                let world: Vec<Mat4> = layout
                    .views
                    .iter()
                    .map(|v| v.view_projection.as_mat4())
                    .collect();
                let relative = layout
                    .views
                    .iter()
                    .map(|v| (v.view_projection * DMat4::from_translation(eye)).as_mat4())
                    .collect();
                let count = layout.views.len() as u32;
                self.lights.push(ShadowedLight {
                    light,
                    settings,
                    layout,
                    first_layer,
                    world,
                    relative,
                });
                first_layer += count;
            }
        }
        let layers: u32 = self.lights.iter().map(|l| l.world.len() as u32).sum();
        let size = self
            .lights
            .iter()
            .map(|l| l.settings.resolution)
            .max()
            .unwrap_or(1);
        // GL makes a one-layer texture a plain 2D one, and a square one with a multiple of
        // six layers a cube map (wgpu's GL backend fixes the kind at creation): neither
        // can be sampled as an array, so keep at least two layers and never a multiple
        // of six.
        let mut count = layers.max(2);
        if count.is_multiple_of(6) {
            count += 1;
        }
        let translucent = translucent && !self.lights.is_empty();
        if self
            .maps
            .as_ref()
            .is_none_or(|m| m.size != size || m.count != count || m.translucent != translucent)
        {
            let generation = self.maps.as_ref().map_or(0, |m| m.generation + 1);
            self.maps = Some(ShadowMaps {
                size,
                count,
                generation,
                depth: make_array(device, size, count, DEPTH_FORMAT),
                translucent,
                transmittance: make_array(
                    device,
                    if translucent { size } else { 1 },
                    if translucent { count } else { 2 },
                    TRANSMITTANCE_FORMAT,
                ),
                translucent_depth: make_array(
                    device,
                    if translucent { size } else { 1 },
                    if translucent { count } else { 2 },
                    DEPTH_FORMAT,
                ),
            });
            self.replaced = true;
        }
        if self.sampler.is_none() || self.filtered.is_none() {
            self.sampler = Some(device.create_sampler(&wgpu::SamplerDescriptor {
                label: Some("shadow comparison"),
                compare: Some(wgpu::CompareFunction::GreaterEqual),
                ..Default::default()
            }));
            self.filtered = Some(device.create_sampler(&wgpu::SamplerDescriptor {
                label: Some("shadow comparison, filtered"),
                compare: Some(wgpu::CompareFunction::GreaterEqual),
                mag_filter: wgpu::FilterMode::Linear,
                min_filter: wgpu::FilterMode::Linear,
                ..Default::default()
            }));
            self.replaced = true;
        }
        let lights: Vec<ShadowLightData> = self
            .lights
            .iter()
            .map(|l| light_data(l, size, translucent))
            .collect();
        let views: Vec<ShadowViewData> = self
            .lights
            .iter()
            .flat_map(|l| {
                l.layout
                    .views
                    .iter()
                    .zip(&l.relative)
                    .map(move |(v, clip)| {
                        let origin = (v.origin - eye).as_vec3();
                        ShadowViewData {
                            clip: clip.to_cols_array_2d(),
                            axis: v.axis.as_vec3().extend(v.texel as f32).to_array(),
                            origin: origin
                                .extend(if v.perspective { 1.0 } else { 0.0 })
                                .to_array(),
                        }
                    })
            })
            .collect();
        let mut written = 0;
        written += write(
            device,
            queue,
            (&mut self.light_buffer, &mut self.light_contents),
            bytemuck::cast_slice(&lights),
            std::mem::size_of::<ShadowLightData>(),
            &mut self.replaced,
        );
        written += write(
            device,
            queue,
            (&mut self.view_buffer, &mut self.view_contents),
            bytemuck::cast_slice(&views),
            std::mem::size_of::<ShadowViewData>(),
            &mut self.replaced,
        );
        written
    }
}

fn light_data(l: &ShadowedLight, size: u32, translucent: bool) -> ShadowLightData {
    let mut splits = [0.0f32; 4];
    for (s, d) in splits.iter_mut().zip(&l.layout.splits) {
        *s = *d as f32;
    }
    let (normal, depth, auto) = match l.settings.bias {
        ShadowBias::Auto => (0.0, 0.0, 1),
        ShadowBias::Manual { depth, normal } => (normal, depth, 0),
    };
    let res = l.settings.resolution as f32;
    ShadowLightData {
        layers: [
            l.first_layer as f32,
            l.world.len() as f32,
            l.settings.filter.radius() as f32,
            match l.layout.kind {
                ShadowLayoutKind::Cascades => 0.0,
                ShadowLayoutKind::Perspective => 1.0,
                ShadowLayoutKind::Cube => 2.0,
            },
        ],
        splits,
        bias: [normal, depth, res, res / size as f32],
        light: [l.light as u32, auto, u32::from(translucent), 0],
    }
}

/// The format of the transmittance maps: RGB products of `1 − α` and colours.
pub(crate) const TRANSMITTANCE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

fn make_array(
    device: &wgpu::Device,
    size: u32,
    count: u32,
    format: wgpu::TextureFormat,
) -> LayerArray {
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("shadow maps"),
        size: wgpu::Extent3d {
            width: size,
            height: size,
            depth_or_array_layers: count,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
        view_formats: &[],
    });
    let sampled = texture.create_view(&wgpu::TextureViewDescriptor {
        label: Some("shadow maps"),
        dimension: Some(wgpu::TextureViewDimension::D2Array),
        ..Default::default()
    });
    let layers = (0..count)
        .map(|layer| {
            texture.create_view(&wgpu::TextureViewDescriptor {
                label: Some("shadow map layer"),
                dimension: Some(wgpu::TextureViewDimension::D2),
                base_array_layer: layer,
                array_layer_count: Some(1),
                ..Default::default()
            })
        })
        .collect();
    LayerArray { sampled, layers }
}

/// Writes `bytes` into the storage buffer of `slot` (grown, and `replaced` set, when it
/// is too small; at least one element of `element` bytes) unless it holds them already.
fn write(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    (buffer, contents): (&mut Option<wgpu::Buffer>, &mut Vec<u8>),
    bytes: &[u8],
    element: usize,
    replaced: &mut bool,
) -> u64 {
    let needed = bytes.len().max(element) as u64;
    if buffer.as_ref().is_none_or(|b| b.size() < needed) {
        *buffer = Some(device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("shadow data"),
            size: needed.next_power_of_two(),
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        }));
        contents.clear();
        *replaced = true;
    }
    if contents.as_slice() == bytes || bytes.is_empty() {
        return 0;
    }
    if let Some(buffer) = buffer {
        queue.write_buffer(buffer, 0, bytes);
    }
    contents.clear();
    contents.extend_from_slice(bytes);
    bytes.len() as u64
}
