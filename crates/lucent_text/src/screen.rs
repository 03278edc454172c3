//! The screen-space layer as quads (SPEC §10): every [`Text`] and [`UiRect`] with a
//! [`ScreenPosition`], in drawing order, placed on a window — what both renderers draw.

use crate::fonts::FontError;
use crate::layout::{GlyphKey, TextEngine};
use glam::{IVec2, Vec2, Vec4};
use lucent_scene::{ScreenPosition, Text, TextureHandle, UiRect};

/// One screen-space element to draw.
#[derive(Clone, Copy, Debug)]
pub enum ScreenElement<'a> {
    /// A filled rectangle, showing the image of its entity's `UiImage` if it has one.
    Rect(&'a UiRect, Option<TextureHandle>),
    /// A text.
    Text(&'a Text),
}

/// An element with where and when it is drawn.
#[derive(Clone, Copy, Debug)]
pub struct ScreenItem<'a> {
    /// Its entity's index: the order among equal `z`.
    pub entity: u32,
    /// Where it sits.
    pub position: ScreenPosition,
    /// What it is.
    pub element: ScreenElement<'a>,
}

/// One quad of the layer: a rectangle's, or a glyph's bitmap.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScreenQuad {
    /// Its top-left pixel corner (whole pixels, `y` down).
    pub origin: IVec2,
    /// Its size in whole pixels: it covers `[origin, origin + size)` (a rectangle's:
    /// the pixels whose centres it covers; a glyph's: exactly its bitmap).
    pub size: Vec2,
    /// RGBA, straight alpha; a glyph's alpha is further multiplied by its coverage.
    pub color: Vec4,
    /// The glyph whose coverage it draws; `None` for a rectangle.
    pub glyph: Option<GlyphKey>,
    /// The image a rectangle shows (`lucent_scene::UiImage`), tinted by `color`.
    pub image: Option<TextureHandle>,
}

/// Why an element cannot be drawn: its entity's index and the reason.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("entity {entity}: {reason}")]
pub struct ScreenError {
    /// The entity's index.
    pub entity: u32,
    /// What is wrong.
    pub reason: String,
}

/// Adds an entity's screen-space elements to `items`: its rectangle, then (over it) its
/// text. Both renderers collect through this.
pub fn push_items<'a>(
    items: &mut Vec<ScreenItem<'a>>,
    entity: u32,
    position: ScreenPosition,
    text: Option<&'a Text>,
    (rect, image): (Option<&'a UiRect>, Option<TextureHandle>),
) {
    if let Some(rect) = rect {
        let element = ScreenElement::Rect(rect, image);
        items.push(ScreenItem {
            entity,
            position,
            element,
        });
    }
    if let Some(text) = text {
        let element = ScreenElement::Text(text);
        items.push(ScreenItem {
            entity,
            position,
            element,
        });
    }
}

/// Why `item` cannot be drawn with `fonts` fonts loaded, if it cannot.
pub fn check_item(item: &ScreenItem<'_>, fonts: usize) -> Result<(), String> {
    item.position.validate()?;
    match item.element {
        ScreenElement::Rect(rect, _) => rect.validate(),
        ScreenElement::Text(text) => {
            text.validate()?;
            if text.font.0 as usize >= fonts {
                return Err(FontError::Missing(text.font.0, fonts).to_string());
            }
            Ok(())
        }
    }
}

/// The quads of `items` on a window of `window` pixels, in drawing order: by `z`, then
/// entity; a text's glyphs in its layout's order. A rectangle's quad spans the whole
/// pixels whose centres it covers (`⌈w − ½⌉` columns, `⌈h − ½⌉` rows), so no pixel
/// centre lies on a quad's edge.
pub fn screen_quads(
    engine: &mut TextEngine,
    items: &mut [ScreenItem<'_>],
    window: Vec2,
) -> Result<Vec<ScreenQuad>, ScreenError> {
    items.sort_by_key(|item| (item.position.z, item.entity));
    let mut quads = Vec::new();
    for item in items.iter() {
        let fail = |reason: String| ScreenError {
            entity: item.entity,
            reason,
        };
        match item.element {
            ScreenElement::Rect(rect, image) => {
                item.position.validate().map_err(fail)?;
                rect.validate().map_err(fail)?;
                let covered = (rect.size - Vec2::splat(0.5)).ceil().max(Vec2::ZERO);
                quads.push(ScreenQuad {
                    origin: item.position.place(rect.size, window),
                    size: covered,
                    color: rect.color,
                    glyph: None,
                    image,
                });
            }
            ScreenElement::Text(text) => {
                item.position.validate().map_err(fail)?;
                text.validate().map_err(fail)?;
                let layout = engine
                    .layout(text)
                    .map_err(|e: FontError| fail(e.to_string()))?;
                let origin = item
                    .position
                    .place(Vec2::new(layout.width, layout.height), window);
                for glyph in &layout.glyphs {
                    let Some(bitmap) = engine.bitmap(glyph.key) else {
                        continue;
                    };
                    quads.push(ScreenQuad {
                        origin: origin + IVec2::new(glyph.x, glyph.y),
                        size: Vec2::new(bitmap.width as f32, bitmap.height as f32),
                        color: text.color,
                        glyph: Some(glyph.key),
                        image: None,
                    });
                }
            }
        }
    }
    Ok(quads)
}
