//! [`App`]: a loop, a clock, input and a place for a game's own systems, around the
//! scene world and the renderer.
//!
//! ```no_run
//! use lucent::prelude::*;
//!
//! let mut app = App::new();
//! let world = app.world_mut();
//! let cube = world.resource_mut::<Meshes>().add(primitives::cube(1.0).unwrap());
//! world.spawn((cube, Material::colored(Vec3::new(0.8, 0.3, 0.2), Shading::Flat), Transform::IDENTITY));
//! world.spawn(PointLight::new(Vec3::new(2.0, 3.0, 4.0), Vec3::ONE));
//! world.spawn(Camera::default());
//! app.add_systems(Update, |time: Res<Time>, mut q: Query<&mut Transform>| {
//!     for mut t in &mut q {
//!         t.rotation = Quat::from_rotation_y(time.elapsed() as f32);
//!     }
//! });
//! let image = app.run_headless(60).unwrap();
//! ```
//!
//! A label that is not one of the app's five schedules does not compile:
//!
//! ```compile_fail
//! use lucent::prelude::*;
//! use lucent::ecs::schedule::ScheduleLabel;
//!
//! #[derive(ScheduleLabel, Clone, Debug, PartialEq, Eq, Hash)]
//! struct Mine;
//!
//! App::new().add_systems(Mine, || {});
//! ```
//!
//! A frame ([`App::step`]), in the order a Bevy user expects: [`Startup`] (the first
//! frame only); the clock advances by the frame's time; [`PreUpdate`]; the
//! [`FixedUpdate`] schedule once per whole fixed step accumulated (at most
//! [`MAX_FIXED_STEPS_PER_FRAME`], so a stall cannot snowball); [`Update`]; the camera
//! controllers and the animation players (each playing
//! [`lucent_scene::AnimationPlayer`] advances by
//! the frame's time; paused ones stay put); the scene's bookkeeping — animated entities
//! posed, transforms and visibility propagated, skins and [`lucent_scene::WorldBounds`]
//! updated — so
//! [`PostUpdate`] systems (and the next frame's) read current `GlobalTransform`s and
//! bounds; [`PostUpdate`]; the bookkeeping again, for what `PostUpdate` changed (the
//! same systems, so only that); then the renderer's frame, which skips its own copies
//! of the bookkeeping (the world holds `lucent_scene::SceneKeptCurrent`) and ends by
//! clearing the world's change trackers (change detection is per frame, as in Bevy); then the input's
//! one-frame states are cleared. [`App::add_systems`] takes exactly these five labels: any
//! other is a compile-time error. "Just pressed" lasts one *frame*: a `FixedUpdate`
//! system may see it on several steps of a frame or, on a frame without a step, not at
//! all — read presses in `Update`, held keys anywhere. Headless runs ([`App::run_headless`]) step by exactly `1 / fps` seconds, so
//! they are deterministic; windowed runs ([`App::run`], `window.rs`) by the wall clock.

mod controllers;
mod input;
mod schedules;
mod time;
mod window;

pub use controllers::{FlyController, MAX_PITCH, OrbitController, fly_cameras, orbit_cameras};
pub use input::{Input, Key, MouseButton};
pub use schedules::{
    AppSchedule, AppScheduleKind, FixedUpdate, PostUpdate, PreUpdate, Startup, Update,
    advance_animation_players,
};
pub use time::{Time, WindowSize, WindowStatus, WindowTitle};

use bevy_ecs::prelude::*;
use bevy_ecs::schedule::IntoScheduleConfigs;
use bevy_ecs::system::ScheduleSystem;
use image::RgbaImage;
use lucent_render::{BackendChoice, GpuContext, RenderError, Renderer};
use lucent_scene::{Meshes, Textures};

/// Most fixed steps one frame runs; time beyond them is dropped.
pub const MAX_FIXED_STEPS_PER_FRAME: u32 = 8;

/// Why an app could not run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum AppError {
    /// A frame failed to render (no GPU, an invalid component, …).
    #[error(transparent)]
    Render(#[from] RenderError),
    /// No window can be opened here: no display, or the windowing system refused.
    #[error("cannot open a window: {0} (run headless instead, e.g. `--headless out.png`)")]
    NoWindow(String),
    /// A setting is out of range.
    #[error("{0}")]
    BadSetting(String),
}

/// The game loop around a scene world: see the module docs.
pub struct App {
    world: World,
    startup: Schedule,
    started: bool,
    pre_update: Schedule,
    update: Schedule,
    fixed: Schedule,
    post_update: Schedule,
    controllers: Schedule,
    /// Poses, propagates transforms and visibility, updates skins and world bounds.
    scene: Schedule,
    accumulator: f32,
    size: (u32, u32),
    title_statistics: bool,
    vsync: bool,
    backend: BackendChoice,
    renderer: Option<Renderer>,
    render_options: lucent_render::RenderOptions,
    close_on_escape: bool,
    frame_limit: Option<u64>,
    frame_time: Option<f32>,
    screenshot: Option<RgbaImage>,
    wants_screenshot: bool,
    /// What the last [`ScreenshotRequest`] did: the file written, or why not.
    last_screenshot: Option<Result<std::path::PathBuf, String>>,
}

/// A request in the world for the next drawn frame to be written to this PNG file (by
/// [`App::screenshot`], or by a system: `lucent view`'s F12). Taken when served.
#[derive(Resource, Clone, Debug, PartialEq, Eq)]
pub struct ScreenshotRequest(pub std::path::PathBuf);

impl Default for App {
    fn default() -> Self {
        Self::new()
    }
}

impl App {
    /// An app with an empty world holding the mesh and texture stores, [`Time`] (fixed
    /// step 1/60 s), [`Input`] and [`WindowSize`] (640 × 480).
    pub fn new() -> Self {
        let mut world = World::new();
        world.insert_resource(Meshes::default());
        world.insert_resource(Textures::default());
        world.insert_resource(Time::default());
        world.insert_resource(Input::default());
        world.insert_resource(WindowSize {
            width: 640,
            height: 480,
        });
        world.insert_resource(WindowTitle("Lucent".into()));
        world.insert_resource(lucent_scene::SceneKeptCurrent);
        let mut controllers = Schedule::default();
        controllers.add_systems((orbit_cameras, fly_cameras, advance_animation_players));
        let mut scene = Schedule::default();
        scene.add_systems(
            (
                lucent_scene::animate,
                lucent_scene::propagate_transforms,
                lucent_scene::propagate_visibility,
                lucent_scene::update_skins,
                lucent_scene::update_world_bounds,
            )
                .chain(),
        );
        Self {
            world,
            startup: Schedule::new(Startup),
            started: false,
            pre_update: Schedule::new(PreUpdate),
            update: Schedule::new(Update),
            fixed: Schedule::new(FixedUpdate),
            post_update: Schedule::new(PostUpdate),
            controllers,
            scene,
            accumulator: 0.0,
            size: (640, 480),
            title_statistics: false,
            vsync: true,
            backend: BackendChoice::Auto,
            renderer: None,
            close_on_escape: true,
            frame_limit: None,
            frame_time: None,
            screenshot: None,
            wants_screenshot: false,
            last_screenshot: None,
            render_options: lucent_render::RenderOptions::default(),
        }
    }

    /// The world: spawn entities and insert resources here.
    pub fn world_mut(&mut self) -> &mut World {
        &mut self.world
    }

    /// The world, read only.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Adds systems to one of the app's schedules ([`Startup`], [`PreUpdate`],
    /// [`FixedUpdate`], [`Update`], [`PostUpdate`]; see the module docs for their
    /// order). Systems added to `Startup` after the first frame never run.
    pub fn add_systems<S: AppSchedule, M>(
        &mut self,
        _schedule: S,
        systems: impl IntoScheduleConfigs<ScheduleSystem, M>,
    ) -> &mut Self {
        let schedule = match S::KIND {
            AppScheduleKind::Startup => &mut self.startup,
            AppScheduleKind::PreUpdate => &mut self.pre_update,
            AppScheduleKind::FixedUpdate => &mut self.fixed,
            AppScheduleKind::Update => &mut self.update,
            AppScheduleKind::PostUpdate => &mut self.post_update,
        };
        schedule.add_systems(systems);
        self
    }

    /// Sets the fixed step, seconds (positive and finite).
    pub fn set_fixed_step(&mut self, seconds: f32) -> Result<&mut Self, AppError> {
        if !(seconds > 0.0 && seconds.is_finite()) {
            return Err(AppError::BadSetting(format!(
                "the fixed step must be a positive number of seconds, not {seconds}"
            )));
        }
        self.world.resource_mut::<Time>().set_fixed_step(seconds);
        Ok(self)
    }

    /// Sets the image (window) size, pixels (each side at least 1).
    pub fn set_size(&mut self, width: u32, height: u32) -> Result<&mut Self, AppError> {
        if width == 0 || height == 0 {
            return Err(AppError::BadSetting(format!(
                "the size must be at least 1×1, not {width}×{height}"
            )));
        }
        self.size = (width, height);
        self.world.insert_resource(WindowSize { width, height });
        Ok(self)
    }

    /// The window title; systems change it later through the [`WindowTitle`]
    /// resource (this sets that too).
    pub fn set_title(&mut self, title: impl Into<String>) -> &mut Self {
        self.world.insert_resource(WindowTitle(title.into()));
        self
    }

    /// The window's title: the [`WindowTitle`] resource ("Lucent" if a system removed it).
    pub fn title(&self) -> String {
        self.world
            .get_resource::<WindowTitle>()
            .map_or_else(|| "Lucent".to_owned(), |t| t.0.clone())
    }

    /// Whether the window's title ends with the frame statistics (draws, triangles, CPU
    /// time, frame rate); default off.
    pub fn set_title_statistics(&mut self, on: bool) -> &mut Self {
        self.title_statistics = on;
        self
    }

    /// How frames are drawn (default [`lucent_render::RenderOptions::default`]: an
    /// entity that cannot be drawn is left out and reported, the game goes on); set
    /// `strict` in tests to fail on the first such entity instead.
    pub fn set_render_options(&mut self, options: lucent_render::RenderOptions) -> &mut Self {
        self.render_options = options;
        if let Some(renderer) = &mut self.renderer {
            renderer.set_options(options);
        }
        self
    }

    /// Whether a window waits for the display's refresh (default on).
    pub fn set_vsync(&mut self, vsync: bool) -> &mut Self {
        self.vsync = vsync;
        self
    }

    /// Whether Escape closes the window (default on).
    pub fn set_close_on_escape(&mut self, close: bool) -> &mut Self {
        self.close_on_escape = close;
        self
    }

    /// Closes the window after `frames` frames (smoke tests, recordings); `None` runs
    /// until it is closed.
    pub fn set_frame_limit(&mut self, frames: Option<u64>) -> &mut Self {
        self.frame_limit = frames;
        self
    }

    /// Makes windowed frames advance the clock by exactly `seconds` instead of the wall
    /// clock (`None`, the default): a windowed run then shows what a headless run of as
    /// many frames renders.
    pub fn set_frame_time(&mut self, seconds: Option<f32>) -> &mut Self {
        self.frame_time = seconds.filter(|s| s.is_finite() && *s >= 0.0);
        self
    }

    /// Asks a windowed run to copy each presented frame back from the window's surface
    /// (where the surface allows it), for [`App::window_screenshot`].
    pub fn set_window_screenshots(&mut self, on: bool) -> &mut Self {
        self.wants_screenshot = on;
        self
    }

    /// The last frame as presented in the window (RGBA, read from the surface), after a
    /// windowed run with [`App::set_window_screenshots`].
    pub fn window_screenshot(&self) -> Option<&RgbaImage> {
        self.screenshot.as_ref()
    }

    /// Writes the next frame drawn (headless or in the window) to `path` as a PNG, once:
    /// written whole or not at all (a temporary file renamed), the result in
    /// [`App::last_screenshot`].
    pub fn screenshot(&mut self, path: impl Into<std::path::PathBuf>) -> &mut Self {
        self.world.insert_resource(ScreenshotRequest(path.into()));
        self
    }

    /// What the last screenshot did: the file written, or why it was not.
    pub fn last_screenshot(&self) -> Option<&Result<std::path::PathBuf, String>> {
        self.last_screenshot.as_ref()
    }

    /// Serves a [`ScreenshotRequest`] after a frame was drawn: reads the frame back
    /// (waiting for it) and writes it.
    pub(crate) fn serve_screenshot(&mut self) {
        let Some(ScreenshotRequest(path)) = self.world.remove_resource::<ScreenshotRequest>()
        else {
            return;
        };
        let result = self
            .read_image()
            .map_err(|e| e.to_string())
            .and_then(|image| crate::write_png(&image, &path).map_err(|e| e.to_string()))
            .map(|()| path.clone());
        if let Err(e) = &result {
            eprintln!("lucent: screenshot {}: {e}", path.display());
        }
        self.last_screenshot = Some(result);
    }

    /// The last frame's image, read back from the renderer (after [`App::step`] or a
    /// windowed run); waits for it.
    pub fn read_image(&mut self) -> Result<RgbaImage, AppError> {
        let mut renderer = self
            .renderer
            .take()
            .ok_or_else(|| AppError::BadSetting("nothing has been rendered yet".into()))?;
        let image = renderer.read_image(&mut self.world);
        self.renderer = Some(renderer);
        Ok(image?)
    }

    /// Which GPU backend to render with (default: Vulkan, else GL, or `WGPU_BACKEND`).
    pub fn set_backend(&mut self, backend: BackendChoice) -> &mut Self {
        self.backend = backend;
        self
    }

    /// Runs the game logic of one frame of `delta` seconds (without drawing it):
    /// `Startup` on the first call, `PreUpdate`, the fixed steps due, `Update`, the
    /// camera controllers and animation players, the scene's bookkeeping (poses,
    /// `GlobalTransform`, visibility, skins, `WorldBounds`), `PostUpdate`.
    pub fn update(&mut self, delta: f32) {
        let delta = if delta.is_finite() {
            delta.max(0.0)
        } else {
            0.0
        };
        if !self.started {
            self.started = true;
            self.startup.run(&mut self.world);
        }
        let step = {
            let mut time = self.world.resource_mut::<Time>();
            time.begin_frame(delta);
            time.fixed_step()
        };
        self.pre_update.run(&mut self.world);
        self.accumulator += delta;
        let mut steps = 0;
        while self.accumulator >= step && steps < MAX_FIXED_STEPS_PER_FRAME {
            self.accumulator -= step;
            steps += 1;
            self.fixed.run(&mut self.world);
            self.world.resource_mut::<Time>().count_fixed_step();
        }
        if steps == MAX_FIXED_STEPS_PER_FRAME {
            self.accumulator = self.accumulator.min(step);
        }
        self.update.run(&mut self.world);
        self.controllers.run(&mut self.world);
        self.scene.run(&mut self.world);
        self.post_update.run(&mut self.world);
        // Again, for what PostUpdate changed (the same systems see only that); the
        // renderer then skips its own copies (`SceneKeptCurrent`).
        self.scene.run(&mut self.world);
    }

    /// Ends a frame: the input's one-frame states are cleared. (The renderer's frame
    /// clears the world's change trackers, once per drawn frame; frames that draw
    /// nothing keep them, so the renderer still sees what was removed meanwhile.)
    pub fn end_frame(&mut self) {
        self.world.resource_mut::<Input>().end_frame();
    }

    /// One whole frame of `delta` seconds: [`App::update`], the renderer's frame (not
    /// waited for), [`App::end_frame`].
    pub fn step(&mut self, delta: f32) -> Result<(), AppError> {
        self.update(delta);
        let (width, height) = self.size;
        self.renderer()?;
        if let Some(renderer) = self.renderer.as_mut() {
            renderer.render_frame(&mut self.world, width, height)?;
        }
        self.serve_screenshot();
        self.end_frame();
        Ok(())
    }

    /// The renderer, opened on first use.
    pub fn renderer(&mut self) -> Result<&mut Renderer, AppError> {
        if self.renderer.is_none() {
            let mut renderer = Renderer::new(GpuContext::new(self.backend)?);
            renderer.set_options(self.render_options);
            self.renderer = Some(renderer);
        }
        self.renderer
            .as_mut()
            .ok_or_else(|| AppError::BadSetting("no renderer".into()))
    }

    /// Renders `frames` frames offscreen, each `1/60` s apart, and returns the last
    /// one (deterministic: the same app gives the same image).
    pub fn run_headless(&mut self, frames: u32) -> Result<RgbaImage, AppError> {
        self.run_headless_at(frames, 60.0)
    }

    /// [`App::run_headless`] at `fps` frames per second of app time.
    pub fn run_headless_at(&mut self, frames: u32, fps: f32) -> Result<RgbaImage, AppError> {
        if frames == 0 || !(fps > 0.0 && fps.is_finite()) {
            return Err(AppError::BadSetting(format!(
                "a headless run needs at least one frame and a positive frame rate, not {frames} at {fps}"
            )));
        }
        for frame in 0..frames {
            self.step(if frame == 0 { 0.0 } else { 1.0 / fps })?;
        }
        self.read_image()
    }

    /// Runs an example program's app from its command line: `--headless OUT.png`
    /// renders `--frames N` frames (default 120) offscreen and writes the last one (a
    /// PNG, written whole or not at all); otherwise a window opens (`--frames N` closes
    /// it after N frames; `--no-vsync` presents without waiting for the display).
    /// `--backend vulkan|gl|auto` picks the GPU. Returns the exit
    /// status: 0, 2 for bad arguments or no display, 1 for other failures, with one
    /// line on stderr naming the problem.
    pub fn run_example(
        mut self,
        name: &str,
        args: impl IntoIterator<Item = String>,
    ) -> std::process::ExitCode {
        use std::process::ExitCode;
        let mut headless: Option<std::path::PathBuf> = None;
        let mut frames: Option<u32> = None;
        let mut args = args.into_iter();
        let fail = |message: String, code: u8| {
            eprintln!("{name}: error: {message}");
            ExitCode::from(code)
        };
        while let Some(arg) = args.next() {
            let mut value = |flag: &str| args.next().ok_or_else(|| format!("{flag} needs a value"));
            let parsed: Result<(), String> = match arg.as_str() {
                "--headless" => value("--headless").map(|v| headless = Some(v.into())),
                "--no-vsync" => {
                    self.vsync = false;
                    Ok(())
                }
                "--frames" => value("--frames").and_then(|v| {
                    v.parse::<u32>()
                        .ok()
                        .filter(|&n| n > 0)
                        .map(|n| frames = Some(n))
                        .ok_or_else(|| format!("--frames `{v}`: a positive whole number"))
                }),
                "--backend" => value("--backend").and_then(|v| {
                    let choice = match v.as_str() {
                        "vulkan" => BackendChoice::Vulkan,
                        "gl" => BackendChoice::Gl,
                        "auto" => BackendChoice::Auto,
                        other => {
                            return Err(format!("--backend `{other}`: use vulkan, gl or auto"));
                        }
                    };
                    self.backend = choice;
                    Ok(())
                }),
                "--help" | "-h" => {
                    println!(
                        "usage: {name} [--headless OUT.png] [--frames N] [--backend vulkan|gl|auto]"
                    );
                    return ExitCode::SUCCESS;
                }
                other => Err(format!("unknown argument `{other}` (try --help)")),
            };
            if let Err(message) = parsed {
                return fail(message, 2);
            }
        }
        match headless {
            Some(out) => {
                if let Err(e) = crate::require_png(&out) {
                    return fail(e.to_string(), 2);
                }
                let frames = frames.unwrap_or(120);
                match self.run_headless(frames) {
                    Ok(image) => match crate::write_png(&image, &out) {
                        Ok(()) => {
                            println!("{name}: {frames} frames; wrote {}", out.display());
                            ExitCode::SUCCESS
                        }
                        Err(e) => fail(e.to_string(), 2),
                    },
                    Err(AppError::BadSetting(m)) => fail(m, 2),
                    Err(e) => fail(e.to_string(), 1),
                }
            }
            None => {
                self.set_frame_limit(frames.map(u64::from));
                match self.run() {
                    Ok(_) => ExitCode::SUCCESS,
                    Err(e @ AppError::NoWindow(_)) => fail(e.to_string(), 2),
                    Err(e) => fail(e.to_string(), 1),
                }
            }
        }
    }

    /// Opens a window and runs until it is closed (or the frame limit), then returns
    /// the app, so its world (and [`App::read_image`], the last frame) can be inspected.
    pub fn run(self) -> Result<App, AppError> {
        window::run(self)
    }
}

#[cfg(test)]
mod tests;
