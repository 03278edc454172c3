//! Images that modulate materials, and the store that shares them between entities.

use bevy_ecs::resource::Resource;
use std::path::Path;
use thiserror::Error;

/// A texture could not be made.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum TextureError {
    /// The image file could not be read.
    #[error("{path}: cannot read the image: {source}")]
    Io {
        /// The file, as displayed.
        path: String,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// The file's contents could not be decoded as an image.
    #[error("{path}: cannot decode the image: {source}")]
    Decode {
        /// The file, as displayed.
        path: String,
        /// The decoder's error.
        source: image::ImageError,
    },
    /// A dimension is zero, or the byte count is not `4 · width · height`.
    #[error("texture `{name}`: {width}×{height} with {bytes} bytes is not RGBA8 of that size")]
    Size {
        /// Name of the texture.
        name: String,
        /// Width given, in texels.
        width: u32,
        /// Height given, in texels.
        height: u32,
        /// Number of bytes given.
        bytes: usize,
    },
}

/// An RGBA8 image, row 0 at the top. The bytes are used as they are — linear values in
/// [0, 1] after dividing by 255, *not* decoded from sRGB (SPEC §1: nothing is sRGB
/// unless asked for). Alpha is ignored.
///
/// Sampling (what both renderers do): texture coordinates repeat outside [0, 1]; the
/// colour at `(u, v)` is the bilinear mix of the four texels around
/// `(u·width − ½, v·height − ½)`; there are no mipmaps.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    name: String,
    width: u32,
    height: u32,
    rgba: Vec<u8>,
}

impl Texture {
    /// Wraps RGBA8 bytes (`4 · width · height` of them, rows top to bottom).
    pub fn new(
        name: impl Into<String>,
        width: u32,
        height: u32,
        rgba: Vec<u8>,
    ) -> Result<Self, TextureError> {
        let name = name.into();
        if width == 0 || height == 0 || rgba.len() != 4 * width as usize * height as usize {
            return Err(TextureError::Size {
                name,
                width,
                height,
                bytes: rgba.len(),
            });
        }
        Ok(Self {
            name,
            width,
            height,
            rgba,
        })
    }

    /// Reads and decodes an image file (any format `image` reads, PNG among them).
    pub fn load(path: &Path) -> Result<Self, TextureError> {
        let shown = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|source| TextureError::Io {
            path: shown.clone(),
            source,
        })?;
        let image = image::load_from_memory(&bytes).map_err(|source| TextureError::Decode {
            path: shown.clone(),
            source,
        })?;
        let rgba = image.to_rgba8();
        let (width, height) = rgba.dimensions();
        Self::new(shown, width, height, rgba.into_raw())
    }

    /// The name given at construction (the path, for a loaded file).
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Width in texels, at least 1.
    pub fn width(&self) -> u32 {
        self.width
    }
    /// Height in texels (rows), at least 1.
    pub fn height(&self) -> u32 {
        self.height
    }
    /// RGBA8 bytes, rows top to bottom.
    pub fn rgba(&self) -> &[u8] {
        &self.rgba
    }
}

/// Which texture of the [`Textures`] store a material samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TextureHandle(pub u32);

/// The texture store: immutable once added, shared by handle.
#[derive(Resource, Default, Debug)]
pub struct Textures {
    textures: Vec<Texture>,
}

impl Textures {
    /// Stores `texture` and returns its handle; handles count up from 0.
    pub fn add(&mut self, texture: Texture) -> TextureHandle {
        self.textures.push(texture);
        TextureHandle(self.textures.len() as u32 - 1)
    }

    /// The texture behind `handle`, or `None` if this store never issued it.
    pub fn get(&self, handle: TextureHandle) -> Option<&Texture> {
        self.textures.get(handle.0 as usize)
    }

    /// Number of textures stored.
    pub fn len(&self) -> usize {
        self.textures.len()
    }

    /// Whether no texture has been added.
    pub fn is_empty(&self) -> bool {
        self.textures.is_empty()
    }
}
