//! Images that modulate materials, and the store that shares them between entities.

use bevy_ecs::resource::Resource;
use std::path::Path;
use thiserror::Error;

/// A texture could not be made.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum TextureError {
    #[error("{path}: cannot read the image: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}: cannot decode the image: {source}")]
    Decode {
        path: String,
        source: image::ImageError,
    },
    #[error("texture `{name}`: {width}×{height} with {bytes} bytes is not RGBA8 of that size")]
    Size {
        name: String,
        width: u32,
        height: u32,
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

    pub fn name(&self) -> &str {
        &self.name
    }
    pub fn width(&self) -> u32 {
        self.width
    }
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
    pub fn add(&mut self, texture: Texture) -> TextureHandle {
        self.textures.push(texture);
        TextureHandle(self.textures.len() as u32 - 1)
    }

    pub fn get(&self, handle: TextureHandle) -> Option<&Texture> {
        self.textures.get(handle.0 as usize)
    }

    pub fn len(&self) -> usize {
        self.textures.len()
    }

    pub fn is_empty(&self) -> bool {
        self.textures.is_empty()
    }
}
