//! The renderer's error type.

use thiserror::Error;

/// Why a frame or a device could not be produced.
#[derive(Debug, Error, Clone)]
#[non_exhaustive]
pub enum RenderError {
    #[error(
        "no {backend} adapter found (is a driver installed? for software rendering: Mesa's lavapipe for Vulkan, llvmpipe for GL)"
    )]
    NoAdapter { backend: String },
    #[error("could not open a device on {adapter}: {reason}")]
    RequestDevice { adapter: String, reason: String },
    #[error("{adapter} lacks a capability Lucent needs: {what}")]
    MissingCapability { adapter: String, what: String },
    #[error("image size {width}×{height} is invalid: {reason}")]
    BadSize {
        width: u32,
        height: u32,
        reason: String,
    },
    #[error("the scene has {count} cameras; exactly one is needed")]
    CameraCount { count: usize },
    #[error("invalid camera: {reason}")]
    BadCamera { reason: &'static str },
    #[error("entity {entity} refers to mesh {mesh}, which is not in the mesh store")]
    MissingMesh { entity: String, mesh: u32 },
    #[error("entity {entity} uses texture {texture}, which is not in the texture store")]
    MissingTexture { entity: String, texture: u32 },
    #[error(
        "entity {entity} has a diffuse texture but its mesh `{mesh}` has no texture coordinates"
    )]
    MissingUvs { entity: String, mesh: String },
    #[error("entity {entity}: {reason}")]
    InvalidComponent { entity: String, reason: String },
    #[error("wgpu validation error: {0}")]
    Validation(String),
    #[error("GPU readback failed: {0}")]
    Readback(String),
}
