//! The render-pipeline descriptor of a [`PipelineKey`]: entry points, layout, vertex
//! buffers, colour targets, blending and the depth test — per [`DrawVariant`] (the
//! ordinary draw, depth peeling's depth and colour draws, weighted blended
//! accumulation).

use super::key::{Alpha, DrawVariant, PipelineKey};
use super::layouts::PipelineLayouts;
use crate::gpu::data::{FlatExtraVertex, FlatVertex, SmoothExtraVertex, SmoothVertex};
use crate::gpu::formats::{ACCUM_FORMAT, DEPTH_FORMAT, REVEALAGE_FORMAT};
use lucent_scene::Shading;

const SMOOTH_ATTRIBUTES: [wgpu::VertexAttribute; 4] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x2, 3 => Float32x4];
const FLAT_ATTRIBUTES: [wgpu::VertexAttribute; 6] = wgpu::vertex_attr_array![
    0 => Float32x3, 1 => Float32x3, 2 => Float32x3, 3 => Float32x3, 4 => Float32x2, 5 => Float32x4
];
// The second vertex buffer of MAPS pipelines.
const SMOOTH_EXTRA_ATTRIBUTES: [wgpu::VertexAttribute; 2] =
    wgpu::vertex_attr_array![4 => Float32x2, 5 => Float32x4];
const FLAT_EXTRA_ATTRIBUTES: [wgpu::VertexAttribute; 1] = wgpu::vertex_attr_array![6 => Float32x2];

/// The blend state of `alpha`'s equation (see `lucent_scene::AlphaMode`): the colour's
/// factors apply to alpha too, except for Multiply, which keeps the target's alpha.
pub(crate) fn blend_state(alpha: Alpha) -> Option<wgpu::BlendState> {
    let factors = match alpha {
        Alpha::Opaque | Alpha::Mask => None,
        // SPEC §4: glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA).
        Alpha::Blend => Some((
            wgpu::BlendFactor::SrcAlpha,
            wgpu::BlendFactor::OneMinusSrcAlpha,
        )),
        Alpha::Premultiplied => Some((wgpu::BlendFactor::One, wgpu::BlendFactor::OneMinusSrcAlpha)),
        Alpha::Add => Some((wgpu::BlendFactor::SrcAlpha, wgpu::BlendFactor::One)),
        Alpha::Multiply => Some((wgpu::BlendFactor::Dst, wgpu::BlendFactor::Zero)),
    };
    factors.map(|(src_factor, dst_factor)| {
        let color = wgpu::BlendComponent {
            src_factor,
            dst_factor,
            operation: wgpu::BlendOperation::Add,
        };
        wgpu::BlendState {
            color,
            alpha: if alpha == Alpha::Multiply {
                wgpu::BlendComponent {
                    src_factor: wgpu::BlendFactor::Zero,
                    dst_factor: wgpu::BlendFactor::One,
                    operation: wgpu::BlendOperation::Add,
                }
            } else {
                color
            },
        }
    })
}

/// `src · a + dst · b` on colour and alpha alike.
fn both(src_factor: wgpu::BlendFactor, dst_factor: wgpu::BlendFactor) -> wgpu::BlendState {
    let c = wgpu::BlendComponent {
        src_factor,
        dst_factor,
        operation: wgpu::BlendOperation::Add,
    };
    wgpu::BlendState { color: c, alpha: c }
}

pub(crate) fn build_pipeline(
    device: &wgpu::Device,
    module: &wgpu::ShaderModule,
    layouts: &PipelineLayouts,
    key: PipelineKey,
    format: wgpu::TextureFormat,
    samples: u32,
) -> wgpu::RenderPipeline {
    let (vs, fs) = key.entry_points();
    let constants = key.constants();
    let label = key.label();
    let options = wgpu::PipelineCompilationOptions {
        constants: &constants,
        ..Default::default()
    };
    let layout = match (key.variant, key.deformed()) {
        (DrawVariant::PeelDepth { .. }, false) => &layouts.peel,
        (DrawVariant::PeelDepth { .. }, true) => &layouts.peel_deformed,
        (DrawVariant::Shadow | DrawVariant::ShadowTransmit, false) => &layouts.shadow,
        (DrawVariant::Shadow | DrawVariant::ShadowTransmit, true) => &layouts.shadow_deformed,
        (_, false) => &layouts.lit,
        (_, true) => &layouts.deformed,
    };
    let vertex_layout = vertex_layout(key.shading);
    let extra_layout = extra_layout(key.shading);
    let buffers = if key.maps {
        vec![Some(vertex_layout), Some(extra_layout)]
    } else {
        vec![Some(vertex_layout)]
    };
    let (targets, depth_compare, depth_write) = targets_and_depth(key, format);
    let shadow = key.variant == DrawVariant::Shadow;
    let transmit = key.variant == DrawVariant::ShadowTransmit;
    // The shadow pass: a slope-scaled depth bias of one texel's slope, away from the
    // light (reversed-Z: towards 0), SPEC §9; an opaque caster writes depth only.
    let bias = if shadow {
        wgpu::DepthBiasState {
            constant: 0,
            slope_scale: -1.0,
            clamp: 0.0,
        }
    } else {
        Default::default()
    };
    let fragment = (!shadow || key.alpha == Alpha::Mask).then(|| wgpu::FragmentState {
        module,
        entry_point: Some(fs),
        compilation_options: options.clone(),
        targets: &targets,
    });
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(&label),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some(vs),
            compilation_options: options.clone(),
            buffers: &buffers,
        },
        primitive: wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleList,
            front_face: wgpu::FrontFace::Ccw,
            // Translucent casters multiply every face they have.
            cull_mode: if transmit {
                None
            } else {
                key.faces.cull_mode()
            },
            ..Default::default()
        },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(depth_write),
            depth_compare: Some(depth_compare),
            stencil: Default::default(),
            bias,
        }),
        multisample: wgpu::MultisampleState {
            count: samples,
            ..Default::default()
        },
        fragment,
        multiview_mask: None,
        cache: None,
    })
}

/// The vertex buffer layout of a shading model's stream.
fn vertex_layout(shading: Shading) -> wgpu::VertexBufferLayout<'static> {
    match shading {
        Shading::Flat => wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<FlatVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &FLAT_ATTRIBUTES,
        },
        Shading::Gouraud | Shading::Phong => wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<SmoothVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &SMOOTH_ATTRIBUTES,
        },
    }
}

/// The layout of the second vertex buffer of `MAPS` pipelines.
fn extra_layout(shading: Shading) -> wgpu::VertexBufferLayout<'static> {
    match shading {
        Shading::Flat => wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<FlatExtraVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &FLAT_EXTRA_ATTRIBUTES,
        },
        Shading::Gouraud | Shading::Phong => wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<SmoothExtraVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &SMOOTH_EXTRA_ATTRIBUTES,
        },
    }
}

/// The colour targets, depth test and depth writes of `key`'s variant.
fn targets_and_depth(
    key: PipelineKey,
    format: wgpu::TextureFormat,
) -> (
    Vec<Option<wgpu::ColorTargetState>>,
    wgpu::CompareFunction,
    bool,
) {
    let main_target = |blend| {
        vec![Some(wgpu::ColorTargetState {
            format,
            blend,
            write_mask: wgpu::ColorWrites::ALL,
        })]
    };
    // Reversed-Z (see `lucent_scene::Camera::view`): nearer is greater.
    match key.variant {
        // Transparent draws test against depth but never write it (SPEC §4).
        DrawVariant::Main => (
            main_target(blend_state(key.alpha)),
            wgpu::CompareFunction::Greater,
            !key.alpha.is_blended(),
        ),
        // The nearest fragment behind the previous layer (the shader discards the
        // rest) into the layer's own depth target; no colour.
        DrawVariant::PeelDepth { .. } | DrawVariant::Shadow => {
            (Vec::new(), wgpu::CompareFunction::Greater, true)
        }
        // Translucent casters in front of the opaque ones multiply their transmittance
        // into the map (the product is order independent).
        DrawVariant::ShadowTransmit => (
            vec![Some(wgpu::ColorTargetState {
                format: crate::gpu::formats::COLOR_FORMAT,
                blend: Some(wgpu::BlendState {
                    color: wgpu::BlendComponent {
                        src_factor: wgpu::BlendFactor::Zero,
                        dst_factor: wgpu::BlendFactor::Src,
                        operation: wgpu::BlendOperation::Add,
                    },
                    alpha: wgpu::BlendComponent {
                        src_factor: wgpu::BlendFactor::Zero,
                        dst_factor: wgpu::BlendFactor::One,
                        operation: wgpu::BlendOperation::Add,
                    },
                }),
                write_mask: wgpu::ColorWrites::ALL,
            })],
            wgpu::CompareFunction::Greater,
            false,
        ),
        // Exactly the fragments of the layer, blended into the target.
        DrawVariant::PeelColor => (
            main_target(blend_state(key.alpha)),
            wgpu::CompareFunction::Equal,
            false,
        ),
        // Σ w·c̃, Σ w·α and Σ w·α·v added; Π (1 − α) multiplied.
        DrawVariant::WeightedAccum => (
            vec![
                Some(wgpu::ColorTargetState {
                    format: ACCUM_FORMAT,
                    blend: Some(both(wgpu::BlendFactor::One, wgpu::BlendFactor::One)),
                    write_mask: wgpu::ColorWrites::ALL,
                }),
                Some(wgpu::ColorTargetState {
                    format: REVEALAGE_FORMAT,
                    blend: Some(both(wgpu::BlendFactor::One, wgpu::BlendFactor::One)),
                    write_mask: wgpu::ColorWrites::ALL,
                }),
                Some(wgpu::ColorTargetState {
                    format: REVEALAGE_FORMAT,
                    blend: Some(both(
                        wgpu::BlendFactor::Zero,
                        wgpu::BlendFactor::OneMinusSrc,
                    )),
                    write_mask: wgpu::ColorWrites::ALL,
                }),
            ],
            wgpu::CompareFunction::Greater,
            false,
        ),
    }
}
