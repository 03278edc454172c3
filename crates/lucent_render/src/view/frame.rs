//! The frame's request, counters and view: what the prepare stage computes once and
//! every later stage reads.

use crate::error::{RenderError, missing};
use crate::gpu::RenderDevice;
use crate::gpu::formats::color_format;
use crate::schedule::FrameClock;
use crate::stats::FrameStats;
use bevy_ecs::prelude::*;
use lucent_scene::{Camera, GlobalTransform, TransparencyMode, View};

/// Size of the image the next frame renders.
#[derive(Resource, Clone, Copy, Debug)]
pub struct FrameRequest {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

/// Present while the schedule draws one camera of a frame with several views (or one
/// camera with a viewport): which camera, where, and its place among the views.
#[derive(Resource, Clone, Copy, Debug)]
pub(crate) struct ViewSelect {
    pub view: lucent_scene::CameraView,
    /// The first view drawn this frame (it clears the frame's image first).
    pub first: bool,
    /// The last view drawn this frame (the screen-space layer draws after it).
    pub last: bool,
}

/// The size the current view draws at: its rectangle's, or the frame's.
pub(crate) fn view_size(request: &FrameRequest, select: Option<&ViewSelect>) -> (u32, u32) {
    match select {
        Some(s) => (s.view.rect.width, s.view.rect.height),
        None => (request.width, request.height),
    }
}

/// Whether the last `render_frame` into this world failed (then there is no image to
/// read back: the target holds an older frame).
#[derive(Resource, Clone, Copy, Default, Debug)]
pub(crate) struct LastFrameFailed(pub bool);

/// Frames rendered into this world so far.
#[derive(Resource, Clone, Copy, Default, Debug)]
pub(crate) struct FrameCount(pub u64);

/// What this frame (or view) draws with, from its camera: the view (matrices, eye, forward
/// axis), the transparency mode, and the colour target's format and sample count.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct FrameView {
    pub camera: View,
    /// The camera placed in world space (what shadow cascades are fitted to).
    pub placed: lucent_scene::Camera,
    /// The image's width over its height.
    pub aspect: f32,
    pub transparency: TransparencyMode,
    pub format: wgpu::TextureFormat,
    pub samples: u32,
    /// The camera's render layers: it draws the instances whose layers meet them.
    pub layers: u32,
    /// The view starts from what earlier views left under its rectangle (a
    /// `CameraViewport` that does not clear) instead of the clear colour.
    pub loads: bool,
    /// The camera as cluster culling tests it (eye or direction, pixels per unit).
    pub eye: crate::assets::clusters::WorldEye,
}

impl FrameView {
    /// View depth of a world point: its distance along the camera's forward axis
    /// (larger is farther; the transparent sort key of SPEC §4).
    pub fn depth(&self, point: glam::Vec3) -> f32 {
        (point - self.camera.position).dot(self.camera.forward)
    }
}

/// This frame's [`FrameView`], set by `prepare_view` (the only system that reads the
/// camera component).
#[derive(Resource, Clone, Copy, Default)]
pub(crate) struct PreparedView(pub Option<FrameView>, Option<(FrameView, u32, u32)>);

impl PreparedView {
    /// The frame's view, or an ordering error before `prepare_view` ran.
    pub fn get(&self) -> Result<&FrameView, RenderError> {
        self.0.as_ref().ok_or_else(|| missing("the camera view"))
    }

    /// Forgets the last good view (it was another camera's).
    pub fn forget_last_good(&mut self) {
        self.1 = None;
    }

    /// The camera's transparency mode this frame, once `prepare_view` ran.
    pub fn transparency(&self) -> Option<TransparencyMode> {
        self.0.map(|v| v.transparency)
    }
}

/// Starts the frame's (or view's) statistics and its CPU clock; the frame count moves
/// once per frame, after its last view (so every view of a frame has its number).
pub(crate) fn begin_frame(
    select: Option<Res<ViewSelect>>,
    mut count: ResMut<FrameCount>,
    mut stats: ResMut<FrameStats>,
    mut clock: ResMut<FrameClock>,
    mut reported: ResMut<crate::stats::Reported>,
) {
    reported.begin_frame();
    *stats = FrameStats {
        frame: count.0,
        ..FrameStats::default()
    };
    if select.is_none_or(|s| s.last) {
        count.0 += 1;
    }
    clock.0 = std::time::Instant::now();
}

/// A camera with its entity's placement and name.
type CameraEntity = (
    Entity,
    &'static Camera,
    Option<&'static GlobalTransform>,
    Option<&'static lucent_scene::Transform>,
    Option<&'static bevy_ecs::name::Name>,
    Option<&'static lucent_scene::RenderLayers>,
);

/// Reads the one camera (or, in a frame of several views, the selected one), checks it,
/// and computes the frame's view. The requested size is checked first (as the
/// reference renderer does), so a bad size is `BadSize` whatever the camera.
#[allow(clippy::too_many_arguments)]
pub(crate) fn prepare_view(
    mut prepared: ResMut<PreparedView>,
    request: Res<FrameRequest>,
    select: Option<Res<ViewSelect>>,
    device: Res<RenderDevice>,
    cameras: Query<CameraEntity>,
    options: Option<Res<crate::options::RenderOptions>>,
    mut reported: ResMut<crate::stats::Reported>,
    mut stats: ResMut<FrameStats>,
) -> Result<(), RenderError> {
    prepared.0 = None;
    let FrameRequest { width, height } = *request;
    let max = device.0.device.limits().max_texture_dimension_2d;
    if width == 0 || height == 0 || width > max || height > max {
        return Err(RenderError::BadSize {
            width,
            height,
            reason: format!("each side must lie in 1..={max} on this adapter"),
        });
    }
    let found = match select.as_deref() {
        Some(select) => cameras.get(select.view.entity).ok(),
        None => cameras.single().ok(),
    };
    let Some((entity, camera, frame, local, name, layers)) = found else {
        let count = cameras.iter().len();
        return Err(RenderError::CameraCount { count });
    };
    let (width, height) = view_size(&request, select.as_deref());
    // The camera's values are in its entity's frame (SPEC §6), whose transforms follow
    // the rule of a mesh entity's.
    let frame = frame.copied().unwrap_or_default();
    let placed = lucent_scene::check_placement(local, &frame)
        .map_err(|_| lucent_scene::BAD_CAMERA_TRANSFORM)
        .map(|()| camera.placed(&frame))
        .and_then(|camera| camera.validate().map(|()| camera));
    let camera = match placed {
        Ok(camera) => camera,
        Err(reason) => {
            // Not strict, and a good view of this size to keep: the frame is drawn from
            // it and the camera is reported, so a NaN from gameplay code does not end
            // the game.
            let strict = options.is_some_and(|o| o.strict);
            match prepared.1 {
                Some((view, w, h)) if !strict && (w, h) == (width, height) => {
                    let who = lucent_scene::entity_label(entity, name);
                    let why = format!("invalid camera: {reason} (drawn from its last good view)");
                    reported.skip(&mut stats, who, why);
                    prepared.0 = Some(view);
                    return Ok(());
                }
                _ => return Err(RenderError::BadCamera { reason }),
            }
        }
    };
    let mut loads = select.as_deref().is_some_and(|s| !s.view.clear);
    if loads && camera.msaa > 1 {
        // A multisampled target cannot be loaded from the frame's single-sampled image.
        let reason = "a camera whose viewport does not clear cannot be multisampled \
                      (msaa 4): it clears instead";
        if options.as_deref().is_some_and(|o| o.strict) {
            return Err(RenderError::BadCamera { reason });
        }
        let who = lucent_scene::entity_label(entity, name);
        reported.skip(&mut stats, who, reason.to_owned());
        loads = false;
    }
    let aspect = width as f32 / height as f32;
    let matrices = camera.view(aspect);
    let eye = crate::assets::clusters::WorldEye {
        at: if matrices.orthographic {
            (-matrices.forward).as_dvec3()
        } else {
            matrices.position.as_dvec3()
        },
        orthographic: matrices.orthographic,
        near: match camera.projection {
            lucent_scene::Projection::Perspective { near, .. } => near,
            lucent_scene::Projection::Orthographic { .. } => 0.0,
        },
        pixels: (matrices.projection.x_axis.x.abs() * width as f32 / 2.0)
            .min(matrices.projection.y_axis.y.abs() * height as f32 / 2.0),
    };
    let view = FrameView {
        loads,
        eye,
        camera: matrices,
        placed: camera,
        aspect,
        transparency: camera.transparency,
        format: color_format(camera.output),
        samples: camera.msaa,
        layers: layers.copied().unwrap_or_default().0,
    };
    prepared.0 = Some(view);
    prepared.1 = Some((view, width, height));
    Ok(())
}
