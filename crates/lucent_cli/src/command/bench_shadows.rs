//! `lucent bench shadows`: every scene of `lucent_cli::shadows` under every map setting,
//! against the exact answer, as a table, a CSV and a plot of error against time.

use super::bench_io::{progress_bar, require_csv, write_csv};

use crate::failure::{Backend, Failure};
use lucent::render::{GpuContext, RenderOptions, Renderer};
use lucent::scene::{ShadowFilter, ShadowSettings};
use std::path::PathBuf;

#[derive(clap::Args)]
pub(crate) struct ShadowsArgs {
    /// Four scenes, 256 and 1024 texels, 3 × 3 PCF, the default cascades (about 30 s
    /// on a software GPU).
    #[arg(long)]
    quick: bool,
    /// Also write the results as CSV here.
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Where to write the plot of error against frame time (PNG).
    #[arg(long, default_value = "shadows.png")]
    plot: PathBuf,
    /// Graphics backend.
    #[arg(long, value_enum, default_value_t = Backend::Auto)]
    backend: Backend,
}

pub(crate) fn bench_shadows(args: ShadowsArgs) -> Result<(), Failure> {
    use lucent_cli::shadows::{CSV_HEADER, ShadowScene, TABLE_HEADER, measure, plot};
    require_csv(&args.csv)?;
    lucent::require_png(&args.plot).map_err(Failure::input)?;
    let choice = args.backend.gpu("bench shadows")?;
    let (resolutions, filters, cascades, timing): (&[u32], &[ShadowFilter], &[u32], (u32, u32)) =
        if args.quick {
            (&[256, 1024], &[ShadowFilter::Pcf(3)], &[2], (1, 3))
        } else {
            (
                &[256, 1024, 4096],
                &[
                    ShadowFilter::Hard,
                    ShadowFilter::Pcf(3),
                    ShadowFilter::Pcf(5),
                ],
                &[1, 2, 4],
                (2, 7),
            )
        };
    let gpu = GpuContext::new(choice)?;
    let adapter = gpu.adapter.to_string();
    let scenes = ShadowScene::all(args.quick);
    let mut jobs = Vec::new();
    for &scene in scenes {
        for &resolution in resolutions {
            for &filter in filters {
                let cascade_set: &[u32] = if scene.directional() { cascades } else { &[1] };
                for &c in cascade_set {
                    jobs.push((
                        scene,
                        ShadowSettings {
                            resolution,
                            filter,
                            cascades: c,
                            ..ShadowSettings::default()
                        },
                    ));
                }
            }
        }
    }
    println!(
        "lucent bench shadows on {adapter}: {} cells at {}×{}, median of {} frames after {} of warm-up",
        jobs.len(),
        lucent_cli::shadows::SIZE.0,
        lucent_cli::shadows::SIZE.1,
        timing.1,
        timing.0
    );
    let bar = progress_bar(jobs.len() as u64, "cells")?;
    let mut renderer = Renderer::new(gpu);
    renderer.set_options(RenderOptions {
        strict: true,
        ..RenderOptions::default()
    });
    let mut cells = Vec::new();
    for (scene, settings) in jobs {
        bar.set_message(format!("{} {}", scene.name(), settings.resolution));
        cells.push(measure(&mut renderer, scene, settings, timing)?);
        bar.inc(1);
    }
    bar.finish_and_clear();
    println!("{TABLE_HEADER}");
    for c in &cells {
        println!("{}", c.row());
    }
    if let Some(path) = &args.csv {
        write_csv(path, CSV_HEADER, cells.iter().map(|c| c.csv()))?;
    }
    plot(&cells, &args.plot).map_err(Failure::other)?;
    println!("wrote {}", args.plot.display());
    Ok(())
}
