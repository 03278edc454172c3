//! The `lucent` command line: render scenes and glTF models to PNG, inspect models,
//! view them in a window, list adapters, compare images, run benchmarks.
//!
//! Exit status: 0 on success, 2 on bad input (unreadable or invalid scene, bad flag
//! value, bad size or output path), 1 on any other failure (no GPU, a wgpu error).
//! Each subcommand lives in `command/`; what they share in `failure.rs`.

mod command;
mod failure;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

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
    Render(command::render::RenderArgs),
    /// Print what a glTF model holds: entities, meshes, triangles, materials, textures,
    /// lights, cameras and its rest-pose bounds.
    Inspect(command::inspect::InspectArgs),
    /// Open a scene file or glTF model in a window: orbit camera (drag, arrows,
    /// wheel), 1/2/3 flat/Gouraud/Phong (0: the file's), T the next transparency mode;
    /// the file is reloaded when it changes (a broken file keeps the last good scene).
    View(command::view::ViewArgs),
    /// List the graphics adapters wgpu finds.
    Info,
    /// Compare two images: share of pixels within 1/255 and 2/255, max difference,
    /// PSNR, FLIP mean. Exits 1 when a threshold is broken.
    Diff(command::diff::DiffArgs),
    /// Benchmarks (a table on stdout).
    #[command(subcommand)]
    Bench(command::bench::BenchCommand),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        None => command::render::run(command::render::RenderArgs::showcase()),
        Some(Command::Render(args)) => command::render::run(args),
        Some(Command::Inspect(args)) => command::inspect::run(args),
        Some(Command::View(args)) => command::view::run(args),
        Some(Command::Info) => command::info::run(),
        Some(Command::Diff(args)) => command::diff::run(args),
        Some(Command::Bench(command)) => command::bench::run(command),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(failure) => {
            eprintln!("lucent: error: {}", failure.message);
            ExitCode::from(failure.code)
        }
    }
}
