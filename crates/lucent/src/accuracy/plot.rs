//! The plot of `lucent bench accuracy`: error against frame time, drawn with plotters.

use super::{AccuracyCell, ExactScene};
use crate::scene::Shading;

/// Draws error against frame time (log–log), one panel per scene at image size
/// `size`: every cell as a dot, and per shading model the line of its Pareto front (the
/// cells that no faster cell of the same model beats on mean error),
/// and writes it as a PNG to `path` (whole or not at all). Text needs a TrueType font:
/// DejaVu Sans (Debian's `fonts-dejavu-core`) or the file named by `LUCENT_PLOT_FONT`.
pub fn plot(
    cells: &[AccuracyCell],
    size: u32,
    title: &str,
    path: &std::path::Path,
) -> Result<(), String> {
    use plotters::prelude::*;
    register_font()?;
    let temp = path.with_extension("tmp.png");
    let result = (|| -> Result<(), Box<dyn std::error::Error>> {
        let root = BitMapBackend::new(&temp, (1500, 560)).into_drawing_area();
        root.fill(&WHITE)?;
        let root = root.titled(title, ("sans-serif", 22))?;
        let panels = root.split_evenly((1, ExactScene::ALL.len()));
        for (panel, scene) in panels.iter().zip(ExactScene::ALL) {
            let mine: Vec<&AccuracyCell> = cells
                .iter()
                .filter(|c| c.scene == scene && c.size == size)
                .collect();
            if mine.is_empty() {
                continue;
            }
            let positive = |v: f64| v.max(1e-3);
            let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, 0.0f64, f64::MAX, 0.0f64);
            for c in &mine {
                x0 = x0.min(positive(c.frame_ms));
                x1 = x1.max(positive(c.frame_ms));
                y0 = y0.min(positive(c.error.mean));
                y1 = y1.max(positive(c.error.mean));
            }
            let mut chart = ChartBuilder::on(panel)
                .caption(scene.name(), ("sans-serif", 18))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(56)
                .build_cartesian_2d(
                    (x0 * 0.8..x1 * 1.25).log_scale(),
                    (y0 * 0.7..y1 * 1.4).log_scale(),
                )?;
            chart
                .configure_mesh()
                .x_desc(if mine[0].gpu_timed {
                    "GPU ms per frame"
                } else {
                    "ms per frame (wall)"
                })
                .y_desc("mean error, 1/255")
                .x_labels(6)
                .y_labels(6)
                .x_label_formatter(&|x| format!("{x:.3}"))
                .y_label_formatter(&|y| format!("{y:.3}"))
                .label_style(("sans-serif", 13))
                .draw()?;
            for (shading, color) in [
                (Shading::Flat, RED),
                (Shading::Gouraud, BLUE),
                (Shading::Phong, RGBColor(0, 150, 0)),
            ] {
                let mut points: Vec<(f64, f64)> = mine
                    .iter()
                    .filter(|c| c.shading == shading && c.error.mean.is_finite())
                    .map(|c| (positive(c.frame_ms), positive(c.error.mean)))
                    .collect();
                points.sort_by(|a, b| a.0.total_cmp(&b.0));
                // The Pareto front: the cells no faster cell of this model beats on error.
                let mut front = Vec::new();
                for &p in &points {
                    if front.last().is_none_or(|&(_, e): &(f64, f64)| p.1 < e) {
                        front.push(p);
                    }
                }
                chart
                    .draw_series(LineSeries::new(front, color.stroke_width(2)))?
                    .label(shading.name())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                    });
                chart.draw_series(points.iter().map(|&p| Circle::new(p, 4, color.filled())))?;
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .label_font(("sans-serif", 14))
                .draw()?;
        }
        root.present()?;
        Ok(())
    })();
    match result {
        Ok(()) => std::fs::rename(&temp, path).map_err(|e| format!("{}: {e}", path.display())),
        Err(e) => {
            let _ = std::fs::remove_file(&temp);
            Err(format!("{}: cannot draw the plot: {e}", path.display()))
        }
    }
}

/// Makes a TrueType font available to plotters as "sans-serif" (once per process).
pub(crate) fn register_font() -> Result<(), String> {
    static REGISTERED: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            let candidates: Vec<std::path::PathBuf> = std::env::var_os("LUCENT_PLOT_FONT")
                .map(std::path::PathBuf::from)
                .into_iter()
                .chain(
                    [
                        "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
                        "/usr/share/fonts/TTF/DejaVuSans.ttf",
                        "/usr/share/fonts/dejavu/DejaVuSans.ttf",
                    ]
                    .map(std::path::PathBuf::from),
                )
                .collect();
            let bytes = candidates
                .iter()
                .find_map(|p| std::fs::read(p).ok())
                .ok_or_else(|| {
                    "no TrueType font for the plot's text: install DejaVu Sans (Debian: fonts-dejavu-core) or set LUCENT_PLOT_FONT to a .ttf file".to_owned()
                })?;
            let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
            plotters::style::register_font("sans-serif", plotters::style::FontStyle::Normal, bytes)
                .map_err(|_| "the plot font is not a valid TrueType font".to_owned())
        })
        .clone()
}
