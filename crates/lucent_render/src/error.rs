//! The renderer's error type.

use thiserror::Error;

/// Why a frame or a device could not be produced.
#[derive(Debug, Error, Clone)]
#[non_exhaustive]
pub enum RenderError {
    /// No adapter of the requested backend exists on this machine.
    #[error(
        "no {backend} adapter found (is a driver installed? for software rendering: Mesa's lavapipe for Vulkan, llvmpipe for GL)"
    )]
    NoAdapter {
        /// The backend asked for (`vulkan`, `gl`, …).
        backend: String,
    },
    /// The adapter refused to open a device.
    #[error("could not open a device on {adapter}: {reason}")]
    RequestDevice {
        /// The adapter, as `AdapterSummary` prints it.
        adapter: String,
        /// wgpu's reason.
        reason: String,
    },
    /// The adapter lacks something every frame needs.
    #[error("{adapter} lacks a capability Lucent needs: {what}")]
    MissingCapability {
        /// The adapter, as `AdapterSummary` prints it.
        adapter: String,
        /// The missing capability, in words.
        what: String,
    },
    /// The requested image size is zero or beyond the adapter's limit.
    #[error("image size {width}×{height} is invalid: {reason}")]
    BadSize {
        /// Requested width, pixels.
        width: u32,
        /// Requested height, pixels.
        height: u32,
        /// Which limit it breaks.
        reason: String,
    },
    /// The world holds no camera (several are drawn as views: SPEC §11).
    #[error("the scene has {count} cameras; at least one is needed")]
    CameraCount {
        /// Cameras found.
        count: usize,
    },
    /// The camera cannot form a view (see `lucent_scene::Camera::validate`).
    #[error("invalid camera: {reason}")]
    BadCamera {
        /// What is wrong with it.
        reason: &'static str,
    },
    /// An entity's mesh handle is not in the `Meshes` store.
    #[error("entity {entity} refers to mesh {mesh}, which is not in the mesh store")]
    MissingMesh {
        /// The entity, by its `Name` when it has one (`lucent_scene::entity_label`).
        entity: String,
        /// The unknown handle.
        mesh: u32,
    },
    /// An entity's material names a texture that is not in the `Textures` store.
    #[error("entity {entity} uses texture {texture}, which is not in the texture store")]
    MissingTexture {
        /// The entity, by its `Name` when it has one (`lucent_scene::entity_label`).
        entity: String,
        /// The unknown handle.
        texture: u32,
    },
    /// A textured material on a mesh without texture coordinates.
    #[error(
        "entity {entity} has a diffuse texture but its mesh `{mesh}` has no texture coordinates"
    )]
    MissingUvs {
        /// The entity, by its `Name` when it has one (`lucent_scene::entity_label`).
        entity: String,
        /// The mesh's name.
        mesh: String,
    },
    /// A material reads texture-coordinate set 1 or a normal map on a mesh without the
    /// second set or without tangents.
    #[error("entity {entity}: its material needs {what}, which its mesh `{mesh}` lacks")]
    MissingAttribute {
        /// The entity, by its `Name` when it has one (`lucent_scene::entity_label`).
        entity: String,
        /// The mesh's name.
        mesh: String,
        /// `texture coordinate set 1` or `tangents` (see `Mesh::with_generated_tangents`).
        what: &'static str,
    },
    /// A component or resource made through the API breaks its `validate` rule.
    #[error("entity {entity}: {reason}")]
    InvalidComponent {
        /// The entity, by its `Name` when it has one (`lucent_scene::entity_label`), or
        /// the resource's name.
        entity: String,
        /// The rule it breaks.
        reason: String,
    },
    /// wgpu reported a validation error (a bug, or a custom system's mistake).
    #[error("wgpu validation error: {0}")]
    Validation(String),
    /// Reading the image back from the GPU failed.
    #[error("GPU readback failed: {0}")]
    Readback(String),
}

/// An internal ordering bug (a system ran before what it needs), never user error.
pub(crate) fn missing(what: &str) -> RenderError {
    RenderError::Validation(format!(
        "internal: {what} is missing; the render graph ran out of order"
    ))
}

impl RenderError {
    /// What is wrong with the entity an entity error names, without naming it (the
    /// reason of a `FrameStats::skipped` entry); the whole message for other errors.
    pub(crate) fn reason(&self) -> String {
        match self {
            RenderError::InvalidComponent { reason, .. } => reason.clone(),
            RenderError::MissingMesh { mesh, .. } => {
                format!("mesh {mesh} is not in the mesh store")
            }
            RenderError::MissingTexture { texture, .. } => {
                format!("texture {texture} is not in the texture store")
            }
            RenderError::MissingUvs { mesh, .. } => {
                format!("its material is textured but its mesh `{mesh}` has no texture coordinates")
            }
            RenderError::MissingAttribute { mesh, what, .. } => {
                format!("its material needs {what}, which its mesh `{mesh}` lacks")
            }
            other => other.to_string(),
        }
    }
}
