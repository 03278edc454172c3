//! [`App::run`](super::App::run): a winit 0.30 window presenting the renderer's frames.
//!
//! Each frame: the wall-clock delta drives [`App::update`](super::App::update), the
//! renderer draws into its offscreen target at the window's size, and `shaders/blit.wgsl`
//! copies it pixel for pixel to the surface, whose format follows the camera's output
//! encoding (a non-sRGB format for `Linear`, sRGB for `Srgb`), so the window shows the
//! bytes a headless run writes. Resizing resizes both; closing the window (or Escape
//! when [`App::set_close_on_escape`](super::App::set_close_on_escape)) ends the loop.
//! Keyboard, mouse buttons, cursor and wheel feed [`Input`]. Without a display the run
//! fails with [`AppError::NoWindow`] before anything is drawn. winit allows one event
//! loop per process: a second windowed run in the same process fails with
//! [`AppError::NoWindow`].

use super::{App, AppError, Input, Key, MouseButton};
use lucent_render::{GpuContext, Renderer};
use std::sync::Arc;
use std::time::Instant;
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{KeyCode, PhysicalKey};
use winit::window::{Window, WindowId};

const BLIT_WGSL: &str = include_str!("../../shaders/blit.wgsl");

/// What a window's frames need once it exists.
struct Presenter {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    adapter: wgpu::Adapter,
    config: Option<wgpu::SurfaceConfiguration>,
    layout: wgpu::BindGroupLayout,
    module: wgpu::ShaderModule,
    /// The blit pipeline for the surface's current format.
    pipeline: Option<(wgpu::TextureFormat, wgpu::RenderPipeline)>,
    /// When the title was last set.
    titled: Instant,
    /// The title last shown.
    title_shown: String,
    /// The blit's bind group and the target texture it reads (remade when the renderer
    /// makes a new target: a resize, another encoding).
    source: Option<(wgpu::Texture, wgpu::BindGroup)>,
    /// The screenshot buffer and the size it is for.
    shot: Option<((u32, u32), wgpu::Buffer)>,
}

struct Runner {
    app: App,
    presenter: Option<Presenter>,
    last: Option<Instant>,
    error: Option<AppError>,
}

pub(super) fn run(mut app: App) -> Result<App, AppError> {
    // X11 and Wayland need a display named in the environment.
    #[cfg(all(unix, not(target_vendor = "apple")))]
    {
        let has_display = ["DISPLAY", "WAYLAND_DISPLAY"]
            .iter()
            .any(|v| std::env::var_os(v).is_some_and(|s| !s.is_empty()));
        if !has_display {
            return Err(AppError::NoWindow(
                "neither DISPLAY nor WAYLAND_DISPLAY is set".into(),
            ));
        }
    }
    let mut builder = EventLoop::builder();
    // Any thread may run the app (a test's, say), not only the main one.
    #[cfg(all(unix, not(target_vendor = "apple")))]
    {
        winit::platform::x11::EventLoopBuilderExtX11::with_any_thread(&mut builder, true);
        winit::platform::wayland::EventLoopBuilderExtWayland::with_any_thread(&mut builder, true);
    }
    let event_loop = builder
        .build()
        .map_err(|e| AppError::NoWindow(e.to_string()))?;
    event_loop.set_control_flow(ControlFlow::Poll);
    app.renderer = None;
    let mut runner = Runner {
        app,
        presenter: None,
        last: None,
        error: None,
    };
    event_loop
        .run_app(&mut runner)
        .map_err(|e| AppError::NoWindow(e.to_string()))?;
    match runner.error {
        Some(error) => Err(error),
        None => Ok(runner.app),
    }
}

impl Runner {
    fn fail(&mut self, event_loop: &ActiveEventLoop, error: AppError) {
        self.error.get_or_insert(error);
        event_loop.exit();
    }

    fn open(&mut self, event_loop: &ActiveEventLoop) -> Result<(), AppError> {
        let (width, height) = self.app.size;
        let attributes = Window::default_attributes()
            .with_title(self.app.title())
            .with_inner_size(winit::dpi::PhysicalSize::new(width, height));
        let window = Arc::new(
            event_loop
                .create_window(attributes)
                .map_err(|e| AppError::NoWindow(e.to_string()))?,
        );
        let (gpu, surface, adapter) = GpuContext::for_window(self.app.backend, window.clone())?;
        let device = &gpu.device;
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("blit.wgsl"),
            source: wgpu::ShaderSource::Wgsl(BLIT_WGSL.into()),
        });
        let layout = lucent_render::texture_layout(device, "blit");
        let mut renderer = Renderer::new(gpu);
        renderer.set_options(self.app.render_options);
        self.app.renderer = Some(renderer);
        self.presenter = Some(Presenter {
            window,
            surface,
            adapter,
            config: None,
            layout,
            module,
            pipeline: None,
            titled: Instant::now() - std::time::Duration::from_secs(1),
            title_shown: String::new(),
            source: None,
            shot: None,
        });
        Ok(())
    }

    /// One frame: update, render offscreen, blit to the surface, present.
    fn frame(&mut self) -> Result<(), AppError> {
        let now = Instant::now();
        let wall = self
            .last
            .map_or(0.0, |last| now.duration_since(last).as_secs_f32());
        self.last = Some(now);
        let first = self.app.world.resource::<super::Time>().frame() == 0;
        // A stall (a dragged window, a breakpoint) counts as at most a quarter second.
        let delta = match self.app.frame_time {
            Some(step) if !first => step,
            Some(_) => 0.0,
            None => wall.min(0.25),
        };
        let Some(presenter) = self.presenter.as_mut() else {
            return Ok(());
        };
        // A system asked for another size through `WindowSize`: ask the window.
        let wanted = *self.app.world.resource::<super::WindowSize>();
        if (wanted.width, wanted.height) != self.app.size && wanted.width > 0 && wanted.height > 0 {
            let _ = presenter
                .window
                .request_inner_size(winit::dpi::PhysicalSize::new(wanted.width, wanted.height));
            self.app.size = (wanted.width, wanted.height);
        }
        let size = presenter.window.inner_size();
        if size.width == 0 || size.height == 0 {
            // Minimised: the game still runs, nothing is drawn.
            self.app.update(delta);
            self.app.end_frame();
            return Ok(());
        }
        if self.app.size != (size.width, size.height) {
            self.app.set_size(size.width, size.height)?;
        }
        self.app.update(delta);
        let (width, height) = self.app.size;
        let renderer = self
            .app
            .renderer
            .as_mut()
            .ok_or_else(|| AppError::BadSetting("no renderer".into()))?;
        renderer.render_frame(&mut self.app.world, width, height)?;
        let gpu = renderer.gpu().clone();
        let target = Renderer::color_target(&self.app.world)
            .ok_or_else(|| AppError::BadSetting("no frame to present".into()))?;
        // The surface follows the target: its size, and sRGB-ness (the camera's output).
        let format = surface_format(&presenter.surface, &presenter.adapter, target.format())?;
        let present_mode = if self.app.vsync {
            wgpu::PresentMode::AutoVsync
        } else {
            wgpu::PresentMode::AutoNoVsync
        };
        let wants_screenshot = self.app.wants_screenshot;
        presenter.configure(
            &gpu,
            (width, height),
            format,
            present_mode,
            wants_screenshot,
        );
        let Some(frame) = presenter.acquire() else {
            self.app.end_frame();
            return Ok(());
        };
        let frame = frame?;
        presenter.blit(&gpu, target, &frame);
        if presenter.copies() {
            self.app.screenshot = presenter.screenshot(&gpu, &frame);
        }
        presenter.window.pre_present_notify();
        gpu.queue.present(frame);
        gpu.check_errors()?;
        self.app.serve_screenshot();
        presenter.update_title(&self.app, now, delta);
        self.app.end_frame();
        Ok(())
    }
}

impl Presenter {
    /// (Re)configures the surface when its size, format or present mode changed (or a
    /// frame asked for it), and makes the blit pipeline for its format.
    fn configure(
        &mut self,
        gpu: &GpuContext,
        (width, height): (u32, u32),
        format: wgpu::TextureFormat,
        present_mode: wgpu::PresentMode,
        wants_screenshot: bool,
    ) {
        let reconfigure = self.config.as_ref().is_none_or(|c| {
            c.width != width
                || c.height != height
                || c.format != format
                || c.present_mode != present_mode
        });
        if reconfigure {
            let caps = self.surface.get_capabilities(&self.adapter);
            let copy = wants_screenshot && caps.usages.contains(wgpu::TextureUsages::COPY_SRC);
            let config = wgpu::SurfaceConfiguration {
                usage: if copy {
                    wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC
                } else {
                    wgpu::TextureUsages::RENDER_ATTACHMENT
                },
                format,
                width,
                height,
                present_mode,
                desired_maximum_frame_latency: 2,
                alpha_mode: wgpu::CompositeAlphaMode::Auto,
                view_formats: Vec::new(),
                color_space: Default::default(),
            };
            self.surface.configure(&gpu.device, &config);
            self.config = Some(config);
        }
        if self.pipeline.as_ref().is_none_or(|(f, _)| *f != format) {
            self.pipeline = Some((format, blit_pipeline(&gpu.device, self, format)));
        }
    }

    /// The surface texture to draw this frame into: `None` to skip the frame (the
    /// surface is outdated, or busy), an error when it was lost. A suboptimal or
    /// outdated surface is configured again next frame.
    fn acquire(&mut self) -> Option<Result<wgpu::SurfaceTexture, AppError>> {
        match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(frame) => Some(Ok(frame)),
            wgpu::CurrentSurfaceTexture::Suboptimal(frame) => {
                self.config = None;
                Some(Ok(frame))
            }
            wgpu::CurrentSurfaceTexture::Outdated => {
                self.config = None;
                None
            }
            wgpu::CurrentSurfaceTexture::Lost => Some(Err(AppError::NoWindow(
                "the window's surface was lost".into(),
            ))),
            _ => None,
        }
    }

    /// Draws `target` over the whole surface texture and submits it.
    fn blit(&mut self, gpu: &GpuContext, target: &wgpu::Texture, frame: &wgpu::SurfaceTexture) {
        if self.source.as_ref().is_none_or(|(t, _)| t != target) {
            let view = target.create_view(&Default::default());
            let group = gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("blit"),
                layout: &self.layout,
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&view),
                }],
            });
            self.source = Some((target.clone(), group));
        }
        let (Some((_, group)), Some((_, pipeline))) = (&self.source, &self.pipeline) else {
            return;
        };
        let view = frame.texture.create_view(&Default::default());
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("present"),
            });
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("present"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, group, &[]);
            pass.draw(0..3, 0..1);
        }
        gpu.queue.submit([encoder.finish()]);
    }

    /// Whether the surface can be read back (a screenshot was asked for and the
    /// surface allows copies).
    fn copies(&self) -> bool {
        self.config
            .as_ref()
            .is_some_and(|c| c.usage.contains(wgpu::TextureUsages::COPY_SRC))
    }

    /// The surface texture as drawn, read back through a buffer kept per size.
    fn screenshot(
        &mut self,
        gpu: &GpuContext,
        frame: &wgpu::SurfaceTexture,
    ) -> Option<image::RgbaImage> {
        let (w, h) = (frame.texture.width(), frame.texture.height());
        let padded = lucent_render::padded_row(w);
        if self.shot.as_ref().is_none_or(|(size, _)| *size != (w, h)) {
            let buffer = gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("window screenshot"),
                size: padded as u64 * h as u64,
                usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                mapped_at_creation: false,
            });
            self.shot = Some(((w, h), buffer));
        }
        let (_, buffer) = self.shot.as_ref()?;
        lucent_render::read_texture_into(gpu, &frame.texture, buffer, padded).ok()
    }

    /// The title — the game's [`super::WindowTitle`], its status line, and the frame
    /// statistics when the app asks for them — at most four times a second.
    fn update_title(&mut self, app: &App, now: Instant, delta: f32) {
        if now.duration_since(self.titled).as_secs_f32() < 0.25 {
            return;
        }
        let title = app.title();
        let status = app
            .world
            .get_resource::<super::WindowStatus>()
            .map(|s| s.0.as_str());
        let statistics = app.title_statistics.then(|| {
            let stats = Renderer::stats(&app.world);
            format!(
                "{} draws, {} triangles, {:.0} µs CPU, {:.0} fps",
                stats.draws,
                stats.triangles,
                stats.cpu_us.total(),
                if delta > 0.0 { 1.0 / delta } else { 0.0 }
            )
        });
        let text = super::time::title_text(&title, status, statistics);
        if text != self.title_shown {
            self.window.set_title(&text);
            self.title_shown = text;
        }
        self.titled = now;
    }
}

/// The surface format for a target of `target` format: the same sRGB-ness, preferring
/// the target's own format.
fn surface_format(
    surface: &wgpu::Surface<'_>,
    adapter: &wgpu::Adapter,
    target: wgpu::TextureFormat,
) -> Result<wgpu::TextureFormat, AppError> {
    let caps = surface.get_capabilities(adapter);
    let srgb = target.is_srgb();
    caps.formats
        .iter()
        .copied()
        .find(|&f| f == target)
        .or_else(|| {
            caps.formats.iter().copied().find(|f| {
                f.is_srgb() == srgb
                    && matches!(
                        f.remove_srgb_suffix(),
                        wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Rgba8Unorm
                    )
            })
        })
        .ok_or_else(|| {
            AppError::NoWindow(format!(
                "the window offers no 8-bit {} format (it offers {:?})",
                if srgb { "sRGB" } else { "linear" },
                caps.formats
            ))
        })
}

fn blit_pipeline(
    device: &wgpu::Device,
    presenter: &Presenter,
    format: wgpu::TextureFormat,
) -> wgpu::RenderPipeline {
    let target = wgpu::ColorTargetState {
        format,
        blend: None,
        write_mask: wgpu::ColorWrites::ALL,
    };
    lucent_render::fullscreen_pipeline(
        device,
        &presenter.module,
        &[&presenter.layout],
        "fs_blit",
        target,
    )
}

impl ApplicationHandler for Runner {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.presenter.is_none()
            && let Err(e) = self.open(event_loop)
        {
            self.fail(event_loop, e);
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        let input = &mut *self.app.world.resource_mut::<Input>();
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::KeyboardInput { event, .. } => {
                if let PhysicalKey::Code(code) = event.physical_key
                    && let Some(key) = key_of(code)
                {
                    match event.state {
                        ElementState::Pressed => input.press(key),
                        ElementState::Released => input.release(key),
                    }
                    if key == Key::Escape && self.app.close_on_escape {
                        event_loop.exit();
                    }
                }
            }
            WindowEvent::MouseInput { state, button, .. } => {
                let button = match button {
                    winit::event::MouseButton::Left => Some(MouseButton::Left),
                    winit::event::MouseButton::Right => Some(MouseButton::Right),
                    winit::event::MouseButton::Middle => Some(MouseButton::Middle),
                    _ => None,
                };
                if let Some(button) = button {
                    match state {
                        ElementState::Pressed => input.press_button(button),
                        ElementState::Released => input.release_button(button),
                    }
                }
            }
            WindowEvent::CursorMoved { position, .. } => {
                input.move_cursor(Some(glam::Vec2::new(position.x as f32, position.y as f32)))
            }
            WindowEvent::CursorLeft { .. } => input.move_cursor(None),
            WindowEvent::MouseWheel { delta, .. } => input.scroll(match delta {
                MouseScrollDelta::LineDelta(_, y) => y,
                MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
            }),
            WindowEvent::Focused(false) => input.release_all(),
            WindowEvent::RedrawRequested => {
                if let Err(e) = self.frame() {
                    self.fail(event_loop, e);
                    return;
                }
                if let Some(limit) = self.app.frame_limit
                    && self.app.world.resource::<super::Time>().frame() >= limit
                {
                    event_loop.exit();
                }
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, _: &ActiveEventLoop) {
        if let Some(presenter) = &self.presenter {
            presenter.window.request_redraw();
        }
    }
}

fn key_of(code: KeyCode) -> Option<Key> {
    use KeyCode as C;
    Some(match code {
        C::KeyA => Key::A,
        C::KeyB => Key::B,
        C::KeyC => Key::C,
        C::KeyD => Key::D,
        C::KeyE => Key::E,
        C::KeyF => Key::F,
        C::KeyG => Key::G,
        C::KeyH => Key::H,
        C::KeyI => Key::I,
        C::KeyJ => Key::J,
        C::KeyK => Key::K,
        C::KeyL => Key::L,
        C::KeyM => Key::M,
        C::KeyN => Key::N,
        C::KeyO => Key::O,
        C::KeyP => Key::P,
        C::KeyQ => Key::Q,
        C::KeyR => Key::R,
        C::KeyS => Key::S,
        C::KeyT => Key::T,
        C::KeyU => Key::U,
        C::KeyV => Key::V,
        C::KeyW => Key::W,
        C::KeyX => Key::X,
        C::KeyY => Key::Y,
        C::KeyZ => Key::Z,
        C::Digit0 => Key::Digit0,
        C::Digit1 => Key::Digit1,
        C::Digit2 => Key::Digit2,
        C::Digit3 => Key::Digit3,
        C::Digit4 => Key::Digit4,
        C::Digit5 => Key::Digit5,
        C::Digit6 => Key::Digit6,
        C::Digit7 => Key::Digit7,
        C::Digit8 => Key::Digit8,
        C::Digit9 => Key::Digit9,
        C::ArrowLeft => Key::Left,
        C::ArrowRight => Key::Right,
        C::ArrowUp => Key::Up,
        C::ArrowDown => Key::Down,
        C::Space => Key::Space,
        C::Enter => Key::Enter,
        C::Escape => Key::Escape,
        C::Tab => Key::Tab,
        C::Backspace => Key::Backspace,
        C::ShiftLeft => Key::ShiftLeft,
        C::ShiftRight => Key::ShiftRight,
        C::ControlLeft => Key::ControlLeft,
        C::ControlRight => Key::ControlRight,
        C::AltLeft => Key::AltLeft,
        C::AltRight => Key::AltRight,
        C::F1 => Key::F1,
        C::F2 => Key::F2,
        C::F3 => Key::F3,
        C::F4 => Key::F4,
        C::F5 => Key::F5,
        C::F6 => Key::F6,
        C::F7 => Key::F7,
        C::F8 => Key::F8,
        C::F9 => Key::F9,
        C::F10 => Key::F10,
        C::F11 => Key::F11,
        C::F12 => Key::F12,
        _ => return None,
    })
}
