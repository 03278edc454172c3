//! Shaping, layout and glyph bitmaps (cosmic-text and swash) for [`Text`].

use crate::fonts::{FontError, Fonts};
use cosmic_text::fontdb;
use cosmic_text::{
    Align, Attrs, Buffer, CacheKey, Family, FontSystem, Metrics, Shaping, SwashCache, SwashContent,
    Wrap,
};
use lucent_scene::{Text, TextAlign};
use std::collections::HashMap;
use std::sync::Arc;

/// Which bitmap a glyph is: its font, glyph, size and sub-pixel variant.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct GlyphKey(CacheKey);

/// A glyph's coverage: `width × height` bytes, row-major from the top, 0 (empty) to 255
/// (covered).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GlyphBitmap {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// The pen position's offset to the bitmap's left column (pixels, right positive).
    pub left: i32,
    /// The baseline's offset to the bitmap's top row (pixels, up positive).
    pub top: i32,
    /// Coverage per pixel.
    pub coverage: Vec<u8>,
}

/// One glyph of a laid-out text.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PlacedGlyph {
    /// Its bitmap ([`TextEngine::bitmap`]).
    pub key: GlyphKey,
    /// The bitmap's top-left pixel, from the text box's top-left.
    pub x: i32,
    /// See `x`.
    pub y: i32,
    /// The pen position (whole pixels) on its line and the line's baseline, from the
    /// box's top-left.
    pub pen: (i32, i32),
    /// Which line (0 first) it is on.
    pub line: usize,
}

/// A text laid out: its box and its glyphs (those with a non-empty bitmap).
#[derive(Clone, Debug, PartialEq)]
pub struct TextLayout {
    /// The box: the wrap width, or the widest line (pixels).
    pub width: f32,
    /// Lines × line height (pixels).
    pub height: f32,
    /// Every glyph, in line then visual order.
    pub glyphs: Vec<PlacedGlyph>,
    /// How many lines.
    pub lines: usize,
}

/// How a loaded font is asked for.
#[derive(Clone, Debug)]
struct Face {
    family: String,
    weight: fontdb::Weight,
    style: fontdb::Style,
    stretch: fontdb::Stretch,
}

/// Shapes, lays out and rasterises texts in one [`Fonts`]' fonts. Keeps each glyph's
/// bitmap once made.
pub struct TextEngine {
    system: FontSystem,
    swash: SwashCache,
    faces: Vec<Face>,
    bitmaps: HashMap<GlyphKey, Option<Arc<GlyphBitmap>>>,
    /// Layouts made, by what they depend on (emptied past [`LAYOUT_CACHE`]).
    layouts: HashMap<LayoutKey, TextLayout>,
}

/// What a layout depends on: the string, font, size, line height, alignment, wrap.
type LayoutKey = (String, u32, u32, u32, TextAlign, Option<u32>);

/// How many layouts the engine keeps.
const LAYOUT_CACHE: usize = 4096;

impl std::fmt::Debug for TextEngine {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TextEngine")
            .field("fonts", &self.faces.len())
            .field("bitmaps", &self.bitmaps.len())
            .finish()
    }
}

impl TextEngine {
    /// An engine over `fonts` (and no other font: no system fonts).
    pub fn new(fonts: &Fonts) -> Result<Self, FontError> {
        let mut db = fontdb::Database::new();
        let mut faces = Vec::new();
        for font in &fonts.fonts {
            let ids = db.load_font_source(fontdb::Source::Binary(font.bytes.clone()));
            let info =
                ids.first()
                    .and_then(|id| db.face(*id))
                    .ok_or_else(|| FontError::NotAFont {
                        name: font.name.clone(),
                        reason: "no face could be read".to_owned(),
                    })?;
            let family = info
                .families
                .first()
                .map(|(name, _)| name.clone())
                .unwrap_or_default();
            faces.push(Face {
                family,
                weight: info.weight,
                style: info.style,
                stretch: info.stretch,
            });
        }
        Ok(Self {
            system: FontSystem::new_with_locale_and_db("en-US".to_owned(), db),
            swash: SwashCache::new(),
            faces,
            bitmaps: HashMap::new(),
            layouts: HashMap::new(),
        })
    }

    /// Lays `text` out: line breaks at `\n` and (with a wrap width) between words,
    /// each line aligned in the box, every glyph's pen position rounded to a pixel.
    pub fn layout(&mut self, text: &Text) -> Result<TextLayout, FontError> {
        let key = (
            text.text.clone(),
            text.font.0,
            text.size.to_bits(),
            text.line_height.to_bits(),
            text.align,
            text.wrap_width.map(f32::to_bits),
        );
        if let Some(known) = self.layouts.get(&key) {
            return Ok(known.clone());
        }
        let layout = self.lay_out(text)?;
        if self.layouts.len() >= LAYOUT_CACHE {
            self.layouts.clear();
        }
        self.layouts.insert(key, layout.clone());
        Ok(layout)
    }

    fn lay_out(&mut self, text: &Text) -> Result<TextLayout, FontError> {
        let face = self
            .faces
            .get(text.font.0 as usize)
            .ok_or(FontError::Missing(text.font.0, self.faces.len()))?
            .clone();
        let metrics = Metrics::new(text.size, text.size * text.line_height);
        let mut buffer = Buffer::new(&mut self.system, metrics);
        buffer.set_wrap(if text.wrap_width.is_some() {
            Wrap::Word
        } else {
            Wrap::None
        });
        buffer.set_size(text.wrap_width, None);
        let attrs = Attrs::new()
            .family(Family::Name(&face.family))
            .weight(face.weight)
            .style(face.style)
            .stretch(face.stretch);
        let align = match text.align {
            TextAlign::Left => Align::Left,
            TextAlign::Center => Align::Center,
            TextAlign::Right => Align::Right,
        };
        buffer.set_text(&text.text, &attrs, Shaping::Advanced, Some(align));
        buffer.shape_until_scroll(&mut self.system, false);
        let widest = buffer
            .layout_runs()
            .map(|run| run.line_w)
            .fold(0.0f32, f32::max);
        let width = text.wrap_width.unwrap_or(widest);
        if text.wrap_width.is_none() && text.align != TextAlign::Left {
            // Aligned in a box as wide as the widest line.
            buffer.set_size(Some(width), None);
            buffer.shape_until_scroll(&mut self.system, false);
        }
        let mut placed = Vec::new();
        let mut lines = 0;
        let runs: Vec<_> = buffer
            .layout_runs()
            .map(|run| {
                let glyphs: Vec<_> = run
                    .glyphs
                    .iter()
                    .map(|g| {
                        // The pen on a whole pixel: one bitmap per glyph, font and size,
                        // wherever it stands.
                        let x = g.x + g.font_size * g.x_offset;
                        g.physical((x.round() - x, run.line_y), 1.0)
                    })
                    .collect();
                glyphs
            })
            .collect();
        for (line, glyphs) in runs.into_iter().enumerate() {
            lines = line + 1;
            for physical in glyphs {
                let key = GlyphKey(physical.cache_key);
                let Some(bitmap) = self.bitmap(key) else {
                    continue;
                };
                placed.push(PlacedGlyph {
                    key,
                    x: physical.x + bitmap.left,
                    y: physical.y - bitmap.top,
                    pen: (physical.x, physical.y),
                    line,
                });
            }
        }
        Ok(TextLayout {
            width,
            height: lines as f32 * metrics.line_height,
            glyphs: placed,
            lines,
        })
    }

    /// Forgets every bitmap made (an atlas that was cleared makes them again): the
    /// cache does not outgrow what is drawn.
    pub fn forget_bitmaps(&mut self) {
        self.bitmaps.clear();
    }

    /// The coverage bitmap of glyph `key`, made on first use; `None` for a glyph with
    /// nothing to draw (a space).
    pub fn bitmap(&mut self, key: GlyphKey) -> Option<Arc<GlyphBitmap>> {
        if let Some(known) = self.bitmaps.get(&key) {
            return known.clone();
        }
        let made = self
            .swash
            .get_image_uncached(&mut self.system, key.0)
            .and_then(|image| {
                let (width, height) = (image.placement.width, image.placement.height);
                if width == 0 || height == 0 {
                    return None;
                }
                let coverage = match image.content {
                    SwashContent::Mask => image.data,
                    // Colour glyphs (emoji) by their alpha, sub-pixel masks by green.
                    SwashContent::Color => image.data.chunks_exact(4).map(|p| p[3]).collect(),
                    SwashContent::SubpixelMask => {
                        image.data.chunks_exact(4).map(|p| p[1]).collect()
                    }
                };
                Some(Arc::new(GlyphBitmap {
                    width,
                    height,
                    left: image.placement.left,
                    top: image.placement.top,
                    coverage,
                }))
            });
        self.bitmaps.insert(key, made.clone());
        made
    }
}
