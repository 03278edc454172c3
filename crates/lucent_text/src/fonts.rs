//! The font files a world's texts may use.

use bevy_ecs::resource::Resource;
use lucent_scene::FontHandle;
use std::sync::Arc;

/// Fira Mono Medium (Mozilla / Telefonica), built into the crate: handle 0.
const DEFAULT_FONT: &[u8] = include_bytes!("../fonts/FiraMono-Medium.ttf");

/// The built-in font's bytes, shared by every `Fonts` (one allocation, one identity).
static DEFAULT_BYTES: std::sync::LazyLock<Arc<Vec<u8>>> =
    std::sync::LazyLock::new(|| Arc::new(DEFAULT_FONT.to_vec()));

/// The built-in font's licence: the SIL Open Font License 1.1.
pub const DEFAULT_FONT_LICENSE: &str = include_str!("../fonts/FiraMono-LICENSE");

/// Why a font could not be used.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum FontError {
    /// The bytes are not a TrueType or OpenType font.
    #[error("font {name:?}: not a TrueType/OpenType font ({reason})")]
    NotAFont {
        /// What the font was called when loaded.
        name: String,
        /// What is wrong.
        reason: String,
    },
    /// A text names a font the world does not hold.
    #[error("font {0} is not loaded (the world's Fonts hold {1})")]
    Missing(u32, usize),
    /// A font file could not be read.
    #[error("font file {path}: {reason}")]
    Io {
        /// The file.
        path: String,
        /// What the system said.
        reason: String,
    },
}

/// One loaded font: its name (for messages) and its bytes.
#[derive(Clone, Debug)]
pub(crate) struct FontData {
    pub name: String,
    pub bytes: Arc<Vec<u8>>,
}

/// The fonts texts may use, by [`FontHandle`]: the built-in one at 0, then each loaded
/// one. A world without this resource has the built-in font only.
#[derive(Resource, Clone, Debug)]
pub struct Fonts {
    pub(crate) fonts: Vec<FontData>,
}

impl Default for Fonts {
    fn default() -> Self {
        Self {
            fonts: vec![FontData {
                name: "Fira Mono Medium (built in)".to_owned(),
                bytes: DEFAULT_BYTES.clone(),
            }],
        }
    }
}

impl Fonts {
    /// Adds a TTF/OTF font from its bytes (`name` names it in messages).
    pub fn load(&mut self, name: &str, bytes: Vec<u8>) -> Result<FontHandle, FontError> {
        let not_a_font = |reason: &str| FontError::NotAFont {
            name: name.to_owned(),
            reason: reason.to_owned(),
        };
        let magic = bytes
            .get(..4)
            .ok_or_else(|| not_a_font("shorter than 4 bytes"))?;
        if !matches!(magic, [0, 1, 0, 0] | b"OTTO" | b"true" | b"ttcf") {
            return Err(not_a_font("no TrueType/OpenType signature"));
        }
        // The font database must find a face in it.
        let mut db = cosmic_text::fontdb::Database::new();
        db.load_font_data(bytes.clone());
        if db.faces().next().is_none() {
            return Err(not_a_font("no face could be read"));
        }
        self.fonts.push(FontData {
            name: name.to_owned(),
            bytes: Arc::new(bytes),
        });
        Ok(FontHandle(self.fonts.len() as u32 - 1))
    }

    /// Adds the TTF/OTF font in the file at `path`.
    pub fn load_file(&mut self, path: &std::path::Path) -> Result<FontHandle, FontError> {
        let bytes = std::fs::read(path).map_err(|e| FontError::Io {
            path: path.display().to_string(),
            reason: e.to_string(),
        })?;
        self.load(&path.display().to_string(), bytes)
    }

    /// Equal for two `Fonts` holding the same loaded fonts (clones included), different
    /// once a font is added: what a renderer compares to know its shaped text and
    /// glyphs still hold.
    pub fn signature(&self) -> u64 {
        use std::hash::{Hash, Hasher};
        let mut h = std::hash::DefaultHasher::new();
        for font in &self.fonts {
            (
                Arc::as_ptr(&font.bytes) as usize,
                font.bytes.len(),
                &font.name,
            )
                .hash(&mut h);
        }
        h.finish()
    }

    /// How many fonts there are (the built-in one included).
    pub fn len(&self) -> usize {
        self.fonts.len()
    }

    /// Whether there are none (never: the built-in font is always there).
    pub fn is_empty(&self) -> bool {
        self.fonts.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_built_in_font_is_there_and_bad_bytes_are_refused_with_a_reason() {
        let mut fonts = Fonts::default();
        assert_eq!(fonts.len(), 1);
        assert!(DEFAULT_FONT_LICENSE.contains("SIL Open Font License"));
        let err = fonts.load("junk.ttf", b"hello world".to_vec()).unwrap_err();
        assert!(err.to_string().contains("junk.ttf"), "{err}");
        let err = fonts.load("empty", vec![0, 1, 0, 0, 9]).unwrap_err();
        assert!(matches!(err, FontError::NotAFont { .. }), "{err}");
        let before = fonts.signature();
        assert_eq!(before, Fonts::default().signature());
        let again = fonts.load("fira", DEFAULT_FONT.to_vec()).unwrap();
        assert_eq!(again, FontHandle(1));
        assert_ne!(fonts.signature(), before);
        assert_eq!(fonts.clone().signature(), fonts.signature());
        let missing = fonts.load_file(std::path::Path::new("/no/such/font.ttf"));
        assert!(matches!(missing, Err(FontError::Io { .. })));
    }
}
