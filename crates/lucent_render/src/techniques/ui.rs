//! The screen-space layer (SPEC §10): every `Text` and `UiRect` (with its `UiImage`)
//! placed by a `ScreenPosition` or a `WorldLabel` (`labels.rs`), laid out by
//! `lucent_text` into quads, drawn over the finished
//! frame (after the transparent phase, into the resolved colour target) in one pass
//! with `Blend`.
//!
//! Glyph bitmaps live in one `R8Unorm` atlas: a glyph is rasterised and uploaded the
//! first time it is drawn and kept (`FrameStats::ui_glyphs_uploaded`); only when the
//! atlas fills up is it cleared and refilled with the glyphs of this frame. The layer
//! is laid out again when anything about it changed (an element, the target's size,
//! the fonts), and only the quads whose vertices differ from what the buffer holds are
//! uploaded (`FrameStats::ui_vertex_bytes_uploaded`); a layer that did not change costs
//! one pass over its elements (a hash) and no upload.

use super::Technique;
use super::ui_atlas::{ATLAS, Atlas, atlas_layout, new_atlas, place_glyphs};
use crate::error::RenderError;
use crate::gpu::RenderDevice;
use crate::gpu::shaders::UI_WGSL;
use crate::phase::record::{PassContext, PassTargets};
use crate::schedule::{RenderSet, timed};
use crate::view::frame::ViewSelect;
use crate::view::select::{FrameTarget, overlay_now, overlay_target};
use crate::view::target::Target;
use bevy_ecs::prelude::*;
use lucent_scene::{InheritedVisibility, ScreenPosition, Text, Textures, UiImage, UiRect};
use lucent_text::{Fonts, ScreenElement, ScreenItem, ScreenQuad, TextEngine};
use std::hash::{Hash, Hasher};

/// The screen-space layer in the frame.
pub(crate) const TECHNIQUE: Technique = Technique {
    install: |world| world.insert_resource(UiLayer::default()),
    per_view: |_, _| {},
    add_systems,
    after_readback: |_, _| Ok(()),
    forget: |world| {
        if let Some(mut layer) = world.get_resource_mut::<UiLayer>() {
            layer.signature = None;
        }
    },
};

fn add_systems(schedule: &mut Schedule) {
    schedule.add_systems(
        (timed!(prepare_ui), timed!(ui_pass).run_if(has_quads))
            .chain()
            .run_if(overlay_now)
            .in_set(RenderSet::Overlay),
    );
}

/// One vertex of a quad: clip position, colour, and the quad's pixel and atlas corners.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct UiVertex {
    clip: [f32; 2],
    color: [f32; 4],
    quad: [i32; 4],
}

/// The layer's state between frames.
#[derive(Resource, Default)]
pub(crate) struct UiLayer {
    engine: Option<TextEngine>,
    atlas: Option<Atlas>,
    pipeline: Option<(wgpu::TextureFormat, wgpu::RenderPipeline)>,
    layout: Option<wgpu::BindGroupLayout>,
    vertices: Option<wgpu::Buffer>,
    count: u32,
    /// What the vertices were made from (`None`: make them again).
    signature: Option<u64>,
    /// The fonts the engine and the atlas were made with (`Fonts::signature`).
    fonts: Option<u64>,
    /// What `vertices` holds, byte for byte (written again only where it differs).
    uploaded: Vec<u8>,
    /// The fonts of a world without a `Fonts` resource (made once).
    default_fonts: Option<Fonts>,
    /// The rectangles' images (group 1).
    images: super::ui_image::Images,
    /// The vertices as runs of one image each.
    runs: Vec<(std::ops::Range<u32>, Option<lucent_scene::TextureHandle>)>,
}

fn has_quads(layer: Res<UiLayer>) -> bool {
    layer.count > 0
}

/// The elements' hash with the target's size: equal means nothing to redo.
fn signature(items: &[ScreenItem<'_>], size: (u32, u32)) -> u64 {
    let mut h = std::hash::DefaultHasher::new();
    size.hash(&mut h);
    for item in items {
        item.entity.hash(&mut h);
        let p = item.position;
        (p.anchor, p.offset.to_array().map(f32::to_bits), p.z).hash(&mut h);
        match item.element {
            ScreenElement::Rect(r, image) => {
                (
                    0u8,
                    r.size.to_array().map(f32::to_bits),
                    r.color.to_array().map(f32::to_bits),
                    image.map(|h| h.0),
                )
                    .hash(&mut h);
            }
            ScreenElement::Text(t) => {
                (
                    1u8,
                    &t.text,
                    t.font.0,
                    t.size.to_bits(),
                    t.line_height.to_bits(),
                )
                    .hash(&mut h);
                (
                    t.color.to_array().map(f32::to_bits),
                    t.align,
                    t.wrap_width.map(f32::to_bits),
                )
                    .hash(&mut h);
            }
        }
    }
    h.finish()
}

type UiQuery<'w, 's> = Query<
    'w,
    's,
    (
        Entity,
        &'static ScreenPosition,
        Option<&'static Text>,
        Option<&'static UiRect>,
        Option<&'static InheritedVisibility>,
        Option<&'static UiImage>,
    ),
>;

/// Lays the layer out again when it changed: the glyphs new to the atlas uploaded,
/// the quads' vertices written. An element that breaks its rule is the frame's error
/// under `RenderOptions::strict`, else left out and reported (`FrameStats::skipped`).
#[allow(clippy::too_many_arguments)]
pub(crate) fn prepare_ui(
    (elements, labels): (UiQuery, super::labels::Labels),
    names: Query<&bevy_ecs::name::Name>,
    fonts: Option<Res<Fonts>>,
    options: Option<Res<crate::options::RenderOptions>>,
    (target, frame, select): (Res<Target>, Res<FrameTarget>, Option<Res<ViewSelect>>),
    device: Res<RenderDevice>,
    mut layer: ResMut<UiLayer>,
    (mut bindings, store): (
        ResMut<crate::assets::TextureBindings>,
        Option<Res<Textures>>,
    ),
    (mut reported, mut stats): (
        ResMut<crate::stats::Reported>,
        ResMut<crate::stats::FrameStats>,
    ),
) -> Result<(), RenderError> {
    let layer = &mut *layer;
    let fonts = match fonts.as_deref() {
        Some(fonts) => fonts,
        None => layer.default_fonts.get_or_insert_with(Fonts::default),
    };
    // The fonts by what they hold: a font added, or the resource inserted or removed,
    // even in a frame without elements, makes the engine and the atlas anew.
    let fonts_signature = fonts.signature();
    if layer.fonts != Some(fonts_signature) {
        layer.engine = None;
        layer.atlas = None;
        layer.signature = None;
        layer.fonts = Some(fonts_signature);
    }
    let strict = options.is_some_and(|o| o.strict);
    let mut items = Vec::new();
    let window = overlay_target(&target, &frame, select.as_deref())
        .ok()
        .map(|t| (t.width, t.height));
    let screen = elements
        .iter()
        .filter(|(.., visible, _)| visible.is_none_or(|v| v.0))
        .map(|(entity, position, text, rect, _, image)| {
            (entity, *position, text, rect, image.map(|i| i.0))
        });
    let placed = window.map(|w| labels.placed(w)).unwrap_or_default();
    for (entity, position, text, rect, image) in screen.chain(placed) {
        let start = items.len();
        lucent_text::push_items(
            &mut items,
            entity.index_u32(),
            position,
            text,
            (rect, image),
        );
        // (An image without a rectangle shows nothing, so it is not checked.)
        let unknown = image
            .filter(|_| rect.is_some())
            .filter(|&h| store.as_deref().is_none_or(|s| s.get(h).is_none()));
        let problem = items[start..]
            .iter()
            .find_map(|item| lucent_text::check_item(item, fonts.len()).err())
            .or(unknown
                .map(|h| format!("its UiImage's texture {} is not in the texture store", h.0)));
        if let Some(reason) = problem {
            let who = lucent_scene::entity_label(entity, names.get(entity).ok());
            if strict {
                return Err(RenderError::InvalidComponent {
                    entity: who,
                    reason,
                });
            }
            reported.skip(&mut stats, who, reason);
            items.truncate(start);
        }
    }
    if items.is_empty() {
        layer.count = 0;
        layer.signature = None;
        return Ok(());
    }
    let target = overlay_target(&target, &frame, select.as_deref())?;
    let size = (target.width, target.height);
    let signature = signature(&items, size);
    if layer.signature == Some(signature) {
        return Ok(());
    }
    if layer.engine.is_none() {
        let engine = TextEngine::new(fonts).map_err(|e| RenderError::InvalidComponent {
            entity: "the Fonts resource".to_owned(),
            reason: e.to_string(),
        })?;
        layer.engine = Some(engine);
    }
    let gpu = &device.0;
    let engine = layer
        .engine
        .as_mut()
        .ok_or_else(|| crate::error::missing("text engine"))?;
    let window = glam::Vec2::new(size.0 as f32, size.1 as f32);
    let quads = lucent_text::screen_quads(engine, &mut items, window).map_err(|e| {
        RenderError::InvalidComponent {
            entity: format!("entity {}", e.entity),
            reason: e.reason,
        }
    })?;
    let layout = layer
        .layout
        .get_or_insert_with(|| atlas_layout(&gpu.device))
        .clone();
    let atlas = layer
        .atlas
        .get_or_insert_with(|| new_atlas(&gpu.device, &layout));
    let (mut glyphs, mut glyph_bytes) = (0, 0);
    let mut placed = place_glyphs(
        engine,
        atlas,
        &quads,
        &gpu.queue,
        (&mut glyphs, &mut glyph_bytes),
    );
    if !placed {
        // Full: start it again with this frame's glyphs only (and their bitmaps only).
        *atlas = new_atlas(&gpu.device, &layout);
        engine.forget_bitmaps();
        // Only what the new atlas holds counts (the bytes sent to the old one too).
        glyphs = 0;
        placed = place_glyphs(
            engine,
            atlas,
            &quads,
            &gpu.queue,
            (&mut glyphs, &mut glyph_bytes),
        );
    }
    if !placed {
        return Err(RenderError::InvalidComponent {
            entity: "the screen-space layer".to_owned(),
            reason: format!("its glyphs do not fit a {ATLAS}×{ATLAS} atlas"),
        });
    }
    let image_bytes = layer.images.ensure(
        (&gpu.device, &gpu.queue),
        &layout,
        &mut bindings.0,
        store.as_deref(),
        &quads,
    )?;
    layer.runs = super::ui_image::runs(&quads);
    let vertices = vertices(&quads, atlas, window);
    let bytes: &[u8] = bytemuck::cast_slice(&vertices);
    let fits = layer
        .vertices
        .as_ref()
        .is_some_and(|b| b.size() >= bytes.len() as u64);
    if !fits {
        layer.vertices = Some(gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("ui vertices"),
            size: (bytes.len() as u64).next_power_of_two().max(256),
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        }));
        layer.uploaded.clear();
    }
    // Only the quads that differ from what the buffer holds: a changed character is
    // one quad, a longer string the quads from it on.
    let mut uploaded = 0u64;
    if let Some(buffer) = &layer.vertices {
        let old: &[u8] = &layer.uploaded;
        let quad = 6 * std::mem::size_of::<UiVertex>();
        let mut at = 0;
        while at < bytes.len() {
            let end = (at + quad).min(bytes.len());
            if old.get(at..end) == Some(&bytes[at..end]) {
                at = end;
                continue;
            }
            // A run of changed quads, written at once.
            let mut stop = end;
            while stop < bytes.len() {
                let next = (stop + quad).min(bytes.len());
                if old.get(stop..next) == Some(&bytes[stop..next]) {
                    break;
                }
                stop = next;
            }
            gpu.queue.write_buffer(buffer, at as u64, &bytes[at..stop]);
            uploaded += (stop - at) as u64;
            at = stop;
        }
    }
    layer.uploaded = bytes.to_vec();
    stats.ui_vertex_bytes_uploaded = uploaded;
    layer.count = vertices.len() as u32;
    layer.signature = Some(signature);
    stats.ui_glyphs_uploaded = glyphs;
    stats.bytes_uploaded += uploaded + glyph_bytes + image_bytes;
    Ok(())
}

/// Six vertices (two triangles) per quad, in clip space of a `window`-sized target.
fn vertices(quads: &[ScreenQuad], atlas: &Atlas, window: glam::Vec2) -> Vec<UiVertex> {
    let mut out = Vec::with_capacity(6 * quads.len());
    for q in quads {
        let slot = q.glyph.and_then(|k| atlas.slots.get(&k)).copied();
        let [ax, ay] = slot.map_or([-1, -1], |[x, y]| [x as i32, y as i32]);
        // An image's quad: z = −(width + 2) < −1 and w = height, in pixels.
        let quad = match q.image {
            Some(_) => [
                q.origin.x,
                q.origin.y,
                -(q.size.x as i32) - 2,
                q.size.y as i32,
            ],
            None => [q.origin.x, q.origin.y, ax, ay],
        };
        let lo = q.origin.as_vec2();
        let hi = lo + q.size;
        let clip = |x: f32, y: f32| [2.0 * x / window.x - 1.0, 1.0 - 2.0 * y / window.y];
        let color = q.color.to_array();
        for (x, y) in [
            (lo.x, lo.y),
            (lo.x, hi.y),
            (hi.x, lo.y),
            (hi.x, lo.y),
            (lo.x, hi.y),
            (hi.x, hi.y),
        ] {
            out.push(UiVertex {
                clip: clip(x, y),
                color,
                quad,
            });
        }
    }
    out
}

fn pipeline(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    format: wgpu::TextureFormat,
) -> wgpu::RenderPipeline {
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("ui.wgsl"),
        source: wgpu::ShaderSource::Wgsl(UI_WGSL.into()),
    });
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("ui"),
        // Group 0: the glyph atlas; group 1: a rectangle's image (same layout).
        bind_group_layouts: &[Some(layout), Some(layout)],
        immediate_size: 0,
    });
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("ui"),
        layout: Some(&pipeline_layout),
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs_ui"),
            compilation_options: Default::default(),
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<UiVertex>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &wgpu::vertex_attr_array![0 => Float32x2, 1 => Float32x4, 2 => Sint32x4],
            })],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: None,
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("fs_ui"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format,
                // SPEC §4's Blend, as the blended materials draw it.
                blend: crate::pipeline::descriptor::blend_state(crate::pipeline::Alpha::Blend),
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// Draws the layer's quads over the resolved colour target.
pub(crate) fn ui_pass(
    mut layer: ResMut<UiLayer>,
    device: Res<RenderDevice>,
    (frame, select): (Res<FrameTarget>, Option<Res<ViewSelect>>),
    mut context: PassContext,
) -> Result<(), RenderError> {
    let layer = &mut *layer;
    let (mut recorder, encoder) = context.recorder()?;
    let target = match select {
        Some(_) => frame
            .target
            .as_ref()
            .ok_or_else(|| crate::error::missing("frame image"))?,
        None => recorder.target,
    };
    let format = target.format;
    if layer.pipeline.as_ref().is_none_or(|(f, _)| *f != format) {
        let layout = layer
            .layout
            .get_or_insert_with(|| atlas_layout(&device.0.device));
        layer.pipeline = Some((format, pipeline(&device.0.device, layout, format)));
    }
    let missing = crate::error::missing;
    let (_, pipeline) = layer
        .pipeline
        .as_ref()
        .ok_or_else(|| missing("ui pipeline"))?;
    let atlas = layer.atlas.as_ref().ok_or_else(|| missing("glyph atlas"))?;
    let vertices = layer
        .vertices
        .as_ref()
        .ok_or_else(|| missing("ui vertices"))?;
    let color = [Some(crate::gpu::texture::color_attachment(
        &target.color_view,
        None,
        wgpu::LoadOp::Load,
    ))];
    let targets = PassTargets {
        color: &color,
        ..Default::default()
    };
    let mut pass = recorder.begin_pass(encoder, "ui", "ui", targets);
    pass.set_pipeline(pipeline);
    pass.set_bind_group(0, &atlas.group, &[]);
    pass.set_vertex_buffer(0, vertices.slice(..));
    for (range, image) in &layer.runs {
        let group = layer
            .images
            .group(*image)
            .ok_or_else(|| missing("a ui image group"))?;
        pass.set_bind_group(1, group, &[]);
        pass.draw(range.clone(), 0..1);
    }
    drop(pass);
    recorder.stats.passes_run.push("ui");
    recorder.stats.ui_quads = layer.count as usize / 6;
    Ok(())
}
