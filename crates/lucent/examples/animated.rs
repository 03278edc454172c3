//! Plays a glTF model's first animation, headless: renders `--frames` frames at `--fps`,
//! advancing every `AnimationPlayer`, writes the last frame, and prints the CPU time the
//! frame spent animating (`animate`, `propagate_transforms`, `update_skins`,
//! `update_world_bounds`, `sync_instances`, `upload_instances`).
//!
//! ```sh
//! cargo run --release --example animated -- tests/data/gltf-samples/BoxAnimated.gltf \
//!     --frames 120 --out animated.png [--copies 1000]
//! ```
//!
//! `--copies N` places N copies of the model side by side, each with its own player (a
//! cost measurement; the camera frames the first copy). Skinned and morphed models play
//! too: `tests/data/gltf-deform/Tentacle.gltf --copies 1000` is a thousand 20-joint
//! characters sharing one mesh.

use bevy_ecs::world::World;
use clap::Parser;
use lucent::gltf::{ImportOptions, Model};
use lucent::gltf_world::{Pose, model_world};
use lucent::render::{BackendChoice, GpuContext, Renderer};
use lucent::scene::{AnimationPlayer, Camera, Transform};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(about = "Play a glTF model's first animation headlessly")]
struct Args {
    /// The model (.gltf or .glb).
    model: PathBuf,
    /// Frames to render.
    #[arg(long, default_value_t = 60)]
    frames: u32,
    /// Frames per second of animation time.
    #[arg(long, default_value_t = 30.0)]
    fps: f32,
    /// Copies of the model, each with its own player.
    #[arg(long, default_value_t = 1)]
    copies: u32,
    /// Where the last frame is written (PNG).
    #[arg(long, default_value = "animated.png")]
    out: PathBuf,
    /// Image width in pixels.
    #[arg(long, default_value_t = 320)]
    width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 240)]
    height: u32,
}

fn run(args: Args) -> Result<(), String> {
    if !(args.fps.is_finite() && args.fps > 0.0) || args.frames == 0 || args.copies == 0 {
        return Err("--fps must be positive, --frames and --copies at least 1".into());
    }
    lucent::require_png(&args.out).map_err(|e| e.to_string())?;
    let mut world = World::new();
    let report = model_world(
        &args.model,
        &ImportOptions::default(),
        &Pose::default(),
        &mut world,
    )
    .map_err(|e| e.to_string())?;
    for warning in &report.warnings {
        eprintln!("warning: {warning}");
    }
    if args.copies > 1 {
        let model =
            Model::load(&args.model, &ImportOptions::default()).map_err(|e| e.to_string())?;
        let size = model
            .summary()
            .bounds
            .map_or(1.0, |b| (b.max[0] - b.min[0]).max(b.max[2] - b.min[2]))
            * 1.5;
        let side = (args.copies as f32).sqrt().ceil() as u32;
        for i in 1..args.copies {
            let at = glam::Vec3::new((i % side) as f32 * size, 0.0, -((i / side) as f32) * size);
            let parent = world.spawn(Transform::from_translation(at)).id();
            let spawned = model.spawn(&mut world, Some(parent));
            // One camera only: the first copy's (or the framing one).
            for entity in spawned.entities {
                world.entity_mut(entity).remove::<Camera>();
            }
        }
    }
    let players = world.query::<&AnimationPlayer>().iter(&world).count();
    if players == 0 {
        return Err(format!(
            "{}: the model has no animation",
            args.model.display()
        ));
    }
    let gpu = GpuContext::new(BackendChoice::Auto).map_err(|e| e.to_string())?;
    let adapter = gpu.adapter.to_string();
    let mut renderer = Renderer::new(gpu);
    let dt = 1.0 / args.fps;
    const SYSTEMS: [&str; 6] = [
        "animate",
        "propagate_transforms",
        "update_skins",
        "update_world_bounds",
        "sync_instances",
        "upload_instances",
    ];
    let mut samples: Vec<[f64; 6]> = Vec::new();
    let mut frame_totals: Vec<f64> = Vec::new();
    for frame in 0..args.frames {
        if frame > 0 {
            for mut player in world.query::<&mut AnimationPlayer>().iter_mut(&mut world) {
                // Only playing players: touching a paused one marks it changed.
                if player.playing {
                    player.advance(dt);
                }
            }
        }
        renderer
            .render_frame(&mut world, args.width, args.height)
            .map_err(|e| e.to_string())?;
        let cpu = &Renderer::stats(&world).cpu_us;
        // The first frame uploads everything; measure the steady state.
        if frame > 0 {
            samples.push(SYSTEMS.map(|name| cpu.get(name).unwrap_or(0.0)));
            frame_totals.push(cpu.total() - cpu.get("submit").unwrap_or(0.0));
        }
    }
    let image = renderer.read_image(&mut world).map_err(|e| e.to_string())?;
    lucent::write_png(&image, &args.out).map_err(|e| e.to_string())?;
    println!(
        "{} frames of {} on {adapter}: {players} players; wrote {}",
        args.frames,
        args.model.display(),
        args.out.display()
    );
    if !samples.is_empty() {
        let median = |k: usize| {
            let mut v: Vec<f64> = samples.iter().map(|s| s[k]).collect();
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        println!("median CPU µs per frame (frames 2..{}):", args.frames);
        for (k, name) in SYSTEMS.iter().enumerate() {
            println!("  {name:<22}{:10.1}", median(k));
        }
        let total: f64 = (0..SYSTEMS.len()).map(median).sum();
        println!("  {:<22}{total:10.1}", "sum of medians");
        frame_totals.sort_by(f64::total_cmp);
        let whole = frame_totals[frame_totals.len() / 2];
        println!("  {:<22}{whole:10.1}", "whole frame (no submit)");
    }
    Ok(())
}

fn main() -> ExitCode {
    match run(Args::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("animated: error: {e}");
            ExitCode::from(2)
        }
    }
}
