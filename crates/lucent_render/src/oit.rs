//! Order-independent transparency (`TransparencyMode::DepthPeeling`, `WeightedBlended`):
//! the targets, bind groups, composite pipeline and occlusion query their passes use
//! ([`OitTargets`]), and [`prepare_oit`], which makes them and the draws' pipeline
//! variants ready before the passes record (`oit_passes.rs`).
//!
//! Depth peeling with K layers keeps K + 1 depth targets: layer k's depth pass writes
//! target k, reading the opaque depth and target k − 1 (group 4); target K receives the
//! count pass, whose occlusion query tells whether any fragment lay behind layer K.
//! Weighted blending keeps an `Rgba16Float` accumulation and an `R16Float` revealage
//! target and composites them with `shaders/oit.wgsl`. Nothing here exists until a
//! camera asks for the mode, and the targets follow the frame's size.

use crate::RenderError;
use crate::pipeline::{Alpha, DEPTH_FORMAT, Pass};
use crate::pipeline_state::{ACCUM_FORMAT, REVEALAGE_FORMAT};
use crate::resources::{Pipelines, RenderDevice, Target, TransparentPhase, missing};
use crate::stats::FrameStats;
use bevy_ecs::prelude::*;
use lucent_scene::TransparencyMode;
use std::collections::HashMap;

/// The WGSL source of the weighted blended composite (`shaders/oit.wgsl`).
pub const OIT_WGSL: &str = include_str!("../../../shaders/oit.wgsl");

/// A texture and its view.
pub(crate) struct Attachment {
    _texture: wgpu::Texture,
    pub view: wgpu::TextureView,
}

fn attachment(
    device: &wgpu::Device,
    label: &str,
    (width, height): (u32, u32),
    format: wgpu::TextureFormat,
) -> Attachment {
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
        view_formats: &[],
    });
    let view = texture.create_view(&Default::default());
    Attachment {
        _texture: texture,
        view,
    }
}

/// The occlusion query of depth peeling's count pass and the buffers it is read
/// back through (by `Renderer::read_image`, which waits for the frame anyway).
pub(crate) struct OverflowQuery {
    pub set: wgpu::QuerySet,
    pub resolve: wgpu::Buffer,
    pub readback: wgpu::Buffer,
    /// The last submitted frame wrote the query and copied it into `readback`.
    pub pending: bool,
}

impl OverflowQuery {
    fn new(device: &wgpu::Device) -> Self {
        let buffer = |label, usage| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: 8,
                usage,
                mapped_at_creation: false,
            })
        };
        Self {
            set: device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("peel overflow"),
                ty: wgpu::QueryType::Occlusion,
                count: 1,
            }),
            resolve: buffer(
                "peel overflow resolve",
                wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            ),
            readback: buffer(
                "peel overflow readback",
                wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            ),
            pending: false,
        }
    }

    /// Waits for the frame that wrote the query and returns whether any sample passed
    /// (its value is nonzero iff one did; Vulkan's imprecise and GL's conservative
    /// queries give no exact count).
    pub fn read(&mut self, device: &wgpu::Device) -> Option<bool> {
        if !std::mem::take(&mut self.pending) {
            return None;
        }
        let slice = self.readback.slice(..);
        slice.map_async(wgpu::MapMode::Read, |_| {});
        device.poll(wgpu::PollType::wait_indefinitely()).ok()?;
        let value = slice
            .get_mapped_range()
            .ok()
            .map(|bytes| u64::from_le_bytes(bytes[..8].try_into().unwrap_or([0; 8])) != 0);
        self.readback.unmap();
        value
    }
}

/// Depth peeling's targets for one frame size and layer count.
pub(crate) struct PeelTargets {
    /// K + 1 depth targets.
    pub layers: Vec<Attachment>,
    /// Group 4 of layer k's depth pass (k = 0..=K): the opaque depth and layer k − 1
    /// (the opaque depth again for k = 0, unread).
    pub groups: Vec<wgpu::BindGroup>,
    key: (u64, u32),
}

/// Weighted blended OIT's targets and composite bind group for one frame size.
pub(crate) struct WeightedTargets {
    pub accum: Attachment,
    pub alpha_accum: Attachment,
    pub revealage: Attachment,
    pub group: wgpu::BindGroup,
    key: u64,
}

/// Everything the order-independent modes keep between frames.
#[derive(Resource, Default)]
pub(crate) struct OitTargets {
    pub peel: Option<PeelTargets>,
    pub weighted: Option<WeightedTargets>,
    pub overflow: Option<OverflowQuery>,
    composite_layout: Option<wgpu::BindGroupLayout>,
    /// The composite pipelines (colour, then alpha) per colour format.
    composites: HashMap<wgpu::TextureFormat, [wgpu::RenderPipeline; 2]>,
    /// Weighted blending: the transparent draws split into the accumulated ones (Blend,
    /// Premultiplied) and the rest (Add, Multiply), remade when the phase changes.
    pub split: (
        Vec<crate::resources::DrawItem>,
        Vec<crate::resources::DrawItem>,
    ),
}

impl OitTargets {
    /// The composite pipelines (colour, then alpha) for the target's format (after
    /// `prepare_oit`).
    pub fn composite(&self, format: wgpu::TextureFormat) -> Option<&[wgpu::RenderPipeline; 2]> {
        self.composites.get(&format)
    }

    fn composite_layout(&mut self, device: &wgpu::Device) -> &wgpu::BindGroupLayout {
        self.composite_layout.get_or_insert_with(|| {
            let texture = |binding| wgpu::BindGroupLayoutEntry {
                binding,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: false },
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                count: None,
            };
            device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("oit composite"),
                entries: &[texture(0), texture(1), texture(2)],
            })
        })
    }

    fn ensure_composite(&mut self, device: &wgpu::Device, format: wgpu::TextureFormat) {
        if self.composites.contains_key(&format) {
            return;
        }
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("oit.wgsl"),
            source: wgpu::ShaderSource::Wgsl(OIT_WGSL.into()),
        });
        let group = self.composite_layout(device);
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("oit composite"),
            bind_group_layouts: &[Some(group)],
            immediate_size: 0,
        });
        let component = |src_factor, dst_factor| wgpu::BlendComponent {
            src_factor,
            dst_factor,
            operation: wgpu::BlendOperation::Add,
        };
        use wgpu::BlendFactor::{One, OneMinusSrcAlpha, Zero};
        let build = |entry: &str, blend: wgpu::BlendState, write_mask| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(entry),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs_fullscreen"),
                    compilation_options: Default::default(),
                    buffers: &[],
                },
                primitive: Default::default(),
                depth_stencil: None,
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some(entry),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format,
                        blend: Some(blend),
                        write_mask,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let pipeline = [
            build(
                "fs_composite_color",
                wgpu::BlendState {
                    color: component(One, OneMinusSrcAlpha),
                    alpha: component(Zero, OneMinusSrcAlpha),
                },
                wgpu::ColorWrites::ALL,
            ),
            build(
                "fs_composite_alpha",
                wgpu::BlendState {
                    color: component(Zero, One),
                    alpha: component(One, One),
                },
                wgpu::ColorWrites::ALPHA,
            ),
        ];
        self.composites.insert(format, pipeline);
    }
}

/// Makes the targets, bind groups and pipeline variants of this frame's
/// order-independent mode ready (nothing for the other modes, and nothing new while
/// the size, mode and draws stay).
pub(crate) fn prepare_oit(
    device: Res<RenderDevice>,
    target: Res<Target>,
    visibility: Res<crate::queue::Visibility>,
    phase: Res<TransparentPhase>,
    mut pipelines: ResMut<Pipelines>,
    mut oit: ResMut<OitTargets>,
    mut stats: ResMut<FrameStats>,
) -> Result<(), RenderError> {
    let mode = visibility
        .mode()
        .ok_or_else(|| missing("the frame's inputs"))?;
    if phase.0.is_empty() {
        return Ok(());
    }
    let passes: &[Pass] = match mode {
        TransparencyMode::DepthPeeling { .. } => &[
            Pass::PeelDepth { first: true },
            Pass::PeelDepth { first: false },
            Pass::PeelColor,
        ],
        TransparencyMode::WeightedBlended => &[Pass::WeightedAccum],
        _ => return Ok(()),
    };
    let gpu = &device.0;
    let target = target.0.as_ref().ok_or_else(|| missing("target"))?;
    let oit = &mut *oit;
    // The draws' pipeline variants (and weighted blending's split) change only with the
    // phase, which a change of mode, format or draws rebuilds.
    if phase.is_changed() {
        if mode == TransparencyMode::WeightedBlended {
            oit.split = phase
                .0
                .iter()
                .cloned()
                .partition(|i| matches!(i.key.alpha, Alpha::Blend | Alpha::Premultiplied));
        }
        for item in &phase.0 {
            for &pass in passes {
                // Add and Multiply are order independent: drawn as they are after the
                // weighted composite.
                if pass == Pass::WeightedAccum
                    && !matches!(item.key.alpha, Alpha::Blend | Alpha::Premultiplied)
                {
                    continue;
                }
                if pipelines.0.ensure(&gpu.device, item.key.in_pass(pass)) {
                    stats.pipelines_created += 1;
                }
            }
        }
    }
    let size = (target.width, target.height);
    match mode {
        TransparencyMode::DepthPeeling { layers } => {
            let key = (target.id, layers);
            if oit.peel.as_ref().is_none_or(|p| p.key != key) {
                let layer_targets: Vec<Attachment> = (0..=layers)
                    .map(|k| {
                        attachment(&gpu.device, &format!("peel layer {k}"), size, DEPTH_FORMAT)
                    })
                    .collect();
                let groups = (0..=layers as usize)
                    .map(|k| {
                        let previous = match k {
                            0 => &target.depth_view,
                            _ => &layer_targets[k - 1].view,
                        };
                        gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
                            label: Some("peel"),
                            layout: &pipelines.0.peel_layout,
                            entries: &[
                                wgpu::BindGroupEntry {
                                    binding: 0,
                                    resource: wgpu::BindingResource::TextureView(
                                        &target.depth_view,
                                    ),
                                },
                                wgpu::BindGroupEntry {
                                    binding: 1,
                                    resource: wgpu::BindingResource::TextureView(previous),
                                },
                            ],
                        })
                    })
                    .collect();
                oit.peel = Some(PeelTargets {
                    layers: layer_targets,
                    groups,
                    key,
                });
            }
            if oit.overflow.is_none() {
                oit.overflow = Some(OverflowQuery::new(&gpu.device));
            }
        }
        TransparencyMode::WeightedBlended => {
            oit.ensure_composite(&gpu.device, target.format);
            if oit.weighted.as_ref().is_none_or(|w| w.key != target.id) {
                let accum = attachment(&gpu.device, "oit accumulation", size, ACCUM_FORMAT);
                let alpha_accum = attachment(
                    &gpu.device,
                    "oit alpha accumulation",
                    size,
                    REVEALAGE_FORMAT,
                );
                let revealage = attachment(&gpu.device, "oit revealage", size, REVEALAGE_FORMAT);
                let layout = oit.composite_layout(&gpu.device);
                let group = gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("oit composite"),
                    layout,
                    entries: &[
                        wgpu::BindGroupEntry {
                            binding: 0,
                            resource: wgpu::BindingResource::TextureView(&accum.view),
                        },
                        wgpu::BindGroupEntry {
                            binding: 1,
                            resource: wgpu::BindingResource::TextureView(&alpha_accum.view),
                        },
                        wgpu::BindGroupEntry {
                            binding: 2,
                            resource: wgpu::BindingResource::TextureView(&revealage.view),
                        },
                    ],
                });
                oit.weighted = Some(WeightedTargets {
                    accum,
                    alpha_accum,
                    revealage,
                    group,
                    key: target.id,
                });
            }
        }
        _ => {}
    }
    Ok(())
}
