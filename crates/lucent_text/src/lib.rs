//! # lucent_text — fonts, layout and glyph bitmaps
//!
//! What a [`lucent_scene::Text`] looks like, worked out once for both renderers (SPEC
//! §10): [`Fonts`] holds the font files (the built-in one, Fira Mono Medium, and any
//! TTF/OTF a user loads); [`TextEngine`] shapes and lays a text out with
//! [cosmic-text](https://docs.rs/cosmic-text) — the shaper and layout Bevy uses:
//! ligatures, kerning, bidirectional text, word wrapping — and rasterises each glyph
//! into a coverage bitmap with swash. The GPU renderer copies those bitmaps into its
//! atlas and the reference composites the same bytes, so both draw the same glyphs.
//!
//! Only the world's fonts are known (no system fonts): a text renders the same on
//! every machine. Glyphs sit on whole pixels: each glyph's pen is rounded to the nearest
//! one across (and its baseline truncated, as cosmic-text does), so a glyph has one
//! bitmap per font and size wherever it stands.

#![warn(missing_docs)]

mod fonts;
mod layout;
mod screen;

pub use fonts::{DEFAULT_FONT_LICENSE, FontError, Fonts};
pub use layout::{GlyphBitmap, GlyphKey, PlacedGlyph, TextEngine, TextLayout};
pub use screen::{
    ScreenElement, ScreenError, ScreenItem, ScreenQuad, check_item, push_items, screen_quads,
};

#[cfg(test)]
mod tests;
