//! `lucent view FILE`: the viewer (`lucent_cli::viewer`) in a window.

use crate::failure::{Backend, Failure};
use std::path::PathBuf;

#[derive(clap::Args)]
pub(crate) struct ViewArgs {
    /// The scene file (.ron) or glTF model (.gltf, .glb).
    path: PathBuf,
    /// Graphics backend.
    #[arg(long, value_enum, default_value_t = Backend::Auto)]
    backend: Backend,
    /// Close after this many frames (for scripted runs).
    #[arg(long)]
    frames: Option<u64>,
    /// Present without waiting for the display's refresh.
    #[arg(long)]
    no_vsync: bool,
    /// Window width and height in pixels.
    #[arg(long, default_value_t = 960)]
    width: u32,
    /// Window height in pixels.
    #[arg(long, default_value_t = 640)]
    height: u32,
    /// Write the last frame, as read back from the window, to this PNG when the window
    /// closes (with --frames: a scripted screenshot).
    #[arg(long)]
    screenshot: Option<PathBuf>,
    /// glTF models without a camera: turn the framing camera about the vertical axis by
    /// this many degrees (as `lucent render --camera-yaw`).
    #[arg(long, allow_hyphen_values = true)]
    camera_yaw: Option<f32>,
    /// glTF models without a camera: the framing camera's elevation in degrees (as
    /// `lucent render --camera-pitch`).
    #[arg(long, allow_hyphen_values = true)]
    camera_pitch: Option<f32>,
}

pub(crate) fn run(args: ViewArgs) -> Result<(), Failure> {
    let choice = args.backend.gpu("lucent view")?;
    if let Some(path) = &args.screenshot {
        lucent::require_png(path).map_err(Failure::input)?;
    }
    let framing =
        super::render::framing(args.camera_yaw, args.camera_pitch, args.width, args.height)?;
    let mut app = lucent_cli::viewer::viewer_framed(&args.path, framing).map_err(Failure::input)?;
    app.set_size(args.width, args.height)
        .map_err(Failure::input)?;
    app.set_backend(choice)
        .set_frame_limit(args.frames)
        .set_vsync(!args.no_vsync)
        .set_window_screenshots(args.screenshot.is_some());
    match app.run() {
        Ok(app) => match (&args.screenshot, app.window_screenshot()) {
            (Some(path), Some(image)) => lucent::write_png(image, path).map_err(Failure::input),
            (Some(_), None) => Err(Failure::other(
                "the window's surface cannot be read back on this adapter; no screenshot written",
            )),
            (None, _) => Ok(()),
        },
        Err(lucent::app::AppError::NoWindow(reason)) => Err(Failure::input(format!(
            "cannot open a window: {reason} (`lucent view` needs a display; render headless with `lucent render {} --out out.png`)",
            args.path.display()
        ))),
        Err(e) => Err(Failure::other(e)),
    }
}
