//! Why a world cannot be rendered by the reference.

/// Why a world cannot be rendered.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ExtractError {
    /// The world holds no `Camera` (or `extract` was asked for the one camera of a
    /// world with several); the number it holds.
    #[error("the scene has {0} cameras; one is needed here (a render needs at least one)")]
    CameraCount(usize),
    /// The camera failed `Camera::validate`; the reason.
    #[error("invalid camera: {0}")]
    BadCamera(&'static str),
    /// A `MeshHandle` names no mesh in the `Meshes` resource; the handle's index.
    #[error("an entity refers to mesh {0}, which is not in the mesh store")]
    MissingMesh(u32),
    /// A material's diffuse texture is not in the `Textures` resource (or there is
    /// none); the handle's index.
    #[error("a material refers to texture {0}, which is not in the texture store")]
    MissingTexture(u32),
    /// A textured material is on a mesh without texture coordinates; the mesh's name.
    #[error("mesh `{0}` has a textured material but no texture coordinates")]
    MissingUvs(String),
    /// A material reads texture-coordinate set 1 or a normal map on a mesh without the
    /// second set or without tangents.
    #[error("mesh `{mesh}` has a material that needs {what}, which the mesh lacks")]
    MissingAttribute {
        /// The mesh's name.
        mesh: String,
        /// `texture coordinate set 1` or `tangents`.
        what: &'static str,
    },
    /// A light, transform or material component, or the `Ambient` resource, failed
    /// validation.
    #[error("entity {entity}: {reason}")]
    InvalidComponent {
        /// The entity as `Display` writes it, or `the Ambient resource`.
        entity: String,
        /// Why validation failed.
        reason: String,
    },
    /// The requested image has a side of 0 pixels.
    #[error("image size {width}×{height} is invalid: both sides must be at least 1")]
    BadSize {
        /// Requested width in pixels.
        width: u32,
        /// Requested height in pixels.
        height: u32,
    },
}
