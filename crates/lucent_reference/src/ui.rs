//! SPEC §10 in the reference: the screen-space layer over the finished 3D image. Each
//! quad of `lucent_text::screen_quads` — the same layout and the same glyph coverage
//! bitmaps the GPU's atlas holds — covers the pixels whose centres lie inside it and
//! blends its colour (a glyph's alpha times its coverage) into the 8-bit target with
//! `Blend`, one quad after another.

use crate::ReferenceImage;
use crate::composite::blend;
use crate::encoding::TargetEncoding;
use crate::error::ExtractError;
use bevy_ecs::world::World;
use lucent_scene::{AlphaMode, OutputEncoding, ScreenPosition, Text, UiRect};
use lucent_text::{Fonts, ScreenItem, TextEngine, push_items, screen_quads};

/// The visible `WorldLabel`s of `world` placed on a `window`-sized image, each through
/// its camera's view (SPEC §10), with the world matrices this renderer composes.
fn labels(world: &World, window: (u32, u32)) -> Vec<(bevy_ecs::entity::Entity, ScreenPosition)> {
    let Some(mut q) = world.try_query::<(bevy_ecs::entity::Entity, &lucent_scene::WorldLabel)>()
    else {
        return Vec::new();
    };
    let views = lucent_scene::camera_views(world, window);
    let frame = |e| {
        crate::frames::entity_frame(world, e)
            .ok()
            .map(|m| lucent_scene::GlobalTransform(m.as_mat4()))
    };
    let mut out = Vec::new();
    for (entity, label) in q.iter(world) {
        let screen = world.get::<ScreenPosition>(entity).is_some();
        if screen || !lucent_scene::is_visible(world, entity) {
            continue;
        }
        let view = match label.camera {
            Some(camera) => views.iter().find(|v| v.entity == camera),
            None => views.first(),
        };
        let Some(view) = view else { continue };
        let (Some(camera), Some(camera_frame), Some(global)) = (
            world.get::<lucent_scene::Camera>(view.entity),
            frame(view.entity),
            frame(entity),
        ) else {
            continue;
        };
        let camera = camera.placed(&camera_frame);
        if camera.validate().is_err() {
            continue;
        }
        if let Some(position) = label.screen_position(&global, &camera, view.rect, window) {
            out.push((entity, position));
        }
    }
    out
}

/// The `UiImage` of `entity`, if any.
fn image_of(
    world: &World,
    entity: bevy_ecs::entity::Entity,
) -> Option<lucent_scene::TextureHandle> {
    world.get::<lucent_scene::UiImage>(entity).map(|i| i.0)
}

/// The base-level texel of `texture` that pixel `(px, py)` of an image quad shows
/// (SPEC §10: the one under the pixel's centre), decoded to linear RGBA.
fn image_texel(
    texture: &lucent_scene::Texture,
    quad: &lucent_text::ScreenQuad,
    (px, py): (i32, i32),
) -> [f64; 4] {
    let base = &texture.levels()[0];
    let tx = lucent_scene::image_texel(px as u32, quad.size.x as u32, base.width);
    let ty = lucent_scene::image_texel(py as u32, quad.size.y as u32, base.height);
    crate::sampling::texel(texture, base, tx as i64, ty as i64).to_array()
}

/// Draws `world`'s screen-space layer over `image` (encoded as `output`).
pub(crate) fn composite(
    world: &World,
    image: &mut ReferenceImage,
    output: OutputEncoding,
) -> Result<(), ExtractError> {
    // The optional components are read per entity: `try_query` finds nothing when one
    // was never registered in the world (a HUD of text without rectangles).
    let mut items: Vec<ScreenItem> = Vec::new();
    if let Some(mut q) = world.try_query::<(bevy_ecs::entity::Entity, &ScreenPosition)>() {
        for (entity, position) in q.iter(world) {
            if lucent_scene::is_visible(world, entity) {
                let (text, rect) = (world.get::<Text>(entity), world.get::<UiRect>(entity));
                let rect = (rect, image_of(world, entity));
                push_items(&mut items, entity.index_u32(), *position, text, rect);
            }
        }
    }
    for (entity, position) in labels(world, (image.width, image.height)) {
        let (text, rect) = (world.get::<Text>(entity), world.get::<UiRect>(entity));
        let rect = (rect, image_of(world, entity));
        push_items(&mut items, entity.index_u32(), position, text, rect);
    }
    if items.is_empty() {
        return Ok(());
    }
    let default_fonts = Fonts::default();
    let fonts = world.get_resource::<Fonts>().unwrap_or(&default_fonts);
    let invalid =
        |entity: String, reason: String| ExtractError::InvalidComponent { entity, reason };
    let mut engine =
        TextEngine::new(fonts).map_err(|e| invalid("the Fonts resource".into(), e.to_string()))?;
    let (w, h) = (image.width as i32, image.height as i32);
    let window = glam::Vec2::new(w as f32, h as f32);
    let quads = screen_quads(&mut engine, &mut items, window)
        .map_err(|e| invalid(format!("{}", e.entity), e.reason))?;
    let store = world.get_resource::<lucent_scene::Textures>();
    for quad in quads {
        let bitmap = quad.glyph.and_then(|key| engine.bitmap(key));
        let texture = match quad.image {
            Some(handle) => Some(
                store
                    .and_then(|s| s.get(handle))
                    .ok_or(ExtractError::MissingTexture(handle.0))?,
            ),
            None => None,
        };
        let (x0, y0) = (quad.origin.x, quad.origin.y);
        // Whole pixels: [origin, origin + size).
        let x1 = x0 + quad.size.x as i32;
        let y1 = y0 + quad.size.y as i32;
        for y in y0.max(0)..y1.min(h) {
            for x in x0.max(0)..x1.min(w) {
                let coverage = match &bitmap {
                    Some(b) => {
                        b.coverage[((y - y0) as u32 * b.width + (x - x0) as u32) as usize] as f64
                            / 255.0
                    }
                    None => 1.0,
                };
                let mut color = quad.color.as_dvec4().to_array().map(|c| c.clamp(0.0, 1.0));
                if let Some(texture) = texture {
                    let texel = image_texel(texture, &quad, (x - x0, y - y0));
                    for (c, t) in color.iter_mut().zip(texel) {
                        *c *= t;
                    }
                }
                let alpha = color[3] * coverage;
                let i = (y * w + x) as usize;
                // What the target holds (the resolved bytes, under multisampling).
                let dst = output.decode_pixel(image.rgba.get_pixel(x as u32, y as u32).0);
                let out: [f64; 4] = std::array::from_fn(|c| {
                    let src = if c == 3 { alpha } else { color[c] };
                    output.stored(blend(AlphaMode::Blend, alpha, src, dst[c], c == 3), c == 3)
                });
                image.linear[i] = out;
                let pixel = image.rgba.get_pixel_mut(x as u32, y as u32);
                pixel.0 = std::array::from_fn(|c| output.encode(out[c], c == 3));
            }
        }
    }
    Ok(())
}
