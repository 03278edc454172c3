//! `lucent diff EXPECTED ACTUAL`: image comparison with thresholds.

use crate::failure::Failure;
use std::path::PathBuf;

#[derive(clap::Args)]
pub(crate) struct DiffArgs {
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

fn read_image(path: &std::path::Path) -> Result<image::RgbaImage, Failure> {
    image::open(path)
        .map(|i| i.to_rgba8())
        .map_err(|e| Failure::input(format!("{}: cannot read the image: {e}", path.display())))
}

pub(crate) fn run(args: DiffArgs) -> Result<(), Failure> {
    if !(0.0..=100.0).contains(&args.min_within) {
        return Err(Failure::input(format!(
            "--min-within {} is not a percentage in [0, 100]",
            args.min_within
        )));
    }
    let expected = read_image(&args.expected)?;
    let actual = read_image(&args.actual)?;
    let metrics = lucent_cli::diff::compare(&expected, &actual).map_err(Failure::input)?;
    println!("{metrics}");
    if let Some(path) = &args.difference {
        let highlight = args.max_channel_diff.unwrap_or(8);
        let image = lucent_cli::diff::difference_image(&expected, &actual, highlight);
        lucent::write_png(&image, path).map_err(Failure::input)?;
        println!("difference image: {}", path.display());
    }
    let thresholds = lucent_cli::diff::Thresholds {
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
