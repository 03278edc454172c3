//! The plot of `lucent bench accuracy`: error against frame time, drawn with plotters.

use super::{AccuracyCell, ExactScene};
use lucent::scene::Shading;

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
    panels_png(
        path,
        (1500, 560),
        title,
        ExactScene::ALL.len(),
        |k, panel| {
            let scene = ExactScene::ALL[k];
            let mine: Vec<&AccuracyCell> = cells
                .iter()
                .filter(|c| c.scene == scene && c.size == size)
                .collect();
            if mine.is_empty() {
                return Ok(());
            }
            let positive = |v: f64| v.max(1e-3);
            let mut chart = time_error_chart(
                panel,
                scene.name(),
                mine.iter()
                    .map(|c| (positive(c.frame_ms), positive(c.error.mean))),
                [0.8, 1.25, 0.7, 1.4],
                mine[0].gpu_timed,
                "mean error, 1/255",
            )?;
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
            Ok(())
        },
    )
}

/// A log–log chart of error against frame time.
pub(crate) type TimeErrorChart<'a, 'b> = plotters::chart::ChartContext<
    'a,
    plotters::backend::BitMapBackend<'b>,
    plotters::coord::cartesian::Cartesian2d<
        plotters::coord::combinators::LogCoord<f64>,
        plotters::coord::combinators::LogCoord<f64>,
    >,
>;

/// Draws a PNG of `size` pixels titled `title` split into `panels` side by side,
/// `draw(panel index, panel)` filling each, and writes it to `path` whole or not at all
/// (a temporary file renamed). Registers the font first.
pub(crate) fn panels_png(
    path: &std::path::Path,
    size: (u32, u32),
    title: &str,
    panels: usize,
    mut draw: impl FnMut(
        usize,
        &plotters::drawing::DrawingArea<
            plotters::backend::BitMapBackend<'_>,
            plotters::coord::Shift,
        >,
    ) -> Result<(), Box<dyn std::error::Error>>,
) -> Result<(), String> {
    use plotters::prelude::*;
    register_font()?;
    let temp = path.with_extension("tmp.png");
    let result = (|| -> Result<(), Box<dyn std::error::Error>> {
        let root = BitMapBackend::new(&temp, size).into_drawing_area();
        root.fill(&WHITE)?;
        let root = root.titled(title, ("sans-serif", 22))?;
        for (k, panel) in root.split_evenly((1, panels)).iter().enumerate() {
            draw(k, panel)?;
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

/// A log–log chart on `panel` spanning `points` (grown by `margins`: x below, x above,
/// y below, y above, as factors), captioned and labelled: frame time (GPU or wall, per
/// `gpu_timed`) against `y_desc`.
pub(crate) fn time_error_chart<'a, 'b>(
    panel: &'a plotters::drawing::DrawingArea<
        plotters::backend::BitMapBackend<'b>,
        plotters::coord::Shift,
    >,
    caption: &str,
    points: impl Iterator<Item = (f64, f64)>,
    margins: [f64; 4],
    gpu_timed: bool,
    y_desc: &str,
) -> Result<TimeErrorChart<'a, 'b>, Box<dyn std::error::Error>> {
    use plotters::prelude::*;
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, 0.0f64, f64::MAX, 0.0f64);
    for (x, y) in points {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    let mut chart = ChartBuilder::on(panel)
        .caption(caption, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(56)
        .build_cartesian_2d(
            (x0 * margins[0]..x1 * margins[1]).log_scale(),
            (y0 * margins[2]..y1 * margins[3]).log_scale(),
        )?;
    chart
        .configure_mesh()
        .x_desc(if gpu_timed {
            "GPU ms per frame"
        } else {
            "ms per frame (wall)"
        })
        .y_desc(y_desc)
        .x_labels(6)
        .y_labels(6)
        .x_label_formatter(&|x| format!("{x:.3}"))
        .y_label_formatter(&|y| format!("{y:.3}"))
        .label_style(("sans-serif", 13))
        .draw()?;
    Ok(chart)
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
