//! World labels for the screen-space layer (SPEC §10): each `WorldLabel` entity's
//! point projected through its camera's view into a `ScreenPosition`, as the reference
//! places it.

use bevy_ecs::prelude::*;
use bevy_ecs::system::SystemParam;
use lucent_scene::{
    Camera, CameraViewport, GlobalTransform, InheritedVisibility, RenderLayers, ScreenPosition,
    Text, TextureHandle, UiImage, UiRect, WorldLabel,
};

/// A placed element: entity, position, its text and rectangle, the rectangle's image.
pub(crate) type Placed<'a> = (
    Entity,
    ScreenPosition,
    Option<&'a Text>,
    Option<&'a UiRect>,
    Option<TextureHandle>,
);

/// What a label's query reads.
type LabelData = (
    Entity,
    &'static WorldLabel,
    &'static GlobalTransform,
    Option<&'static Text>,
    Option<&'static UiRect>,
    Option<&'static InheritedVisibility>,
    Option<&'static UiImage>,
);

/// What the cameras' query reads.
type CameraData = (
    Entity,
    &'static Camera,
    Option<&'static GlobalTransform>,
    Option<&'static CameraViewport>,
    Option<&'static RenderLayers>,
);

/// The labels and the cameras that place them.
#[derive(SystemParam)]
pub(crate) struct Labels<'w, 's> {
    labels: Query<'w, 's, LabelData, Without<ScreenPosition>>,
    cameras: Query<'w, 's, CameraData>,
}

impl Labels<'_, '_> {
    /// The visible labels placed on a `window`-sized target: those whose point lies in
    /// front of their camera and inside its rectangle.
    pub fn placed(&self, window: (u32, u32)) -> Vec<Placed<'_>> {
        if self.labels.is_empty() {
            return Vec::new();
        }
        let views =
            lucent_scene::order_views(self.cameras.iter().map(|(e, _, _, v, l)| (e, v, l)), window);
        let mut out = Vec::new();
        for (entity, label, global, text, rect, visible, image) in &self.labels {
            if visible.is_some_and(|v| !v.0) {
                continue;
            }
            let view = match label.camera {
                Some(camera) => views.iter().find(|v| v.entity == camera),
                None => views.first(),
            };
            let Some(view) = view else { continue };
            let Ok((_, camera, frame, _, _)) = self.cameras.get(view.entity) else {
                continue;
            };
            let camera = camera.placed(&frame.copied().unwrap_or_default());
            if camera.validate().is_err() {
                continue;
            }
            if let Some(position) = label.screen_position(global, &camera, view.rect, window) {
                out.push((entity, position, text, rect, image.map(|i| i.0)));
            }
        }
        out
    }
}
