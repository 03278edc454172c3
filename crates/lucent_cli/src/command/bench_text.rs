//! `lucent bench text`: many screen-space labels, changing every frame or not — the
//! CPU the layer costs per frame (layout, glyphs, vertices), its GPU pass and its
//! uploads (SPEC §10).

use super::bench_io::progress_bar;
use crate::failure::{Backend, Failure};
use lucent::render::{GpuContext, Renderer};
use lucent::scene::glam::{Vec2, Vec4};
use lucent::scene::{Anchor, Camera, ScreenPosition, Text};
use std::time::Instant;

#[derive(clap::Args)]
pub(crate) struct TextArgs {
    /// 100 labels and fewer frames (a few seconds).
    #[arg(long)]
    quick: bool,
    /// Graphics backend.
    #[arg(long, value_enum, default_value_t = Backend::Auto)]
    backend: Backend,
    /// Labels on screen [default: 1 000, 100 with --quick].
    #[arg(long)]
    labels: Option<u32>,
}

/// Median of `values` (0 for none).
fn median(mut values: Vec<f64>) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

pub(crate) fn bench_text(args: TextArgs) -> Result<(), Failure> {
    let labels = args.labels.unwrap_or(if args.quick { 100 } else { 1_000 });
    if labels == 0 {
        return Err(Failure::input("--labels must be at least 1"));
    }
    let (warmup, frames) = if args.quick { (2, 8) } else { (5, 30) };
    let (width, height) = (1280u32, 720u32);
    let gpu = GpuContext::new(args.backend.gpu("bench text")?)?;
    println!(
        "lucent bench text on {}: {labels} labels at {width}×{height}, median of {frames} frames after {warmup} of warm-up",
        gpu.adapter
    );
    println!(
        "| labels | changing | wall ms/frame | prepare_ui CPU µs | ui pass GPU µs | bytes uploaded/frame | glyphs uploaded/frame | quads |"
    );
    println!("|---:|---|---:|---:|---:|---:|---:|---:|");
    let bar = progress_bar(2 * (warmup + frames) as u64, "frames")?;
    let mut rows = Vec::new();
    for changing in [true, false] {
        let mut world = bevy_ecs::world::World::new();
        world.spawn(Camera::default());
        // A grid of labels, 40 per row.
        let label =
            |k: u32, frame: u32| format!("unit {k:04}: {:05}", (frame * 7919 + k * 31) % 100_000);
        let entities: Vec<_> = (0..labels)
            .map(|k| {
                let at = Vec2::new(
                    4.0 + 128.0 * (k % 10) as f32,
                    4.0 + 14.0 * (k / 10 % 50) as f32,
                );
                world
                    .spawn((
                        Text::new(label(k, 0))
                            .with_size(11.0)
                            .with_color(Vec4::new(0.8, 1.0, 0.8, 1.0)),
                        ScreenPosition::new(Anchor::TopLeft, at),
                    ))
                    .id()
            })
            .collect();
        let mut renderer = Renderer::new(gpu.clone());
        let (mut wall, mut cpu, mut gpu_us, mut bytes, mut glyphs, mut quads) = (
            Vec::new(),
            Vec::new(),
            Vec::new(),
            Vec::new(),
            Vec::new(),
            0,
        );
        for frame in 0..warmup + frames {
            if changing {
                for (k, &e) in entities.iter().enumerate() {
                    if let Some(mut text) = world.get_mut::<Text>(e) {
                        text.text = label(k as u32, frame + 1);
                    }
                }
            }
            let start = Instant::now();
            renderer.render(&mut world, width, height)?;
            let elapsed = start.elapsed().as_secs_f64() * 1e3;
            bar.inc(1);
            if frame < warmup {
                continue;
            }
            let stats = Renderer::stats(&world);
            wall.push(elapsed);
            cpu.push(stats.cpu_us.get("prepare_ui").unwrap_or(0.0));
            if let Some(us) = stats.gpu_us.as_ref().and_then(|g| g.get("ui")) {
                gpu_us.push(us);
            }
            bytes.push(stats.bytes_uploaded as f64);
            glyphs.push(stats.ui_glyphs_uploaded as f64);
            quads = quads.max(stats.ui_quads);
        }
        rows.push(format!(
            "| {labels} | {} | {:.2} | {:.0} | {} | {:.0} | {:.0} | {quads} |",
            if changing { "every frame" } else { "never" },
            median(wall),
            median(cpu),
            if gpu_us.is_empty() {
                "–".to_owned()
            } else {
                format!("{:.0}", median(gpu_us))
            },
            median(bytes),
            median(glyphs),
        ));
    }
    bar.finish_and_clear();
    for row in rows {
        println!("{row}");
    }
    Ok(())
}
