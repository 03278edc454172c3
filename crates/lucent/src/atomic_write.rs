//! Writing images and reports whole or not at all.

use image::RgbaImage;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// An output file could not be written; the destination is left as it was.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum OutputError {
    /// Image outputs must end in `.png`.
    #[error("{path}: output files are PNG; give the path a `.png` extension")]
    NotPng {
        /// The path given.
        path: PathBuf,
    },
    /// Creating, writing, syncing or renaming the file failed.
    #[error("{path}: cannot write the image: {source}")]
    Io {
        /// The destination.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// PNG encoding failed.
    #[error("{path}: cannot encode the image: {source}")]
    Encode {
        /// The destination.
        path: PathBuf,
        /// The encoder's error.
        source: image::ImageError,
    },
}

/// Fails unless `path` ends in `.png` (any case): what [`write_png`] accepts, checkable
/// before spending time on a render.
pub fn require_png(path: &Path) -> Result<(), OutputError> {
    let is_png = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if is_png {
        Ok(())
    } else {
        Err(OutputError::NotPng {
            path: path.to_owned(),
        })
    }
}

/// Writes `image` as PNG to `path` through a temporary file in the same folder and a
/// rename, so `path` ends up holding either the whole new image or what it held before.
pub fn write_png(image: &RgbaImage, path: &Path) -> Result<(), OutputError> {
    require_png(path)?;
    write_atomically(path, |writer| {
        image
            .write_to(writer, image::ImageFormat::Png)
            .map_err(|source| OutputError::Encode {
                path: path.to_owned(),
                source,
            })
    })
}

/// Writes `text` to `path` whole or not at all (as [`write_png`] does).
pub fn write_text(text: &str, path: &Path) -> Result<(), OutputError> {
    write_atomically(path, |writer| {
        use std::io::Write;
        writer
            .write_all(text.as_bytes())
            .map_err(|source| OutputError::Io {
                path: path.to_owned(),
                source,
            })
    })
}

/// Runs `write` on a temporary file beside `path`, then renames it over `path`; on any
/// failure the temporary file is removed and `path` is untouched.
fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> Result<(), OutputError>,
) -> Result<(), OutputError> {
    let io = |source| OutputError::Io {
        path: path.to_owned(),
        source,
    };
    let file_name = path.file_name().ok_or_else(|| {
        io(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "the path names no file",
        ))
    })?;
    let mut temp_name = std::ffi::OsString::from(".");
    temp_name.push(file_name);
    // Unique per process and per call: threads of one test binary may write the same
    // file at once.
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let call = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    temp_name.push(format!(".{}-{call}.tmp", std::process::id()));
    let temp = path.with_file_name(temp_name);

    let result = (|| {
        let file = std::fs::File::create(&temp).map_err(io)?;
        let mut writer = std::io::BufWriter::new(file);
        write(&mut writer)?;
        let file = writer.into_inner().map_err(|e| io(e.into_error()))?;
        file.sync_all().map_err(io)?;
        std::fs::rename(&temp, path).map_err(io)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&temp);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_whole_png_and_rejects_other_extensions() {
        let dir = std::env::temp_dir().join(format!("lucent-output-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let image = RgbaImage::from_pixel(3, 2, image::Rgba([1, 2, 3, 255]));
        let path = dir.join("a.png");
        write_png(&image, &path).unwrap();
        assert_eq!(image::open(&path).unwrap().to_rgba8(), image);
        let jpg = dir.join("a.jpg");
        assert!(matches!(
            write_png(&image, &jpg),
            Err(OutputError::NotPng { .. })
        ));
        assert!(!jpg.exists());
        // Nothing but the finished file is left behind.
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("a.png")]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn unwritable_folder_is_an_error() {
        let image = RgbaImage::new(1, 1);
        let path = Path::new("/nonexistent-lucent-folder/out.png");
        assert!(matches!(
            write_png(&image, path),
            Err(OutputError::Io { .. })
        ));
    }
}
