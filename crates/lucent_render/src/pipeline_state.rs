//! The render-pipeline state of a [`PipelineKey`]: entry points, layout, vertex
//! buffers, colour targets, blending and the depth test — per pass of the frame
//! ([`Pass`]: the main passes, depth peeling's depth and colour passes, weighted blended
//! accumulation).

use crate::gpu_types::{FlatVertex, SmoothVertex};
use crate::pipeline::{Alpha, DEPTH_FORMAT, Faces, LightKinds, Pass, PipelineKey};
use lucent_scene::LightingModel;
use lucent_scene::Shading;

/// Weighted blended OIT's accumulation target: `Σ w·c̃` and `Σ w·α`.
pub const ACCUM_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// Weighted blended OIT's alpha-value accumulation target `Σ w·α·v` and its revealage
/// target `Π (1 − α)`.
pub const REVEALAGE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R16Float;

const SMOOTH_ATTRIBUTES: [wgpu::VertexAttribute; 4] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x2, 3 => Float32x4];
const FLAT_ATTRIBUTES: [wgpu::VertexAttribute; 6] = wgpu::vertex_attr_array![
    0 => Float32x3, 1 => Float32x3, 2 => Float32x3, 3 => Float32x3, 4 => Float32x2, 5 => Float32x4
];

/// The pipeline layouts a key may use.
pub(crate) struct Layouts<'a> {
    pub lit: &'a wgpu::PipelineLayout,
    pub deformed: &'a wgpu::PipelineLayout,
    pub peel: &'a wgpu::PipelineLayout,
    pub peel_deformed: &'a wgpu::PipelineLayout,
}

/// The blend state of `alpha`'s equation (see `lucent_scene::AlphaMode`): the colour's
/// factors apply to alpha too, except for Multiply, which keeps the target's alpha.
fn blend_state(alpha: Alpha) -> Option<wgpu::BlendState> {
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
    layouts: &Layouts<'_>,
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
    let layout = match (key.pass, key.deformed()) {
        (Pass::PeelDepth { .. }, false) => layouts.peel,
        (Pass::PeelDepth { .. }, true) => layouts.peel_deformed,
        (_, false) => layouts.lit,
        (_, true) => layouts.deformed,
    };
    let vertex_layout = match key.shading {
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
    };
    let main_target = |blend| {
        vec![Some(wgpu::ColorTargetState {
            format,
            blend,
            write_mask: wgpu::ColorWrites::ALL,
        })]
    };
    // Reversed-Z (see `lucent_scene::Camera::view`): nearer is greater.
    let (targets, depth_compare, depth_write) = match key.pass {
        // Transparent draws test against depth but never write it (SPEC §4).
        Pass::Main => (
            main_target(blend_state(key.alpha)),
            wgpu::CompareFunction::Greater,
            !key.alpha.is_blended(),
        ),
        // The nearest fragment behind the previous layer (the shader discards the
        // rest) into the layer's own depth target; no colour.
        Pass::PeelDepth { .. } => (Vec::new(), wgpu::CompareFunction::Greater, true),
        // Exactly the fragments of the layer, blended into the target.
        Pass::PeelColor => (
            main_target(blend_state(key.alpha)),
            wgpu::CompareFunction::Equal,
            false,
        ),
        // Σ w·c̃, Σ w·α and Σ w·α·v added; Π (1 − α) multiplied.
        Pass::WeightedAccum => (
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
    };
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(&label),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some(vs),
            compilation_options: options.clone(),
            buffers: &[Some(vertex_layout)],
        },
        primitive: wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleList,
            front_face: wgpu::FrontFace::Ccw,
            cull_mode: key.faces.cull_mode(),
            ..Default::default()
        },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(depth_write),
            depth_compare: Some(depth_compare),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: wgpu::MultisampleState {
            count: samples,
            ..Default::default()
        },
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some(fs),
            compilation_options: options,
            targets: &targets,
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// Every distinct key the renderer can ask for (see `PipelineKey::all`).
pub(crate) fn all_keys() -> Vec<PipelineKey> {
    let mut keys = Vec::new();
    for shading in Shading::ALL {
        for lighting in [
            LightingModel::Phong,
            LightingModel::BlinnPhong,
            LightingModel::CookTorrance,
        ] {
            for unlit in [false, true] {
                for lights in LightKinds::all() {
                    for (textured, emissive_textured) in
                        [(false, false), (true, false), (false, true), (true, true)]
                    {
                        for specular in [false, true] {
                            for alpha in [
                                Alpha::Opaque,
                                Alpha::Mask,
                                Alpha::Blend,
                                Alpha::Premultiplied,
                                Alpha::Add,
                                Alpha::Multiply,
                            ] {
                                for faces in Faces::ALL {
                                    keys.push(PipelineKey::new(
                                        shading,
                                        lighting,
                                        unlit,
                                        lights,
                                        textured,
                                        emissive_textured,
                                        specular,
                                        alpha,
                                        faces,
                                    ));
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    // Deformation and the order-independent passes are orthogonal to the material axes
    // (their own entry points and constants): every combination with each shading,
    // alpha, faces and texture, under Phong with every light kind.
    let lit = |shading, alpha, faces, textured| {
        let all = LightKinds::all().last().unwrap_or(LightKinds::NONE);
        PipelineKey::new(
            shading,
            LightingModel::Phong,
            false,
            all,
            textured,
            false,
            true,
            alpha,
            faces,
        )
    };
    for shading in Shading::ALL {
        for faces in Faces::ALL {
            for textured in [false, true] {
                for alpha in [Alpha::Opaque, Alpha::Mask, Alpha::Blend] {
                    for (skinned, morphed) in [(true, false), (false, true), (true, true)] {
                        keys.push(
                            lit(shading, alpha, faces, textured).with_deform(skinned, morphed),
                        );
                    }
                }
                for alpha in [
                    Alpha::Blend,
                    Alpha::Premultiplied,
                    Alpha::Add,
                    Alpha::Multiply,
                ] {
                    let weighted = matches!(alpha, Alpha::Blend | Alpha::Premultiplied);
                    for skinned in [false, true] {
                        let key = lit(shading, alpha, faces, textured).with_deform(skinned, false);
                        for pass in [
                            Pass::PeelDepth { first: true },
                            Pass::PeelDepth { first: false },
                            Pass::PeelColor,
                            Pass::WeightedAccum,
                        ] {
                            if pass != Pass::WeightedAccum || weighted {
                                keys.push(key.in_pass(pass));
                            }
                        }
                    }
                }
            }
        }
    }
    keys.sort();
    keys.dedup();
    keys
}
