//! Golden images: a PNG per check under a folder of the test's crate, written when
//! blessing, compared otherwise.

use crate::diff::{ImageDiff, compare, difference_image};
use image::RgbaImage;
use std::path::{Path, PathBuf};

/// Whether `LUCENT_BLESS` set to `value` asks to write golden images: `1` (or `true`)
/// does; unset, `0`, `false` or empty does not; anything else is a mistake worth a
/// panic rather than a silent comparison.
pub fn blessing_from(value: Option<&str>) -> bool {
    match value.map(str::trim) {
        None | Some("" | "0" | "false") => false,
        Some("1" | "true") => true,
        Some(other) => panic!("LUCENT_BLESS=`{other}`: use 1 to write golden images, or unset it"),
    }
}

/// When an image matches its golden one: both limits must hold.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GoldenThresholds {
    /// Least share of pixels whose every channel is within 2/255 (default 0.999, SPEC
    /// §5's share).
    pub min_within_2: f64,
    /// Largest mean of NVIDIA's FLIP error map (0 identical, 1 opposite; default 0.01:
    /// a few pixels changed, nothing a viewer notices at a glance).
    pub max_flip_mean: f32,
}

impl Default for GoldenThresholds {
    fn default() -> Self {
        Self {
            min_within_2: 0.999,
            max_flip_mean: 0.01,
        }
    }
}

/// A folder of golden PNGs.
#[derive(Clone, Debug)]
pub struct Golden {
    dir: PathBuf,
    bless: bool,
    thresholds: GoldenThresholds,
}

impl Golden {
    /// `<crate>/tests/golden/` of the crate at `manifest_dir` (pass
    /// `env!("CARGO_MANIFEST_DIR")`, as [`crate::assert_matches_golden!`] does), blessing
    /// when the environment has `LUCENT_BLESS=1`.
    pub fn of_crate(manifest_dir: &str) -> Self {
        let bless = blessing_from(std::env::var("LUCENT_BLESS").ok().as_deref());
        Self::in_dir(Path::new(manifest_dir).join("tests/golden")).blessing(bless)
    }

    /// Golden PNGs in `dir`, compared (not blessing), with the default thresholds.
    pub fn in_dir(dir: impl Into<PathBuf>) -> Self {
        Self {
            dir: dir.into(),
            bless: false,
            thresholds: GoldenThresholds::default(),
        }
    }

    /// Whether a check writes its image as the golden one instead of comparing.
    pub fn blessing(self, bless: bool) -> Self {
        Self { bless, ..self }
    }

    /// These limits instead of the defaults.
    pub fn with_thresholds(self, thresholds: GoldenThresholds) -> Self {
        Self { thresholds, ..self }
    }

    /// Where the golden image `name` lives.
    pub fn path(&self, name: &str) -> PathBuf {
        self.dir.join(format!("{name}.png"))
    }

    /// Checks `image` against the golden image `name` (or writes it when blessing);
    /// on failure returns the message [`Golden::assert_matches`] panics with, after
    /// writing the actual, expected and difference images under
    /// `target/test-output/golden-<name>/`.
    pub fn check(&self, image: &RgbaImage, name: &str) -> Result<Option<ImageDiff>, String> {
        let path = self.path(name);
        if self.bless {
            std::fs::create_dir_all(&self.dir)
                .map_err(|e| format!("{}: {e}", self.dir.display()))?;
            lucent::write_png(image, &path).map_err(|e| e.to_string())?;
            eprintln!("blessed {}", path.display());
            return Ok(None);
        }
        if !path.exists() {
            return Err(format!(
                "no golden image {}: run the test with LUCENT_BLESS=1 to write it from this \
                 run's image, look at it, and commit it",
                path.display()
            ));
        }
        let expected = image::open(&path)
            .map_err(|e| format!("{}: {e}", path.display()))?
            .to_rgba8();
        let verdict: Result<(), String> = match compare(&expected, image) {
            Err(e) => Err(e.to_string()),
            Ok(diff) => {
                let t = self.thresholds;
                if diff.within_2 >= t.min_within_2 && diff.flip_mean <= t.max_flip_mean {
                    return Ok(Some(diff));
                }
                Err(format!(
                    "{diff}; needs ≥ {:.2}% within 2/255 and FLIP mean ≤ {}",
                    t.min_within_2 * 100.0,
                    t.max_flip_mean
                ))
            }
        };
        let why = verdict.err().unwrap_or_default();
        let written = write_failure(&format!("golden-{name}"), &expected, image)?;
        Err(format!(
            "{name} differs from {}: {why}\nwrote {written}\n(LUCENT_BLESS=1 writes this run's image as the golden one)",
            path.display()
        ))
    }

    /// [`Golden::check`], panicking with its message on failure.
    pub fn assert_matches(&self, image: &RgbaImage, name: &str) {
        if let Err(message) = self.check(image, name) {
            panic!("{message}");
        }
    }
}

/// Writes `actual.png`, `expected.png` and (for equal sizes) `difference.png` under
/// `target/test-output/<label>/`; returns their paths, one per line.
pub(crate) fn write_failure(
    label: &str,
    expected: &RgbaImage,
    actual: &RgbaImage,
) -> Result<String, String> {
    let dir = crate::backend::try_output_dir(label)?;
    let mut images = vec![
        ("actual.png", actual.clone()),
        ("expected.png", expected.clone()),
    ];
    if expected.dimensions() == actual.dimensions() {
        images.push(("difference.png", difference_image(expected, actual, 8)));
    } else {
        // No difference of images of two sizes: none left from an earlier run either.
        let _ = std::fs::remove_file(dir.join("difference.png"));
    }
    let mut paths = Vec::new();
    for (file, image) in images {
        let path = dir.join(file);
        lucent::write_png(&image, &path).map_err(|e| e.to_string())?;
        paths.push(path.display().to_string());
    }
    Ok(paths.join("\n      "))
}
