//! The screen-space layer (SPEC §10): [`Text`] and [`UiRect`] entities placed by a
//! [`ScreenPosition`] — a point of the window (a corner, an edge's middle or the centre)
//! plus an offset in pixels — drawn over the finished 3D frame in `z` order, then in
//! entity order, with SPEC's `Blend`. Laid out and rasterised by `lucent_text`; no GPU
//! code here.

use bevy_ecs::component::Component;
use glam::{Vec2, Vec4};

/// A font of the world's `lucent_text::Fonts` (0: the built-in default font).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct FontHandle(pub u32);

/// A point of a box: a corner, the middle of an edge, or its centre.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Deserialize)]
pub enum Anchor {
    /// The top-left corner.
    #[default]
    TopLeft,
    /// The middle of the top edge.
    Top,
    /// The top-right corner.
    TopRight,
    /// The middle of the left edge.
    Left,
    /// The centre.
    Center,
    /// The middle of the right edge.
    Right,
    /// The bottom-left corner.
    BottomLeft,
    /// The middle of the bottom edge.
    Bottom,
    /// The bottom-right corner.
    BottomRight,
}

impl Anchor {
    /// Where the point lies in a box, from (0, 0) at the top-left to (1, 1) at the
    /// bottom-right.
    pub fn fraction(self) -> Vec2 {
        let (x, y) = match self {
            Anchor::TopLeft => (0.0, 0.0),
            Anchor::Top => (0.5, 0.0),
            Anchor::TopRight => (1.0, 0.0),
            Anchor::Left => (0.0, 0.5),
            Anchor::Center => (0.5, 0.5),
            Anchor::Right => (1.0, 0.5),
            Anchor::BottomLeft => (0.0, 1.0),
            Anchor::Bottom => (0.5, 1.0),
            Anchor::BottomRight => (1.0, 1.0),
        };
        Vec2::new(x, y)
    }
}

/// Where a [`Text`] or [`UiRect`] sits on the window: its own `anchor` point is put at
/// the window's `anchor` point plus `offset` (pixels, `x` right, `y` down), rounded to
/// whole pixels; so it stays put against that corner or edge when the window is
/// resized. Higher `z` draws later (over lower); equal `z` in entity order. It brings
/// an `InheritedVisibility`, so `Visibility::Hidden` on the entity or a parent hides
/// it.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
#[require(crate::InheritedVisibility)]
pub struct ScreenPosition {
    /// The point of the window and of the element that meet.
    pub anchor: Anchor,
    /// Pixels from the window's anchor point.
    pub offset: Vec2,
    /// Drawing order among screen-space elements.
    pub z: i32,
}

impl ScreenPosition {
    /// `anchor` plus `offset`, at `z = 0`.
    pub fn new(anchor: Anchor, offset: Vec2) -> Self {
        Self {
            anchor,
            offset,
            z: 0,
        }
    }

    /// Why this position cannot be used, if it cannot: its offset must be finite and
    /// within [`MAX_SCREEN_EXTENT`] pixels.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.offset.is_finite() && self.offset.abs().max_element() <= MAX_SCREEN_EXTENT) {
            return Err(format!(
                "screen offset {} must be finite and within ±{MAX_SCREEN_EXTENT} pixels",
                self.offset
            ));
        }
        Ok(())
    }

    /// The top-left pixel of a box of `size` pixels placed on a `window` of pixels
    /// (SPEC §10: rounded half up to whole pixels).
    pub fn place(&self, size: Vec2, window: Vec2) -> glam::IVec2 {
        let f = self.anchor.fraction();
        let at = window * f + self.offset - size * f;
        (at + Vec2::splat(0.5)).floor().as_ivec2()
    }
}

/// The largest offset, rectangle side and wrap width, in pixels.
pub const MAX_SCREEN_EXTENT: f32 = 65_536.0;

/// The largest text size in pixels (a glyph must fit the GPU's 2048² atlas).
pub const MAX_TEXT_SIZE: f32 = 512.0;

/// How a text's lines sit in its box.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Deserialize)]
pub enum TextAlign {
    /// Against the left edge.
    #[default]
    Left,
    /// Centred.
    Center,
    /// Against the right edge.
    Right,
}

/// A string on the screen (placed by a [`ScreenPosition`]), shaped and laid out by
/// `lucent_text` in one font and size.
#[derive(Component, Clone, Debug, PartialEq)]
pub struct Text {
    /// What it says; `\n` breaks a line.
    pub text: String,
    /// The font (0: the built-in one).
    pub font: FontHandle,
    /// The font's size in pixels (its em square).
    pub size: f32,
    /// RGBA, straight alpha, in the target's values (as the clear colour).
    pub color: Vec4,
    /// The distance between baselines, in multiples of `size`.
    pub line_height: f32,
    /// How lines sit in the box.
    pub align: TextAlign,
    /// Wrap lines at word boundaries to this width in pixels (the box's width);
    /// `None`: only `\n` breaks, and the box is as wide as the widest line.
    pub wrap_width: Option<f32>,
}

impl Default for Text {
    fn default() -> Self {
        Self {
            text: String::new(),
            font: FontHandle::default(),
            size: 24.0,
            color: Vec4::ONE,
            line_height: 1.2,
            align: TextAlign::Left,
            wrap_width: None,
        }
    }
}

impl Text {
    /// `text` in the default font at 24 px, white.
    pub fn new(text: impl Into<String>) -> Self {
        Self {
            text: text.into(),
            ..Self::default()
        }
    }

    /// This text at `size` pixels.
    pub fn with_size(mut self, size: f32) -> Self {
        self.size = size;
        self
    }

    /// This text in `color` (RGBA).
    pub fn with_color(mut self, color: Vec4) -> Self {
        self.color = color;
        self
    }

    /// Why this text cannot be laid out, if it cannot: size in (0,
    /// [`MAX_TEXT_SIZE`]], line height in (0, 16], wrap width in (0,
    /// [`MAX_SCREEN_EXTENT`]], a finite colour.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.size.is_finite() && self.size > 0.0 && self.size <= MAX_TEXT_SIZE) {
            return Err(format!(
                "text size {} must be in (0, {MAX_TEXT_SIZE}] pixels",
                self.size
            ));
        }
        if !(self.line_height.is_finite() && self.line_height > 0.0 && self.line_height <= 16.0) {
            return Err(format!(
                "line height {} must be in (0, 16]",
                self.line_height
            ));
        }
        if let Some(w) = self.wrap_width
            && !(w.is_finite() && w > 0.0 && w <= MAX_SCREEN_EXTENT)
        {
            return Err(format!(
                "wrap width {w} must be in (0, {MAX_SCREEN_EXTENT}] pixels"
            ));
        }
        if !self.color.is_finite() {
            return Err("text colour must be finite".to_owned());
        }
        Ok(())
    }
}

/// A filled rectangle on the screen (placed by a [`ScreenPosition`]): a panel, a
/// health bar. It covers the pixels whose centres lie inside it.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct UiRect {
    /// Width and height in pixels.
    pub size: Vec2,
    /// RGBA, straight alpha, in the target's values.
    pub color: Vec4,
}

impl UiRect {
    /// Why this rectangle cannot be drawn, if it cannot.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.size.is_finite()
            && self.size.min_element() >= 0.0
            && self.size.max_element() <= MAX_SCREEN_EXTENT)
        {
            return Err(format!(
                "rectangle size {} must be finite, ≥ 0 and at most {MAX_SCREEN_EXTENT}",
                self.size
            ));
        }
        if !self.color.is_finite() {
            return Err("rectangle colour must be finite".to_owned());
        }
        Ok(())
    }
}

/// The image a [`UiRect`] on the same entity shows: an icon, a portrait. Each pixel
/// of the rectangle shows the base-level texel under its centre (nearest, no
/// filtering: [`image_texel`]), decoded as the texture's colour space says, times the
/// rectangle's colour (a tint; white shows the image as it is).
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct UiImage(pub crate::TextureHandle);

/// Which of `texels` texels along one axis the pixel `pixel` (counted from the
/// rectangle's first, of `pixels`) shows: the one under the pixel's centre,
/// `⌊(2·pixel + 1)·texels / (2·pixels)⌋`, in integers (as both renderers compute it).
pub fn image_texel(pixel: u32, pixels: u32, texels: u32) -> u32 {
    let texel = (2 * pixel as u64 + 1) * texels as u64 / (2 * pixels.max(1) as u64);
    (texel as u32).min(texels.saturating_sub(1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn image_texels_are_under_pixel_centres() {
        // 4 pixels over 2 texels: centres at 1/8, 3/8, 5/8, 7/8 of the width.
        let along: Vec<u32> = (0..4).map(|p| image_texel(p, 4, 2)).collect();
        assert_eq!(along, vec![0, 0, 1, 1]);
        // 3 pixels over 8 texels: centres at 8/6, 4, 40/6 texels.
        let along: Vec<u32> = (0..3).map(|p| image_texel(p, 3, 8)).collect();
        assert_eq!(along, vec![1, 4, 6]);
    }

    #[test]
    fn a_box_keeps_its_distance_from_its_corner_when_the_window_grows() {
        let bottom_right = ScreenPosition::new(Anchor::BottomRight, Vec2::new(-10.0, -4.0));
        let size = Vec2::new(30.0, 12.0);
        // Its bottom-right corner 10 px left of and 4 px above the window's.
        assert_eq!(
            bottom_right.place(size, Vec2::new(200.0, 100.0)),
            glam::IVec2::new(160, 84)
        );
        assert_eq!(
            bottom_right.place(size, Vec2::new(320.0, 180.0)),
            glam::IVec2::new(280, 164)
        );
        let centre = ScreenPosition::new(Anchor::Center, Vec2::ZERO);
        assert_eq!(
            centre.place(Vec2::new(31.0, 10.0), Vec2::new(100.0, 50.0)),
            glam::IVec2::new(35, 20)
        );
        assert!(Text::new("x").with_size(0.0).validate().is_err());
        assert!(Text::new("x").with_size(600.0).validate().is_err());
        assert!(Text::new("x").with_size(MAX_TEXT_SIZE).validate().is_ok());
        let tall = Text {
            line_height: 17.0,
            ..Text::new("x")
        };
        assert!(tall.validate().is_err());
        let big = UiRect {
            size: Vec2::new(1e6, 1.0),
            color: Vec4::ONE,
        };
        assert!(big.validate().is_err());
        assert!(
            UiRect {
                size: Vec2::new(-1.0, 2.0),
                color: Vec4::ONE
            }
            .validate()
            .is_err()
        );
    }
}
