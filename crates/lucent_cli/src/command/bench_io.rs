//! What the `lucent bench` subcommands share: a progress bar, and CSV files written
//! whole or not at all.

use crate::failure::Failure;
use std::path::PathBuf;

/// A progress bar over `len` `unit`s.
pub(crate) fn progress_bar(len: u64, unit: &str) -> Result<indicatif::ProgressBar, Failure> {
    let bar = indicatif::ProgressBar::new(len);
    let template = format!("{{bar:40}} {{pos}}/{{len}} {unit} {{msg}} [{{elapsed}}]");
    bar.set_style(
        indicatif::ProgressStyle::with_template(&template)
            .map_err(|e| Failure::other(e.to_string()))?,
    );
    Ok(bar)
}

pub(crate) fn require_csv(path: &Option<PathBuf>) -> Result<(), Failure> {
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

/// Writes `header` and one line per row to `path` (whole or not at all).
pub(crate) fn write_csv(
    path: &std::path::Path,
    header: &str,
    rows: impl Iterator<Item = String>,
) -> Result<(), Failure> {
    let mut text = String::from(header);
    text.push('\n');
    for row in rows {
        text.push_str(&row);
        text.push('\n');
    }
    lucent::write_text(&text, path).map_err(Failure::input)?;
    println!("wrote {}", path.display());
    Ok(())
}
