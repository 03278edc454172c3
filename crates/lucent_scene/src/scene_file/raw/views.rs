//! Scene-file cameras beyond the first, viewports and render layers (SPEC §11), and the
//! screen-space layer's elements (SPEC §10): their serde mirror and its checks.

use super::*;
use crate::{Anchor, CameraViewport, RenderLayers, ScreenPosition, TextAlign, UiRect, ViewRect};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ViewportDesc {
    #[serde(default)]
    order: i32,
    #[serde(default = "full")]
    rect: RectDesc,
    #[serde(default = "yes")]
    clear: bool,
}

fn full() -> RectDesc {
    RectDesc::Full
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub enum RectDesc {
    Full,
    Pixels {
        x: u32,
        y: u32,
        width: u32,
        height: u32,
    },
    Fraction {
        x: f32,
        y: f32,
        width: f32,
        height: f32,
    },
}

fn white() -> Rgba {
    (1.0, 1.0, 1.0, 1.0)
}

fn text_size() -> f32 {
    crate::Text::default().size
}

fn line_height() -> f32 {
    crate::Text::default().line_height
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub enum UiDesc {
    Text {
        text: String,
        #[serde(default = "text_size")]
        size: f32,
        #[serde(default = "white")]
        color: Rgba,
        #[serde(default)]
        anchor: Anchor,
        #[serde(default)]
        offset: (f32, f32),
        #[serde(default)]
        z: i32,
        #[serde(default)]
        align: TextAlign,
        #[serde(default)]
        wrap_width: Option<f32>,
        #[serde(default = "line_height")]
        line_height: f32,
    },
    Rect {
        size: (f32, f32),
        #[serde(default = "white")]
        color: Rgba,
        #[serde(default)]
        anchor: Anchor,
        #[serde(default)]
        offset: (f32, f32),
        #[serde(default)]
        z: i32,
    },
}

impl validate::Checker<'_> {
    /// A layer list as a mask: each layer below 32.
    pub(super) fn layers(&self, field: &str, layers: &[u32]) -> Result<RenderLayers, SceneError> {
        if layers.is_empty() {
            return Err(self.invalid(
                field,
                "an empty layer list draws nothing (leave `layers` out for layer 0)",
            ));
        }
        let mut mask = 0u32;
        for &layer in layers {
            if layer >= 32 {
                return Err(self.invalid(field, format!("layer {layer} must lie in 0..32")));
            }
            mask |= 1 << layer;
        }
        Ok(RenderLayers(mask))
    }

    pub(super) fn viewport(
        &self,
        field: &str,
        v: ViewportDesc,
    ) -> Result<CameraViewport, SceneError> {
        let rect = match v.rect {
            RectDesc::Full => ViewRect::Full,
            RectDesc::Pixels {
                x,
                y,
                width,
                height,
            } => {
                if width == 0 || height == 0 {
                    return Err(self.invalid(
                        &format!("{field}.rect"),
                        "a rectangle's width and height must be at least 1 pixel",
                    ));
                }
                ViewRect::Pixels {
                    x,
                    y,
                    width,
                    height,
                }
            }
            RectDesc::Fraction {
                x,
                y,
                width,
                height,
            } => {
                self.finite(&format!("{field}.rect"), &[x, y, width, height])?;
                if width <= 0.0 || height <= 0.0 {
                    return Err(self.invalid(
                        &format!("{field}.rect"),
                        "a fraction's width and height must be positive",
                    ));
                }
                if x >= 1.0 || y >= 1.0 || x + width <= 0.0 || y + height <= 0.0 {
                    return Err(self.invalid(
                        &format!("{field}.rect"),
                        "the rectangle lies off the target (fractions of it run from 0 to 1)",
                    ));
                }
                ViewRect::Fraction {
                    x,
                    y,
                    width,
                    height,
                }
            }
        };
        Ok(CameraViewport {
            order: v.order,
            rect,
            clear: v.clear,
        })
    }

    pub(super) fn ui(&self, field: &str, ui: UiDesc) -> Result<UiElement, SceneError> {
        let place = |anchor, offset: (f32, f32), z| ScreenPosition {
            anchor,
            offset: glam::Vec2::new(offset.0, offset.1),
            z,
        };
        let rgba = |c: Rgba| Vec4::new(c.0, c.1, c.2, c.3);
        let element = match ui {
            UiDesc::Text {
                text,
                size,
                color,
                anchor,
                offset,
                z,
                align,
                wrap_width,
                line_height,
            } => UiElement {
                position: place(anchor, offset, z),
                text: Some(crate::Text {
                    text,
                    size,
                    color: rgba(color),
                    align,
                    wrap_width,
                    line_height,
                    ..crate::Text::default()
                }),
                rect: None,
            },
            UiDesc::Rect {
                size,
                color,
                anchor,
                offset,
                z,
            } => UiElement {
                position: place(anchor, offset, z),
                text: None,
                rect: Some(UiRect {
                    size: glam::Vec2::new(size.0, size.1),
                    color: rgba(color),
                }),
            },
        };
        let color = element
            .text
            .as_ref()
            .map(|t| t.color)
            .or(element.rect.map(|r| r.color))
            .unwrap_or(Vec4::ONE);
        self.finite(&format!("{field}.color"), &color.to_array())?;
        if color.min_element() < 0.0 || color.max_element() > 1.0 {
            return Err(self.invalid(
                &format!("{field}.color"),
                format!("{color} must lie in [0, 1]"),
            ));
        }
        element
            .position
            .validate()
            .map_err(|reason| self.invalid(&format!("{field}.offset"), reason))?;
        // Text and rectangle rules name the value they refuse (size, line height, wrap
        // width).
        let checked = element
            .text
            .as_ref()
            .map_or(Ok(()), crate::Text::validate)
            .and_then(|()| element.rect.as_ref().map_or(Ok(()), UiRect::validate));
        checked.map_err(|reason| self.invalid(field, reason))?;
        Ok(element)
    }
}
