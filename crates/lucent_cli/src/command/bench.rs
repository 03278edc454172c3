//! The `lucent bench` subcommands: `scale`, `transparency` and `accuracy`. The
//! measurements live in the library (`lucent_cli::scale`, `lucent_cli::transparency`,
//! `lucent_cli::accuracy`); this module parses the flags, drives them with a progress
//! bar and prints the tables.

use super::bench_io::{progress_bar, require_csv, write_csv};
use crate::failure::{Backend, Failure};
use clap::Subcommand;
use lucent::render::{GpuContext, Renderer};
use lucent::scene::Shading;
use std::path::PathBuf;

#[derive(Subcommand)]
pub(crate) enum BenchCommand {
    /// Many shared-mesh cubes (half of them blended) under an orbiting camera, for
    /// N = 1k, 10k, 100k at 1280×720 and 320×180: frame time, CPU time by system,
    /// draws, uploads and memory per entity. The scene of shared/anchors/bevy_many.
    Scale(ScaleArgs),
    /// Run time against error: scenes with an exact answer per pixel (a sphere, an
    /// ellipsoid, a plane under a spot light) for every shading model, tessellation and
    /// image size; a table, a CSV, a plot of error against time, and the cheapest
    /// configuration for each error target.
    Accuracy(AccuracyArgs),
    /// Run time against error for the transparency modes: overlapping panes,
    /// intersecting planes, a concave sheet, the glass example and a field of blended
    /// cubes, each in every mode, against the exact per-fragment answer.
    Transparency(TransparencyArgs),
    /// What a game does besides drawing: ray casts into the many-cubes scene (10 000
    /// cubes; the hierarchy against a scan of every box) and churn (1 000 cubes spawned
    /// and 1 000 despawned per frame with 20 000 alive, rendered at 320×180).
    Gameplay(GameplayArgs),
    /// Shadow maps against the exact answer: a ball over a floor under each light kind,
    /// a cube's contact, grazing light, a grid of cubes, a window frame and glass panes,
    /// for every resolution, filter and cascade count: frame time, acne and leaks
    /// outside the band, mean error, contact gap; a table, a CSV and a plot.
    Shadows(super::bench_shadows::ShadowsArgs),
    /// Screen-space text: 1 000 labels changing every frame, then never: the CPU the
    /// layer costs per frame, its GPU pass and its uploads.
    Text(super::bench_text::TextArgs),
}

#[derive(clap::Args)]
pub(crate) struct GameplayArgs {
    /// Fewer rays and frames, ray casts into 1 000 and 10 000 cubes only (a few
    /// seconds).
    #[arg(long)]
    quick: bool,
    /// Graphics backend (for the churn frames).
    #[arg(long, value_enum, default_value_t = Backend::Auto)]
    backend: Backend,
    /// Rays cast per scene [default: 20 000, 2 000 with --quick]; 0 skips the ray casts.
    #[arg(long)]
    rays: Option<u32>,
    /// Also reload this scene file or glTF model 100 times as `lucent view` does and
    /// report the process's resident memory and the renderer's GPU asset memory.
    #[arg(long)]
    reload: Option<PathBuf>,
    /// How many times `--reload` reloads [default: 100, 20 with --quick].
    #[arg(long)]
    reloads: Option<u32>,
    /// Cubes alive during the churn frames.
    #[arg(long, default_value_t = 20_000)]
    alive: u32,
    /// Cubes despawned and as many spawned per churn frame (0: a static frame).
    #[arg(long, default_value_t = 1_000)]
    churn: u32,
}

#[derive(clap::Args)]
pub(crate) struct TransparencyArgs {
    /// Fewer frames, 128², a field of 1 000 cubes (well under 30 s on lavapipe).
    #[arg(long)]
    quick: bool,
    /// Also write the results as CSV here.
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Where to write the plot of error against time (PNG).
    #[arg(long, default_value = "transparency.png")]
    plot: PathBuf,
    /// Graphics backend.
    #[arg(long, value_enum, default_value_t = Backend::Auto)]
    backend: Backend,
}

#[derive(clap::Args)]
pub(crate) struct AccuracyArgs {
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
pub(crate) struct ScaleArgs {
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
    /// Cluster back-face culling: `on` (the default), `off` (every triangle reaches
    /// the rasteriser), or `both` (each configuration twice, on then off).
    #[arg(long, value_enum, default_value_t = Culling::On)]
    cluster_culling: Culling,
    /// Occlusion culling: `on` (the default), `off`, or `both` (each configuration
    /// twice, on then off; with `--cluster-culling both`, all four pairs).
    #[arg(long, value_enum, default_value_t = Culling::On)]
    occlusion_culling: Culling,
    /// Both lights cast shadows (docs/SPEC.md §9's defaults: 1024-texel maps, 3 × 3
    /// PCF, 2 cascades), as the anchor's `--shadows 1`.
    #[arg(long)]
    shadows: bool,
}

/// Which runs of `bench scale` cull clusters.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum Culling {
    /// Culling on.
    On,
    /// Culling off.
    Off,
    /// Each configuration on, then off.
    Both,
}

impl Culling {
    /// The settings to run, in order.
    fn runs(self) -> &'static [bool] {
        match self {
            Culling::On => &[true],
            Culling::Off => &[false],
            Culling::Both => &[true, false],
        }
    }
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

/// Runs one `lucent bench` subcommand.
pub(crate) fn run(command: BenchCommand) -> Result<(), Failure> {
    match command {
        BenchCommand::Scale(args) => bench_scale(args),
        BenchCommand::Accuracy(args) => bench_accuracy(args),
        BenchCommand::Transparency(args) => bench_transparency(args),
        BenchCommand::Gameplay(args) => bench_gameplay(args),
        BenchCommand::Shadows(args) => super::bench_shadows::bench_shadows(args),
        BenchCommand::Text(args) => super::bench_text::bench_text(args),
    }
}

fn bench_gameplay(args: GameplayArgs) -> Result<(), Failure> {
    use lucent_cli::gameplay::{ChurnResult, RayCastResult, measure_churn, measure_ray_casts};
    let (rays, frames, warmup) = if args.quick {
        (2_000, 10, 3)
    } else {
        (20_000, 40, 10)
    };
    let rays = args.rays.unwrap_or(rays);
    if args.alive == 0 || args.churn > args.alive {
        return Err(Failure::input(
            "--alive must be at least 1 and at least --churn",
        ));
    }
    let choice = args.backend.gpu("bench gameplay")?;
    println!("lucent bench gameplay: ray casts ({rays} rays), then churn");
    if rays > 0 {
        let mut casts = Vec::new();
        let counts: &[u32] = if args.quick {
            &[1_000, 10_000]
        } else {
            &[1_000, 10_000, 100_000]
        };
        for &entities in counts {
            casts.push(measure_ray_casts(entities, rays).map_err(Failure::other)?);
        }
        println!("{}", RayCastResult::HEADER);
        for r in &casts {
            println!("{}", r.row());
        }
    }
    let gpu = GpuContext::new(choice)?;
    println!();
    println!(
        "churn on {}: {frames} frames after {warmup} of warm-up",
        gpu.adapter
    );
    let bar = progress_bar(2 * (warmup + frames) as u64, "frames")?;
    let mut renderer = Renderer::new(gpu);
    let mut rows = Vec::new();
    // The camera still (culling re-tests only what changed), then orbiting.
    for orbit in [false, true] {
        rows.push(measure_churn(
            &mut renderer,
            args.alive,
            args.churn,
            warmup,
            frames,
            orbit,
            || bar.inc(1),
        )?);
    }
    bar.finish_and_clear();
    println!("{}", ChurnResult::HEADER);
    for row in &rows {
        println!("{}", row.row());
    }
    if let Some(path) = &args.reload {
        let reloads = args.reloads.unwrap_or(if args.quick { 20 } else { 100 });
        if reloads == 0 {
            return Err(Failure::input("--reloads must be at least 1"));
        }
        let r = lucent_cli::gameplay::measure_reloads(&mut renderer, path, reloads)
            .map_err(Failure::input)?;
        println!();
        println!("{reloads} reloads of {}:", path.display());
        println!(
            "| after reload | resident MiB | GPU mesh + texture bytes | meshes, textures stored |"
        );
        println!("|---:|---:|---:|---|");
        for i in 0..r.after.len() {
            println!(
                "| {} | {:.1} | {} | {}, {} |",
                r.after[i], r.rss_mib[i], r.gpu_asset_bytes[i], r.stored[i].0, r.stored[i].1
            );
        }
    }
    Ok(())
}

fn bench_scale(args: ScaleArgs) -> Result<(), Failure> {
    use lucent_cli::scale::{ScaleResult, ScaleScene, TABLE_HEADER, measure};
    if args.frames == Some(0) {
        return Err(Failure::input("--frames must be at least 1"));
    }
    if args.frames_in_flight == 0 {
        return Err(Failure::input("--frames-in-flight must be at least 1"));
    }
    require_csv(&args.csv)?;
    let choice = args.backend.gpu("bench scale")?;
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
        "lucent bench scale on {adapter}: {frames} frames after {warmup} of warm-up, {} frame(s) in flight{}",
        args.frames_in_flight,
        if args.shadows { ", shadows on" } else { "" }
    );
    let per_config = (warmup + frames + (frames / 2).max(3)) as u64;
    let runs: Vec<(bool, bool)> = args
        .cluster_culling
        .runs()
        .iter()
        .flat_map(|&c| args.occlusion_culling.runs().iter().map(move |&o| (c, o)))
        .collect();
    let configs = counts.len() * sizes.len() * runs.len();
    let bar = progress_bar(per_config * configs as u64, "frames")?;
    let mut results: Vec<ScaleResult> = Vec::new();
    for &(width, height) in &sizes {
        for (&n, &(culling, occlusion)) in
            counts.iter().flat_map(|n| runs.iter().map(move |c| (n, c)))
        {
            let state = lucent_cli::scale::culling_name(culling, occlusion);
            bar.set_message(format!("N = {n}, {width}×{height}, culling: {state}"));
            let scene = ScaleScene::new(n, args.transparent_fraction).with_shadows(args.shadows);
            let mut renderer = Renderer::new(gpu.clone());
            renderer.set_frames_in_flight(args.frames_in_flight);
            renderer.set_options(lucent::render::RenderOptions {
                batching: !args.no_batching,
                opaque_front_to_back: !args.no_front_to_back,
                cull_backface_clusters: culling,
                cull_occluded: occlusion,
                strict: true,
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
    // One line per configuration of `name µs` pairs.
    let by = |title: &str, times: &dyn Fn(&ScaleResult) -> Vec<(&'static str, f64)>| {
        println!();
        println!("{title}");
        for r in &results {
            let parts: Vec<String> = times(r)
                .iter()
                .map(|(n, us)| format!("{n} {us:.0}"))
                .collect();
            println!(
                "  N = {} {}×{} ({}): {}",
                r.entities,
                r.width,
                r.height,
                lucent_cli::scale::culling_name(r.culling.0, r.culling.1),
                parts.join(", ")
            );
        }
    };
    by("Lucent CPU µs per frame by system (median):", &|r| {
        r.cpu_by_system.clone()
    });
    if results.iter().any(|r| r.last.gpu_us.is_some()) {
        by("GPU µs by pass (the last frame's timestamps):", &|r| {
            r.last
                .gpu_us
                .iter()
                .flat_map(|t| t.0.iter().copied())
                .collect()
        });
    }
    if let Some(path) = &args.csv {
        write_csv(
            path,
            ScaleResult::CSV_HEADER,
            results.iter().map(|r| r.csv()),
        )?;
    }
    Ok(())
}

fn bench_transparency(args: TransparencyArgs) -> Result<(), Failure> {
    use lucent_cli::transparency::{CSV_HEADER, MODES, TABLE_HEADER, TransparencyScene, measure};
    require_csv(&args.csv)?;
    lucent::require_png(&args.plot).map_err(Failure::input)?;
    let choice = args.backend.gpu("bench transparency")?;
    let (size, field, warmup, frames) = if args.quick {
        (128, 1_000, 1, 3)
    } else {
        (256, 10_000, 2, 9)
    };
    let gpu = GpuContext::new(choice)?;
    let adapter = gpu.adapter.to_string();
    let rule = lucent::reference::LodRule::for_adapter(&gpu.adapter.name);
    println!(
        "lucent bench transparency on {adapter}: {size}², median of {frames} frames after {warmup} of warm-up; error against the exact per-fragment composite"
    );
    let bar = progress_bar((TransparencyScene::ALL.len() * MODES.len()) as u64, "cells")?;
    let mut renderer = Renderer::new(gpu);
    let mut cells = Vec::new();
    for scene in TransparencyScene::ALL {
        // The exact answer does not depend on the mode.
        let world = scene.world(MODES[0], field).map_err(Failure::other)?;
        let exact = lucent::reference::render_exact(&world, size, size, rule)
            .map_err(Failure::other)?
            .rgba;
        for mode in MODES {
            bar.set_message(format!(
                "{} {}",
                scene.name(),
                lucent_cli::transparency::mode_name(mode)
            ));
            cells.push(measure(
                &mut renderer,
                scene,
                mode,
                field,
                size,
                (warmup, frames),
                &exact,
            )?);
            bar.inc(1);
        }
    }
    bar.finish_and_clear();
    println!("{TABLE_HEADER}");
    for cell in &cells {
        println!("{}", cell.row());
    }
    if let Some(path) = &args.csv {
        write_csv(path, CSV_HEADER, cells.iter().map(|c| c.csv()))?;
    }
    let title = format!("Transparency modes: error against time ({adapter}, {size}²)");
    lucent_cli::transparency::plot(&cells, &title, &args.plot).map_err(Failure::other)?;
    println!("plot: {}", args.plot.display());
    Ok(())
}

fn bench_accuracy(args: AccuracyArgs) -> Result<(), Failure> {
    use lucent_cli::accuracy::{
        CSV_HEADER, CellSpec, ExactScene, TABLE_HEADER, conclusions, measure_cell, plot,
    };
    require_csv(&args.csv)?;
    lucent::require_png(&args.plot).map_err(Failure::input)?;
    let choice = args.backend.gpu("bench accuracy")?;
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
    let bar = progress_bar(cells_total as u64, "cells")?;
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
        write_csv(path, CSV_HEADER, cells.iter().map(|c| c.csv()))?;
    }
    let largest = sizes.iter().copied().max().unwrap_or(256);
    let title = format!("Lucent: mean error against frame time at {largest}², {adapter}");
    plot(&cells, largest, &title, &args.plot).map_err(Failure::other)?;
    println!("wrote {}", args.plot.display());
    Ok(())
}
