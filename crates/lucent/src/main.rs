//! The `lucent` command line: render scenes to PNG, list adapters.
//!
//! Exit status: 0 on success, 2 on bad input (unreadable or invalid scene, bad flag
//! value, bad size or output path), 1 on any other failure (no GPU, a wgpu error).

use clap::{Parser, Subcommand, ValueEnum};
use lucent::render::{BackendChoice, GpuContext, RenderError, Renderer};
use lucent::scene::Shading;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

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
    /// Render a scene file (or the built-in showcase) to a PNG image.
    Render(RenderArgs),
    /// List the graphics adapters wgpu finds.
    Info,
    /// Compare two images: share of pixels within 1/255 and 2/255, max difference,
    /// PSNR, FLIP mean. Exits 1 when a threshold is broken.
    Diff(DiffArgs),
    /// Benchmarks (a table on stdout).
    #[command(subcommand)]
    Bench(BenchCommand),
}

#[derive(Subcommand)]
enum BenchCommand {
    /// Many shared-mesh cubes (half of them blended) under an orbiting camera, for
    /// N = 1k, 10k, 100k at 1280×720 and 320×180: frame time, CPU time by system,
    /// draws, uploads and memory per entity. The scene of shared/anchors/bevy_many.
    Scale(ScaleArgs),
    /// Run time against error: scenes with an exact answer per pixel (a sphere, an
    /// ellipsoid, a plane under a spot light) for every shading model, tessellation and
    /// image size; a table, a CSV, a plot of error against time, and the cheapest
    /// configuration for each error target.
    Accuracy(AccuracyArgs),
}

#[derive(clap::Args)]
struct AccuracyArgs {
    /// A small sweep (tessellations 8–64, 256² only): about 3 s on lavapipe with 2 cores.
    #[arg(long)]
    quick: bool,
    /// Also write the results as CSV here.
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Where to write the plot (PNG).
    #[arg(long, default_value = "accuracy.png")]
    plot: PathBuf,
    /// Graphics backend.
    #[arg(long, value_enum, default_value_t = Backend::Auto)]
    backend: Backend,
}

#[derive(clap::Args)]
struct ScaleArgs {
    /// Fewer frames, and N = 1k and 10k only (under a minute on a software GPU).
    #[arg(long)]
    quick: bool,
    /// Also write the results as CSV here.
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Graphics backend.
    #[arg(long, value_enum, default_value_t = Backend::Auto)]
    backend: Backend,
    /// Measured frames per configuration [default: 40, 10 with --quick].
    #[arg(long)]
    frames: Option<u32>,
    /// Entity counts to run (comma-separated) instead of the default set.
    #[arg(long, value_delimiter = ',')]
    entities: Option<Vec<u32>>,
    /// Frames kept in flight (1: wait for every frame; 2: pipelined, the default).
    #[arg(long, default_value_t = 2)]
    frames_in_flight: usize,
    /// Share of the cubes that are blended (alpha 0.5).
    #[arg(long, default_value_t = 0.5)]
    transparent_fraction: f32,
    /// Image sizes to run (comma-separated `WxH`) instead of 1280x720 and 320x180.
    #[arg(long, value_delimiter = ',', value_parser = parse_size)]
    sizes: Option<Vec<(u32, u32)>>,
    /// Draw every instance with its own draw call (the baseline instancing is
    /// measured against).
    #[arg(long)]
    no_batching: bool,
    /// Keep opaque instances in a fixed order instead of front to back.
    #[arg(long)]
    no_front_to_back: bool,
}

/// `WxH` with both sides at least 1.
fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let (w, h) = text
        .split_once(['x', '×'])
        .ok_or_else(|| format!("`{text}` is not WxH"))?;
    let side = |v: &str| {
        v.trim()
            .parse::<u32>()
            .ok()
            .filter(|&n| n > 0)
            .ok_or_else(|| format!("`{text}`: sides must be whole numbers ≥ 1"))
    };
    Ok((side(w)?, side(h)?))
}

#[derive(clap::Args)]
struct DiffArgs {
    /// The expected (reference) image.
    expected: PathBuf,
    /// The image to check.
    actual: PathBuf,
    /// Fail when any channel of any pixel differs by more than this (in 1/255 steps).
    #[arg(long)]
    max_channel_diff: Option<u8>,
    /// Fail when fewer than this percentage of pixels are within 2/255 (SPEC §5: 99.9).
    #[arg(long, default_value_t = 99.9)]
    min_within: f64,
    /// Fail when the FLIP mean exceeds this (0 = identical, 1 = worst).
    #[arg(long)]
    flip_mean: Option<f32>,
    /// Also write a difference image here (PNG; red where over --max-channel-diff).
    #[arg(long)]
    difference: Option<PathBuf>,
}

#[derive(clap::Args, Default)]
struct RenderArgs {
    /// Scene file (RON). Without it, the built-in showcase is rendered.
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
enum Backend {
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

/// A failure, with the exit status it maps to.
struct Failure {
    code: u8,
    message: String,
}

impl Failure {
    fn input(message: impl ToString) -> Self {
        Self {
            code: 2,
            message: message.to_string(),
        }
    }
    fn other(message: impl ToString) -> Self {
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
        Some(Command::Info) => info(),
        Some(Command::Diff(args)) => diff(args),
        Some(Command::Bench(BenchCommand::Scale(args))) => bench_scale(args),
        Some(Command::Bench(BenchCommand::Accuracy(args))) => bench_accuracy(args),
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
    let mut scene = lucent::load_scene(args.scene.as_deref()).map_err(Failure::input)?;
    if let Some(shading) = args.shading {
        scene.override_shading(match shading {
            ShadingArg::Flat => Shading::Flat,
            ShadingArg::Gouraud => Shading::Gouraud,
            ShadingArg::Phong => Shading::Phong,
        });
    }
    let world = lucent::world_from(&scene);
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
                if args.stats.is_some() {
                    let stats = Renderer::stats(&world);
                    let line = serde_json::to_string(&stats)
                        .map_err(|e| Failure::other(format!("frame statistics: {e}")))?;
                    lines.push_str(&line);
                    lines.push('\n');
                }
            }
            let image = renderer.read_image(&mut world)?;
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

fn bench_scale(args: ScaleArgs) -> Result<(), Failure> {
    use lucent::bench::{ScaleResult, ScaleScene, TABLE_HEADER, measure};
    if args.frames == Some(0) {
        return Err(Failure::input("--frames must be at least 1"));
    }
    if args.frames_in_flight == 0 {
        return Err(Failure::input("--frames-in-flight must be at least 1"));
    }
    require_csv(&args.csv)?;
    let choice = gpu_choice(args.backend, "bench scale")?;
    let counts = args.entities.clone().unwrap_or_else(|| {
        if args.quick {
            vec![1_000, 10_000]
        } else {
            vec![1_000, 10_000, 100_000]
        }
    });
    if counts.contains(&0) {
        return Err(Failure::input("--entities must all be at least 1"));
    }
    let frames = args.frames.unwrap_or(if args.quick { 10 } else { 40 });
    let warmup = if args.quick { 3 } else { 10 };
    if !(0.0..=1.0).contains(&args.transparent_fraction) {
        return Err(Failure::input(format!(
            "--transparent-fraction {} must lie in [0, 1]",
            args.transparent_fraction
        )));
    }
    let sizes = args
        .sizes
        .clone()
        .unwrap_or_else(|| vec![(1280, 720), (320, 180)]);
    let gpu = GpuContext::new(choice)?;
    let adapter = gpu.adapter.to_string();
    println!(
        "lucent bench scale on {adapter}: {frames} frames after {warmup} of warm-up, {} frame(s) in flight",
        args.frames_in_flight
    );
    let per_config = (warmup + frames + (frames / 2).max(3)) as u64;
    let bar = indicatif::ProgressBar::new(per_config * (counts.len() * sizes.len()) as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} frames {msg} [{elapsed}]")
            .map_err(|e| Failure::other(e.to_string()))?,
    );
    let mut results: Vec<ScaleResult> = Vec::new();
    for &(width, height) in &sizes {
        for &n in &counts {
            bar.set_message(format!("N = {n}, {width}×{height}"));
            let scene = ScaleScene::new(n, args.transparent_fraction);
            let mut renderer = Renderer::new(gpu.clone());
            renderer.set_frames_in_flight(args.frames_in_flight);
            renderer.set_options(lucent::render::RenderOptions {
                batching: !args.no_batching,
                opaque_front_to_back: !args.no_front_to_back,
            });
            let result = measure(&mut renderer, &scene, width, height, warmup, frames, || {
                bar.inc(1)
            })?;
            results.push(result);
        }
    }
    bar.finish_and_clear();
    println!("{TABLE_HEADER}");
    for r in &results {
        println!("{}", r.row());
    }
    println!();
    println!("Lucent CPU µs per frame by system (median):");
    for r in &results {
        let systems: Vec<String> = r
            .cpu_by_system
            .iter()
            .map(|(n, us)| format!("{n} {us:.0}"))
            .collect();
        println!(
            "  N = {} {}×{}: {}",
            r.entities,
            r.width,
            r.height,
            systems.join(", ")
        );
    }
    if let Some(path) = &args.csv {
        let mut text = String::from(ScaleResult::CSV_HEADER);
        text.push('\n');
        for r in &results {
            text.push_str(&r.csv());
            text.push('\n');
        }
        lucent::write_text(&text, path).map_err(Failure::input)?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

fn gpu_choice(backend: Backend, command: &str) -> Result<BackendChoice, Failure> {
    match backend {
        Backend::Vulkan => Ok(BackendChoice::Vulkan),
        Backend::Gl => Ok(BackendChoice::Gl),
        Backend::Auto => Ok(BackendChoice::Auto),
        Backend::Reference => Err(Failure::input(format!(
            "{command} measures a GPU backend; --backend reference has no frames to time"
        ))),
    }
}

fn require_csv(path: &Option<PathBuf>) -> Result<(), Failure> {
    match path {
        Some(path)
            if path
                .extension()
                .is_none_or(|e| !e.eq_ignore_ascii_case("csv")) =>
        {
            Err(Failure::input(format!(
                "{}: the CSV output path must end in .csv",
                path.display()
            )))
        }
        _ => Ok(()),
    }
}

fn bench_accuracy(args: AccuracyArgs) -> Result<(), Failure> {
    use lucent::accuracy::{
        CSV_HEADER, CellSpec, ExactScene, TABLE_HEADER, conclusions, measure_cell, plot,
    };
    require_csv(&args.csv)?;
    lucent::require_png(&args.plot).map_err(Failure::input)?;
    let choice = gpu_choice(args.backend, "bench accuracy")?;
    let (tessellations, sizes, warmup, frames): (&[u32], &[u32], u32, u32) = if args.quick {
        (&[8, 16, 32, 64], &[256], 1, 3)
    } else {
        (&[8, 16, 32, 64, 128, 256], &[256, 1024], 2, 9)
    };
    let gpu = GpuContext::new(choice)?;
    let adapter = gpu.adapter.to_string();
    let timing = if gpu.has_timestamps() {
        "GPU time from timestamp queries"
    } else {
        "wall time of submit-and-wait (no timestamp queries on this adapter)"
    };
    println!(
        "lucent bench accuracy on {adapter}: median of {frames} frames after {warmup} of warm-up; {timing}"
    );
    let cells_total = ExactScene::ALL.len() * sizes.len() * tessellations.len() * 3;
    let bar = indicatif::ProgressBar::new(cells_total as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} cells {msg} [{elapsed}]")
            .map_err(|e| Failure::other(e.to_string()))?,
    );
    let mut renderer = Renderer::new(gpu);
    let mut cells = Vec::new();
    for scene in ExactScene::ALL {
        for &size in sizes {
            // One exact image per scene and size, covered as for the coarsest mesh, so
            // every cell is measured over the same pixels.
            let coarsest = tessellations.iter().copied().min().unwrap_or(8);
            let reference_world = scene
                .world(coarsest, Shading::Phong)
                .map_err(|e| Failure::other(e.to_string()))?;
            let exact = scene
                .exact(&reference_world, coarsest, size)
                .map_err(Failure::other)?;
            for &t in tessellations {
                for shading in Shading::ALL {
                    bar.set_message(format!("{} {} t={t} {size}²", scene.name(), shading.name()));
                    let spec = CellSpec {
                        scene,
                        shading,
                        tessellation: t,
                        size,
                    };
                    let cell = measure_cell(&mut renderer, spec, warmup, frames, &exact)?;
                    cells.push(cell);
                    bar.inc(1);
                }
            }
        }
    }
    bar.finish_and_clear();
    println!("{TABLE_HEADER}");
    for cell in &cells {
        println!("{}", cell.row());
    }
    println!();
    for sentence in conclusions(&cells, &[1.0, 4.0]) {
        println!("{sentence}");
    }
    if let Some(path) = &args.csv {
        let mut text = String::from(CSV_HEADER);
        text.push('\n');
        for cell in &cells {
            text.push_str(&cell.csv());
            text.push('\n');
        }
        lucent::write_text(&text, path).map_err(Failure::input)?;
        println!("wrote {}", path.display());
    }
    let largest = sizes.iter().copied().max().unwrap_or(256);
    let title = format!("Lucent: mean error against frame time at {largest}², {adapter}");
    plot(&cells, largest, &title, &args.plot).map_err(Failure::other)?;
    println!("wrote {}", args.plot.display());
    Ok(())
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

fn read_image(path: &std::path::Path) -> Result<image::RgbaImage, Failure> {
    image::open(path)
        .map(|i| i.to_rgba8())
        .map_err(|e| Failure::input(format!("{}: cannot read the image: {e}", path.display())))
}

fn diff(args: DiffArgs) -> Result<(), Failure> {
    if !(0.0..=100.0).contains(&args.min_within) {
        return Err(Failure::input(format!(
            "--min-within {} is not a percentage in [0, 100]",
            args.min_within
        )));
    }
    let expected = read_image(&args.expected)?;
    let actual = read_image(&args.actual)?;
    let metrics = lucent::compare::compare(&expected, &actual).map_err(Failure::input)?;
    println!("{metrics}");
    if let Some(path) = &args.difference {
        let highlight = args.max_channel_diff.unwrap_or(8);
        let image = lucent::compare::difference_image(&expected, &actual, highlight);
        lucent::write_png(&image, path).map_err(Failure::input)?;
        println!("difference image: {}", path.display());
    }
    let thresholds = lucent::compare::Thresholds {
        max_channel_diff: args.max_channel_diff,
        min_within_2: Some(args.min_within / 100.0),
        max_flip_mean: args.flip_mean,
    };
    let violations = thresholds.violations(&metrics);
    if violations.is_empty() {
        Ok(())
    } else {
        Err(Failure::other(format!(
            "images differ: {}",
            violations.join("; ")
        )))
    }
}
