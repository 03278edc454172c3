//! The `lucent` command line: render scenes and glTF models to PNG, inspect models,
//! list adapters, compare images, run benchmarks.
//!
//! Exit status: 0 on success, 2 on bad input (unreadable or invalid scene, bad flag
//! value, bad size or output path), 1 on any other failure (no GPU, a wgpu error).

mod bench_commands;
mod diff_command;
mod view_command;

use bench_commands::BenchCommand;
use clap::{Parser, Subcommand, ValueEnum};
use diff_command::{DiffArgs, diff};
use lucent::gltf::ImportOptions;
use lucent::render::{BackendChoice, GpuContext, RenderError, Renderer};
use lucent::scene::{Camera, LightingModel, OutputEncoding, Shading, TransparencyMode};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;
use view_command::{ViewArgs, view};

#[derive(Parser)]
#[command(
    name = "lucent",
    version,
    about = "Lucent: render scenes with flat, Gouraud and Phong shading"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene file, a glTF model (.gltf, .glb) or the built-in showcase to a PNG
    /// image.
    Render(RenderArgs),
    /// Print what a glTF model holds: entities, meshes, triangles, materials, textures,
    /// lights, cameras and its rest-pose bounds.
    Inspect(InspectArgs),
    /// Open a scene file or glTF model in a window: orbit camera (drag, arrows,
    /// wheel), 1/2/3 flat/Gouraud/Phong (0: the file's), T the next transparency mode;
    /// the file is reloaded when it changes (a broken file keeps the last good scene).
    View(ViewArgs),
    /// List the graphics adapters wgpu finds.
    Info,
    /// Compare two images: share of pixels within 1/255 and 2/255, max difference,
    /// PSNR, FLIP mean. Exits 1 when a threshold is broken.
    Diff(DiffArgs),
    /// Benchmarks (a table on stdout).
    #[command(subcommand)]
    Bench(BenchCommand),
}

#[derive(clap::Args)]
struct InspectArgs {
    /// The model (.gltf or .glb).
    model: PathBuf,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
    /// Bound the model posed by its animation at this time in seconds (it loops).
    #[arg(long)]
    time: Option<f32>,
    /// The animation to pose, by name or index [default: the first].
    #[arg(long)]
    animation: Option<String>,
}

#[derive(clap::Args, Default)]
struct RenderArgs {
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
}

#[derive(Clone, Copy, Default, PartialEq, ValueEnum)]
pub(crate) enum Backend {
    /// Vulkan if available, else OpenGL (honours WGPU_BACKEND).
    #[default]
    Auto,
    Vulkan,
    Gl,
    /// The CPU reference renderer (f64, SPEC.md literally); needs no GPU.
    Reference,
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

/// A failure, with the exit status it maps to.
pub(crate) struct Failure {
    code: u8,
    message: String,
}

impl Failure {
    pub(crate) fn input(message: impl ToString) -> Self {
        Self {
            code: 2,
            message: message.to_string(),
        }
    }
    pub(crate) fn other(message: impl ToString) -> Self {
        Self {
            code: 1,
            message: message.to_string(),
        }
    }
}

impl From<RenderError> for Failure {
    fn from(e: RenderError) -> Self {
        match e {
            RenderError::BadSize { .. }
            | RenderError::BadCamera { .. }
            | RenderError::CameraCount { .. } => Failure::input(e),
            _ => Failure::other(e),
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        None => render(RenderArgs {
            width: 800,
            height: 600,
            frames: 1,
            ..Default::default()
        }),
        Some(Command::Render(args)) => render(args),
        Some(Command::Inspect(args)) => inspect(args),
        Some(Command::View(args)) => view(args),
        Some(Command::Info) => info(),
        Some(Command::Diff(args)) => diff(args),
        Some(Command::Bench(command)) => bench_commands::run(command),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(failure) => {
            eprintln!("lucent: error: {}", failure.message);
            ExitCode::from(failure.code)
        }
    }
}

fn render(args: RenderArgs) -> Result<(), Failure> {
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
            let mut renderer = Renderer::new(gpu);
            let mut world = world;
            let mut lines = String::new();
            let start = Instant::now();
            let mut camera0 = None;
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
        Some(path) if lucent::model::is_model(path) => {
            let options = ImportOptions {
                lighting: args.lighting.map(LightingArg::model),
                shading: args.shading.map(ShadingArg::shading),
                ..ImportOptions::default()
            };
            let mut world = bevy_ecs::world::World::new();
            let pose = lucent::model::Pose {
                animation: args.animation.clone(),
                time: args.time,
            };
            let report = lucent::model::model_world(path, &options, &pose, &mut world)
                .map_err(Failure::input)?;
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
            return Ok(world);
        }
        path => {
            if args.animation.is_some() || args.time != 0.0 {
                return Err(Failure::input(
                    "--time and --animation apply to glTF models (.gltf, .glb)",
                ));
            }
            lucent::world_from(&lucent::load_scene(path).map_err(Failure::input)?)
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
        lucent::model::override_lighting(&mut world, lighting.model());
    }
    Ok(world)
}

fn inspect(args: InspectArgs) -> Result<(), Failure> {
    if !lucent::model::is_model(&args.model) {
        return Err(Failure::input(format!(
            "{}: inspect reads glTF models (.gltf, .glb)",
            args.model.display()
        )));
    }
    let start = Instant::now();
    let model = lucent::gltf::Model::load(&args.model, &ImportOptions::default())
        .map_err(Failure::input)?;
    let elapsed = start.elapsed();
    let summary = if args.time.is_some() || args.animation.is_some() {
        let pose = lucent::model::Pose {
            animation: args.animation.clone(),
            time: args.time.unwrap_or(0.0),
        };
        match lucent::model::pose_index(&model, &args.model, &pose).map_err(Failure::input)? {
            Some(index) => {
                // Loop like the player: the clip time it would sample.
                let duration = model.animations()[index].clip.duration();
                let t = lucent::scene::animation::looped(pose.time, duration);
                model
                    .posed(index, t)
                    .map(|m| m.summary())
                    .unwrap_or_else(|| model.summary())
            }
            None => {
                return Err(Failure::input(format!(
                    "{}: --time: the model has no animation",
                    args.model.display()
                )));
            }
        }
    } else {
        model.summary()
    };
    if args.json {
        let json = serde_json::to_string_pretty(&summary)
            .map_err(|e| Failure::other(format!("summary: {e}")))?;
        println!("{json}");
    } else {
        println!("{}", args.model.display());
        println!("  entities   {}", summary.entities);
        println!("  meshes     {}", summary.meshes);
        println!("  triangles  {}", summary.triangles);
        println!("  materials  {}", summary.materials);
        println!("  textures   {}", summary.textures);
        println!("  lights     {}", summary.lights);
        println!("  cameras    {}", summary.cameras);
        match &summary.bounds {
            Some(b) => println!("  bounds     min {:?} max {:?}", b.min, b.max),
            None => println!("  bounds     none (nothing is drawn)"),
        }
        println!("  imported in {:.2} ms", elapsed.as_secs_f64() * 1e3);
    }
    for warning in model.warnings() {
        eprintln!("lucent: warning: {}: {warning}", args.model.display());
    }
    Ok(())
}

/// Turns the world's camera to `frame · degrees` about its target, from where it was
/// at frame 0.
fn orbit(
    world: &mut bevy_ecs::world::World,
    start: &mut Option<lucent::scene::Camera>,
    frame: u32,
    degrees: f32,
) {
    let mut query = world.query::<&mut lucent::scene::Camera>();
    for mut camera in query.iter_mut(world) {
        let first = *start.get_or_insert(*camera);
        *camera = first.orbited(degrees * frame as f32);
    }
}

fn info() -> Result<(), Failure> {
    let adapters = lucent::render::list_adapters();
    if adapters.is_empty() {
        return Err(Failure::other(
            "no adapters found on Vulkan or GL (install Mesa's lavapipe or llvmpipe for software rendering)",
        ));
    }
    for adapter in adapters {
        println!("{adapter}");
    }
    Ok(())
}
