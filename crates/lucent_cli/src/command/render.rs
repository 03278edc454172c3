//! `lucent render`: a scene file, a glTF model or the built-in showcase to a PNG image,
//! on a GPU backend or the CPU reference renderer.

use crate::failure::{Backend, Failure};
use clap::ValueEnum;
use lucent::gltf::ImportOptions;
use lucent::render::{BackendChoice, GpuContext, Renderer};
use lucent::scene::{Camera, LightingModel, OutputEncoding, Shading, TransparencyMode};
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args, Default)]
pub(crate) struct RenderArgs {
    /// Scene file (RON) or glTF model (.gltf, .glb). Without it, the built-in showcase
    /// is rendered.
    scene: Option<PathBuf>,
    /// Output PNG path [default: showcase.png for the showcase, else the scene's name with .png]
    #[arg(long)]
    out: Option<PathBuf>,
    /// Image width in pixels.
    #[arg(long, default_value_t = 800)]
    width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 600)]
    height: u32,
    /// Graphics backend.
    #[arg(long, value_enum, default_value_t = Backend::Auto)]
    backend: Backend,
    /// Override the shading model of every material.
    #[arg(long, value_enum)]
    shading: Option<ShadingArg>,
    /// Override the reflection model of every material (for glTF models, Phong and
    /// Blinn-Phong take the shininess mapped from the roughness).
    #[arg(long, value_enum)]
    lighting: Option<LightingArg>,
    /// Output encoding [default: srgb for glTF models, the camera's (linear unless the
    /// scene says otherwise) for scene files].
    #[arg(long, value_enum)]
    output: Option<OutputArg>,
    /// How transparent entities are drawn: sorted-back-to-front, unsorted,
    /// sorted-triangles, depth-peeling[:LAYERS] (default 4 layers, at most 16) or
    /// weighted-blended [default: the camera's, SortedBackToFront unless the scene says
    /// otherwise].
    #[arg(long, value_parser = parse_transparency)]
    transparency: Option<TransparencyMode>,
    /// glTF models: pose the animation at this time in seconds (it loops).
    #[arg(long, default_value_t = 0.0)]
    time: f32,
    /// glTF models: the animation to pose, by name or index [default: the first].
    #[arg(long)]
    animation: Option<String>,
    /// glTF models without a camera: turn the framing camera about the vertical axis by
    /// this many degrees (180 shows the back) [default: 0, from the +Z side].
    #[arg(long, allow_hyphen_values = true)]
    camera_yaw: Option<f32>,
    /// glTF models without a camera: the framing camera's elevation in degrees, in
    /// (−90, 90) [default: 19.3, slightly above].
    #[arg(long, allow_hyphen_values = true)]
    camera_pitch: Option<f32>,
    /// Render this many frames; the image is the last one.
    #[arg(long, default_value_t = 1)]
    frames: u32,
    /// Orbit the camera about its target (around its up axis) by this many degrees
    /// per frame.
    #[arg(long, default_value_t = 0.0)]
    orbit: f32,
    /// Write each frame's statistics as one JSON object per line to this file, or to
    /// stdout with `-` (the summary line then goes to stderr).
    #[arg(long)]
    stats: Option<PathBuf>,
    /// Shadows: `off` removes every light's shadows (to compare), `on` gives the first
    /// four lights without shadow settings the defaults (docs/SPEC.md §9) [default: as
    /// the scene says].
    #[arg(long, value_enum)]
    shadows: Option<ShadowsArg>,
}

#[derive(Clone, Copy, PartialEq, ValueEnum)]
enum ShadowsArg {
    On,
    Off,
}

/// `--shadows`: every light's shadow settings removed (`off`), or the defaults given to
/// lights without any while fewer than four have shadows (`on`), in the light buffer's
/// order (points, directionals, spots).
fn set_shadows(world: &mut bevy_ecs::world::World, arg: ShadowsArg) {
    use lucent::scene::{DirectionalLight, PointLight, ShadowSettings, SpotLight};
    let mut shadowed = 0;
    let mut apply = |shadows: &mut Option<ShadowSettings>| match arg {
        ShadowsArg::Off => *shadows = None,
        ShadowsArg::On => {
            if shadows.is_none() && shadowed < lucent::scene::MAX_SHADOWED_LIGHTS {
                *shadows = Some(ShadowSettings::default());
            }
            shadowed += usize::from(shadows.is_some());
        }
    };
    for mut light in world.query::<&mut PointLight>().iter_mut(world) {
        apply(&mut light.shadows);
    }
    for mut light in world.query::<&mut DirectionalLight>().iter_mut(world) {
        apply(&mut light.shadows);
    }
    for mut light in world.query::<&mut SpotLight>().iter_mut(world) {
        apply(&mut light.shadows);
    }
}

impl RenderArgs {
    /// What `lucent` without a subcommand renders: the showcase at 800 × 600.
    pub(crate) fn showcase() -> Self {
        Self {
            width: 800,
            height: 600,
            frames: 1,
            ..Default::default()
        }
    }
}

#[derive(Clone, Copy, ValueEnum)]
enum ShadingArg {
    Flat,
    Gouraud,
    Phong,
}

impl ShadingArg {
    fn shading(self) -> Shading {
        match self {
            ShadingArg::Flat => Shading::Flat,
            ShadingArg::Gouraud => Shading::Gouraud,
            ShadingArg::Phong => Shading::Phong,
        }
    }
}

#[derive(Clone, Copy, ValueEnum)]
enum LightingArg {
    Phong,
    BlinnPhong,
    CookTorrance,
}

impl LightingArg {
    fn model(self) -> LightingModel {
        match self {
            LightingArg::Phong => LightingModel::Phong,
            LightingArg::BlinnPhong => LightingModel::BlinnPhong,
            LightingArg::CookTorrance => LightingModel::CookTorrance,
        }
    }
}

/// Appends the world's `FrameStats` as one JSON line.
fn push_stats(world: &bevy_ecs::world::World, lines: &mut String) -> Result<(), Failure> {
    let stats = Renderer::stats(world);
    let line = serde_json::to_string(&stats)
        .map_err(|e| Failure::other(format!("frame statistics: {e}")))?;
    lines.push_str(&line);
    lines.push('\n');
    Ok(())
}

/// `--transparency`: a mode's kebab-case name, `depth-peeling` with an optional
/// `:LAYERS`.
fn parse_transparency(text: &str) -> Result<TransparencyMode, String> {
    let (name, layers) = match text.split_once(':') {
        Some((name, layers)) => (name, Some(layers)),
        None => (text, None),
    };
    let mode = match (name, layers) {
        ("sorted-back-to-front", None) => TransparencyMode::SortedBackToFront,
        ("unsorted", None) => TransparencyMode::Unsorted,
        ("sorted-triangles", None) => TransparencyMode::SortedTriangles,
        ("weighted-blended", None) => TransparencyMode::WeightedBlended,
        ("depth-peeling", layers) => {
            let layers = match layers {
                None => 4,
                Some(l) => l
                    .parse::<u32>()
                    .ok()
                    .filter(|l| (1..=lucent::scene::MAX_PEEL_LAYERS).contains(l))
                    .ok_or_else(|| format!("depth-peeling layers `{l}`: use 1 to 16"))?,
            };
            TransparencyMode::DepthPeeling { layers }
        }
        _ => {
            return Err(format!(
                "`{text}`: use sorted-back-to-front, unsorted, sorted-triangles, \
                 depth-peeling[:LAYERS] or weighted-blended"
            ));
        }
    };
    Ok(mode)
}

#[derive(Clone, Copy, ValueEnum)]
enum OutputArg {
    Linear,
    Srgb,
}

pub(crate) fn run(args: RenderArgs) -> Result<(), Failure> {
    if args.width == 0 || args.height == 0 {
        return Err(Failure::input(format!(
            "image size {}×{} is invalid: width and height must be at least 1",
            args.width, args.height
        )));
    }
    let out = match (&args.out, &args.scene) {
        (Some(out), _) => out.clone(),
        (None, None) => PathBuf::from("showcase.png"),
        (None, Some(scene)) => scene.with_extension("png"),
    };
    lucent::require_png(&out).map_err(Failure::input)?;
    if args.frames == 0 {
        return Err(Failure::input("--frames must be at least 1"));
    }
    if !args.orbit.is_finite() {
        return Err(Failure::input(format!(
            "--orbit {} is not a finite number of degrees",
            args.orbit
        )));
    }
    if args.backend == Backend::Reference && (args.stats.is_some() || args.frames > 1) {
        return Err(Failure::input(
            "--frames and --stats need a GPU backend (the reference renderer draws one frame)",
        ));
    }
    let mut world = load_world(&args)?;
    for mut camera in world.query::<&mut Camera>().iter_mut(&mut world) {
        if let Some(output) = args.output {
            camera.output = match output {
                OutputArg::Linear => OutputEncoding::Linear,
                OutputArg::Srgb => OutputEncoding::Srgb,
            };
        }
        if let Some(mode) = args.transparency {
            camera.transparency = mode;
        }
    }
    let world = world;
    let (image, device, elapsed) = match args.backend {
        Backend::Reference => {
            let start = Instant::now();
            let image = lucent::reference::render(&world, args.width, args.height)
                .map_err(Failure::input)?
                .rgba;
            (
                image,
                "the CPU reference renderer".to_owned(),
                start.elapsed(),
            )
        }
        gpu_backend => {
            let choice = match gpu_backend {
                Backend::Vulkan => BackendChoice::Vulkan,
                Backend::Gl => BackendChoice::Gl,
                _ => BackendChoice::Auto,
            };
            let gpu = GpuContext::new(choice)?;
            let adapter = gpu.adapter.to_string();
            // A render job fails on an entity it cannot draw rather than leave it out.
            let mut renderer = Renderer::new(gpu);
            renderer.set_options(lucent::render::RenderOptions {
                strict: true,
                ..Default::default()
            });
            let mut world = world;
            let mut lines = String::new();
            let start = Instant::now();
            let mut camera0 = std::collections::HashMap::new();
            for frame in 0..args.frames {
                if args.orbit != 0.0 {
                    orbit(&mut world, &mut camera0, frame, args.orbit);
                }
                renderer.render_frame(&mut world, args.width, args.height)?;
                // The last frame's line is written once it was read back (depth
                // peeling's overflow count arrives then).
                if args.stats.is_some() && frame + 1 < args.frames {
                    push_stats(&world, &mut lines)?;
                }
            }
            let image = renderer.read_image(&mut world)?;
            if args.stats.is_some() {
                push_stats(&world, &mut lines)?;
            }
            let elapsed = start.elapsed();
            match args.stats.as_deref() {
                Some(path) if path == std::path::Path::new("-") => print!("{lines}"),
                Some(path) => lucent::write_text(&lines, path).map_err(Failure::input)?,
                None => {}
            }
            (image, adapter, elapsed)
        }
    };
    lucent::write_png(&image, &out).map_err(Failure::input)?;
    let stats_on_stdout = args.stats.as_deref() == Some(std::path::Path::new("-"));
    let summary = format!(
        "rendered {} ({}×{}, {} frame{}) on {device} in {:.1} ms",
        out.display(),
        args.width,
        args.height,
        args.frames,
        if args.frames == 1 { "" } else { "s" },
        elapsed.as_secs_f64() * 1e3
    );
    if stats_on_stdout {
        eprintln!("{summary}");
    } else {
        println!("{summary}");
    }
    Ok(())
}

/// The world `lucent render` draws: the showcase, a scene file or a glTF model, with the
/// `--shading` and `--lighting` overrides applied to every material.
fn load_world(args: &RenderArgs) -> Result<bevy_ecs::world::World, Failure> {
    let mut world = match args.scene.as_deref() {
        Some(path) if lucent::gltf_world::is_model(path) => {
            let options = ImportOptions {
                lighting: args.lighting.map(LightingArg::model),
                shading: args.shading.map(ShadingArg::shading),
                ..ImportOptions::default()
            };
            let mut world = bevy_ecs::world::World::new();
            let pose = lucent::gltf_world::Pose {
                animation: args.animation.clone(),
                time: args.time,
            };
            let framing = framing(args.camera_yaw, args.camera_pitch, args.width, args.height)?;
            let report =
                lucent::gltf_world::model_world_framed(path, &options, &pose, &framing, &mut world)
                    .map_err(Failure::input)?;
            if !report.framed && (args.camera_yaw.is_some() || args.camera_pitch.is_some()) {
                eprintln!(
                    "lucent: warning: {}: the model has its own camera; --camera-yaw and --camera-pitch apply to the framing camera only",
                    path.display()
                );
            }
            for warning in &report.warnings {
                eprintln!("lucent: warning: {}: {warning}", path.display());
            }
            if report.framed {
                eprintln!("lucent: {}: no camera; framing the model", path.display());
            }
            if report.default_light {
                eprintln!(
                    "lucent: {}: no light; adding a default light",
                    path.display()
                );
            }
            if let Some(shadows) = args.shadows {
                set_shadows(&mut world, shadows);
            }
            return Ok(world);
        }
        path => {
            if args.animation.is_some() || args.time != 0.0 {
                return Err(Failure::input(
                    "--time and --animation apply to glTF models (.gltf, .glb)",
                ));
            }
            if args.camera_yaw.is_some() || args.camera_pitch.is_some() {
                return Err(Failure::input(
                    "--camera-yaw and --camera-pitch apply to glTF models (.gltf, .glb)",
                ));
            }
            let scene = lucent::load_scene(path).map_err(Failure::input)?;
            // The models it places warn as `lucent render MODEL` does.
            for warning in scene.model_warnings() {
                eprintln!("lucent: warning: {warning}");
            }
            lucent::world_from(&scene)
        }
    };
    // On the world, so models placed by the scene file follow too.
    if let Some(shading) = args.shading {
        for mut material in world
            .query::<&mut lucent::scene::Material>()
            .iter_mut(&mut world)
        {
            material.shading = shading.shading();
        }
    }
    if let Some(lighting) = args.lighting {
        lucent::gltf_world::override_lighting(&mut world, lighting.model());
    }
    if let Some(shadows) = args.shadows {
        set_shadows(&mut world, shadows);
    }
    Ok(world)
}

/// The framing of `--camera-yaw` / `--camera-pitch` for a `width × height` image; a
/// pitch outside (−90°, 90°) or a non-finite angle is an input error.
pub(crate) fn framing(
    yaw: Option<f32>,
    pitch: Option<f32>,
    width: u32,
    height: u32,
) -> Result<lucent::gltf::Framing, Failure> {
    let yaw = yaw.unwrap_or(0.0);
    let pitch = pitch.unwrap_or_else(lucent::gltf::default_pitch_degrees);
    if !yaw.is_finite() {
        return Err(Failure::input(format!(
            "--camera-yaw {yaw}: must be a finite number of degrees"
        )));
    }
    if !(pitch.is_finite() && pitch.abs() < 90.0) {
        return Err(Failure::input(format!(
            "--camera-pitch {pitch}: must lie strictly between -90 and 90 degrees"
        )));
    }
    Ok(lucent::gltf::Framing {
        yaw_degrees: yaw,
        pitch_degrees: pitch,
        aspect: width.max(1) as f32 / height.max(1) as f32,
    })
}

/// Turns each of the world's cameras to `frame · degrees` about its target, from where
/// it was at frame 0.
fn orbit(
    world: &mut bevy_ecs::world::World,
    start: &mut std::collections::HashMap<bevy_ecs::entity::Entity, lucent::scene::Camera>,
    frame: u32,
    degrees: f32,
) {
    let mut query = world.query::<(bevy_ecs::entity::Entity, &mut lucent::scene::Camera)>();
    for (entity, mut camera) in query.iter_mut(world) {
        let first = *start.entry(entity).or_insert(*camera);
        *camera = first.orbited(degrees * frame as f32);
    }
}
