//! Several cameras in one frame (SPEC §11): where on the target each camera draws
//! ([`CameraViewport`]: its order, rectangle and whether it clears) and what it draws
//! ([`RenderLayers`]). Both renderers order and place the views with
//! [`camera_views`], so they agree on every pixel's camera.

use crate::Camera;
use bevy_ecs::component::Component;
use bevy_ecs::entity::Entity;
use bevy_ecs::world::World;

/// Which layers an entity is on, or which a camera draws: bit `k` is layer `k`
/// (32 layers). An entity without the component is on layer 0 alone, and a camera
/// without it draws layer 0 alone; a camera draws an entity when their layers meet.
/// Shadow maps are not per camera: every shadow-casting entity casts, whatever its
/// layers.
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct RenderLayers(pub u32);

impl Default for RenderLayers {
    fn default() -> Self {
        RenderLayers::layer(0)
    }
}

impl RenderLayers {
    /// Layer `k` alone (`k < 32`; larger values wrap to `k % 32`).
    pub const fn layer(k: u32) -> Self {
        RenderLayers(1 << (k % 32))
    }

    /// Every layer.
    pub const ALL: RenderLayers = RenderLayers(u32::MAX);

    /// These layers and layer `k`.
    pub const fn with(self, k: u32) -> Self {
        RenderLayers(self.0 | 1 << (k % 32))
    }

    /// Whether the two sets share a layer.
    pub const fn intersects(self, other: RenderLayers) -> bool {
        self.0 & other.0 != 0
    }
}

/// A rectangle of the target, in pixels or in fractions of its size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ViewRect {
    /// The whole target.
    Full,
    /// Pixels: `x`, `y` the top-left corner (`y` down), `width × height` the size.
    Pixels {
        /// Left edge.
        x: u32,
        /// Top edge.
        y: u32,
        /// Width.
        width: u32,
        /// Height.
        height: u32,
    },
    /// Fractions of the target's width and height, so the view follows a resize:
    /// `Fraction { x: 0.5, y: 0.0, width: 0.5, height: 1.0 }` is the right half.
    /// Edges are rounded to whole pixels, `round(f · size)`, so views that share an
    /// edge fraction tile the target without a gap or an overlap.
    Fraction {
        /// Left edge.
        x: f32,
        /// Top edge.
        y: f32,
        /// Width.
        width: f32,
        /// Height.
        height: f32,
    },
}

/// Where on the target a camera draws (Bevy's `Camera::order`, `viewport` and clear
/// colour; three.js's scissored viewports). A camera without it draws the whole target,
/// clears it, and has order 0.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct CameraViewport {
    /// Cameras draw in increasing order (ties by entity); a later camera draws over an
    /// earlier one where their rectangles overlap.
    pub order: i32,
    /// The part of the target the camera draws; its projection's aspect is the
    /// rectangle's. Clipped to the target; a camera whose rectangle is empty there is
    /// not drawn.
    pub rect: ViewRect,
    /// Whether the rectangle starts from the `ClearColor` (true) or from what earlier
    /// cameras left there (false: an overlay or a picture-in-picture drawn over the
    /// scene). Depth starts cleared either way. Not with `Camera::msaa = 4`.
    pub clear: bool,
}

impl Default for CameraViewport {
    fn default() -> Self {
        Self {
            order: 0,
            rect: ViewRect::Full,
            clear: true,
        }
    }
}

/// A rectangle of whole pixels on the target: `x`, `y` the top-left corner.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PixelRect {
    /// Left edge.
    pub x: u32,
    /// Top edge.
    pub y: u32,
    /// Width (≥ 1).
    pub width: u32,
    /// Height (≥ 1).
    pub height: u32,
}

impl ViewRect {
    /// The rectangle on a `size` target, clipped to it; `None` when nothing of it lies
    /// there, or for fractions that are not finite.
    pub fn pixels(&self, size: (u32, u32)) -> Option<PixelRect> {
        let (w, h) = (size.0 as i64, size.1 as i64);
        let (x0, y0, x1, y1) = match *self {
            ViewRect::Full => (0, 0, w, h),
            ViewRect::Pixels {
                x,
                y,
                width,
                height,
            } => (
                x as i64,
                y as i64,
                x as i64 + width as i64,
                y as i64 + height as i64,
            ),
            ViewRect::Fraction {
                x,
                y,
                width,
                height,
            } => {
                let edge = |f: f32, size: i64| (f as f64 * size as f64).round();
                let edges = [
                    edge(x, w),
                    edge(y, h),
                    edge(x + width, w),
                    edge(y + height, h),
                ];
                if !edges.iter().all(|e| e.is_finite()) {
                    return None;
                }
                let clamp = |e: f64, size: i64| e.clamp(0.0, size as f64) as i64;
                (
                    clamp(edges[0], w),
                    clamp(edges[1], h),
                    clamp(edges[2], w),
                    clamp(edges[3], h),
                )
            }
        };
        let (x0, y0) = (x0.clamp(0, w), y0.clamp(0, h));
        let (x1, y1) = (x1.clamp(0, w), y1.clamp(0, h));
        (x1 > x0 && y1 > y0).then(|| PixelRect {
            x: x0 as u32,
            y: y0 as u32,
            width: (x1 - x0) as u32,
            height: (y1 - y0) as u32,
        })
    }
}

/// One camera's view of a frame, as both renderers draw it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraView {
    /// The camera's entity.
    pub entity: Entity,
    /// Its place in the drawing order.
    pub order: i32,
    /// Where it draws.
    pub rect: PixelRect,
    /// Whether its rectangle starts from the clear colour.
    pub clear: bool,
    /// What it draws.
    pub layers: RenderLayers,
}

impl CameraView {
    /// Whether this view alone makes the frame as a single camera does: the whole
    /// target, cleared (its layers still choose what it draws).
    pub fn is_whole_target(&self, size: (u32, u32)) -> bool {
        self.clear
            && (self.rect.x, self.rect.y, self.rect.width, self.rect.height)
                == (0, 0, size.0, size.1)
    }
}

/// Cameras in drawing order (by [`CameraViewport::order`], ties by entity) with their
/// rectangles on a `size` target, from each camera's entity, viewport and layers;
/// cameras whose rectangle is empty there are left out. ([`camera_views`] for a world;
/// a renderer's system passes what its query found.)
pub fn order_views<'a>(
    cameras: impl Iterator<Item = (Entity, Option<&'a CameraViewport>, Option<&'a RenderLayers>)>,
    size: (u32, u32),
) -> Vec<CameraView> {
    let mut views: Vec<CameraView> = cameras
        .filter_map(|(entity, viewport, layers)| {
            let viewport = viewport.copied().unwrap_or_default();
            Some(CameraView {
                entity,
                order: viewport.order,
                rect: viewport.rect.pixels(size)?,
                clear: viewport.clear,
                layers: layers.copied().unwrap_or_default(),
            })
        })
        .collect();
    views.sort_by_key(|v| (v.order, v.entity));
    views
}

/// A screen-space element (the `Text` or `UiRect` on the same entity) pinned to a point
/// of the world: the entity's world position plus `offset`, projected through a
/// camera's view, is where the element's bottom centre goes (SPEC §10), so it follows
/// the entity and always faces the viewer. It is drawn only while that point lies in
/// front of the camera and inside the camera's rectangle. An entity with a
/// `ScreenPosition` too is placed by that instead.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
#[require(crate::Transform, crate::InheritedVisibility)]
pub struct WorldLabel {
    /// World units added to the entity's world position (e.g. above a head).
    pub offset: glam::Vec3,
    /// The camera whose view places it; `None`: the first camera drawn.
    pub camera: Option<Entity>,
    /// Drawing order among screen-space elements (as `ScreenPosition::z`).
    pub z: i32,
}

impl WorldLabel {
    /// The label's place on a `window`-sized target as a [`crate::ScreenPosition`], for
    /// an entity at `global` seen by `camera` (placed in world space, valid) drawing
    /// `rect`; `None` when the point lies behind the camera or outside the rectangle.
    pub fn screen_position(
        &self,
        global: &crate::GlobalTransform,
        camera: &Camera,
        rect: PixelRect,
        window: (u32, u32),
    ) -> Option<crate::ScreenPosition> {
        let point = global.0.w_axis.truncate() + self.offset;
        // Behind the camera's plane (also under an orthographic projection, whose
        // clip w is always 1): not drawn.
        let forward = (camera.target - camera.position).normalize_or_zero();
        if (point - camera.position).dot(forward) <= 0.0 {
            return None;
        }
        let p = camera.world_to_screen(point, (rect.width, rect.height))?;
        let inside =
            p.x >= 0.0 && p.y >= 0.0 && p.x <= rect.width as f32 && p.y <= rect.height as f32;
        if !inside {
            return None;
        }
        let at = p + glam::Vec2::new(rect.x as f32, rect.y as f32);
        let anchor = crate::Anchor::Bottom;
        let window = glam::Vec2::new(window.0 as f32, window.1 as f32);
        Some(crate::ScreenPosition {
            anchor,
            offset: at - window * anchor.fraction(),
            z: self.z,
        })
    }
}

/// The cameras of `world` in drawing order (by [`CameraViewport::order`], ties by
/// entity) with their rectangles on a `size` target; cameras whose rectangle is empty
/// there are left out.
pub fn camera_views(world: &World, size: (u32, u32)) -> Vec<CameraView> {
    // (`try_query` of an optional component the world never saw finds nothing, so the
    // optional ones are read per camera.)
    let Some(mut query) = world.try_query_filtered::<Entity, bevy_ecs::query::With<Camera>>()
    else {
        return Vec::new();
    };
    let cameras = query.iter(world).map(|entity| {
        (
            entity,
            world.get::<CameraViewport>(entity),
            world.get::<RenderLayers>(entity),
        )
    });
    order_views(cameras, size)
}

/// The views of a frame of `size` when it is a frame of views: more than one camera, or
/// one that does not draw the whole target cleared. `None` for a frame one camera draws
/// over the whole target, and for frames that have no camera or an empty size (which
/// the renderers refuse as a one-camera frame).
pub fn frame_views(world: &World, size: (u32, u32)) -> Option<Vec<CameraView>> {
    let count = camera_count(world);
    if count == 0 || size.0 == 0 || size.1 == 0 {
        return None;
    }
    let views = camera_views(world, size);
    let single = count == 1 && views.len() == 1 && views[0].is_whole_target(size);
    (!single).then_some(views)
}

/// How many cameras `world` holds (drawn or not).
pub fn camera_count(world: &World) -> usize {
    world
        .try_query::<&Camera>()
        .map_or(0, |mut q| q.iter(world).count())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fractions_tile_without_gaps() {
        for width in [1u32, 7, 99, 100, 1921] {
            let left = ViewRect::Fraction {
                x: 0.0,
                y: 0.0,
                width: 1.0 / 3.0,
                height: 1.0,
            };
            let right = ViewRect::Fraction {
                x: 1.0 / 3.0,
                y: 0.0,
                width: 2.0 / 3.0,
                height: 1.0,
            };
            let (l, r) = (left.pixels((width, 10)), right.pixels((width, 10)));
            let covered = l.map_or(0, |l| l.width) + r.map_or(0, |r| r.width);
            assert_eq!(covered, width, "width {width}");
            if let (Some(l), Some(r)) = (l, r) {
                assert_eq!(l.x + l.width, r.x);
            }
        }
    }

    #[test]
    fn rectangles_are_clipped_to_the_target() {
        let rect = ViewRect::Pixels {
            x: 90,
            y: 5,
            width: 20,
            height: 10,
        };
        assert_eq!(
            rect.pixels((100, 50)),
            Some(PixelRect {
                x: 90,
                y: 5,
                width: 10,
                height: 10
            })
        );
        let outside = ViewRect::Pixels {
            x: 100,
            y: 0,
            width: 5,
            height: 5,
        };
        assert_eq!(outside.pixels((100, 50)), None);
        let nan = ViewRect::Fraction {
            x: f32::NAN,
            y: 0.0,
            width: 1.0,
            height: 1.0,
        };
        assert_eq!(nan.pixels((100, 50)), None);
    }

    #[test]
    fn layers_meet() {
        assert!(RenderLayers::default().intersects(RenderLayers::ALL));
        assert!(!RenderLayers::layer(1).intersects(RenderLayers::default()));
        assert!(
            RenderLayers::layer(1)
                .with(0)
                .intersects(RenderLayers::layer(0))
        );
    }
}
