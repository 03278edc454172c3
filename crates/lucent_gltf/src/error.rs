//! Why an import failed: [`GltfError`], and [`Part`], the part of the file it names.

use std::fmt;
use thiserror::Error;

/// The part of a glTF file an error (or a warning) is about, shown as glTF counts it
/// (`accessor 3`, `buffer view 1`, `mesh 2 primitive 0`, …).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Part {
    /// The GLB container (header and chunks).
    Glb,
    /// `buffers[i]`.
    Buffer(usize),
    /// `bufferViews[i]`.
    BufferView(usize),
    /// `accessors[i]`.
    Accessor(usize),
    /// `images[i]`.
    Image(usize),
    /// `textures[i]`.
    Texture(usize),
    /// `materials[i]`.
    Material(usize),
    /// `meshes[mesh].primitives[primitive]`.
    Primitive {
        /// Index of the mesh.
        mesh: usize,
        /// Index of the primitive within the mesh.
        primitive: usize,
    },
    /// `nodes[i]`.
    Node(usize),
    /// `skins[i]`.
    Skin(usize),
    /// `scenes[i]`.
    Scene(usize),
    /// `cameras[i]`.
    Camera(usize),
    /// `extensions.KHR_lights_punctual.lights[i]`.
    Light(usize),
    /// `animations[animation].channels[channel]`.
    Animation {
        /// Index of the animation.
        animation: usize,
        /// Index of the channel within it.
        channel: usize,
    },
}

impl fmt::Display for Part {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Part::Glb => write!(f, "GLB container"),
            Part::Buffer(i) => write!(f, "buffer {i}"),
            Part::BufferView(i) => write!(f, "buffer view {i}"),
            Part::Accessor(i) => write!(f, "accessor {i}"),
            Part::Image(i) => write!(f, "image {i}"),
            Part::Texture(i) => write!(f, "texture {i}"),
            Part::Material(i) => write!(f, "material {i}"),
            Part::Primitive { mesh, primitive } => write!(f, "mesh {mesh} primitive {primitive}"),
            Part::Node(i) => write!(f, "node {i}"),
            Part::Skin(i) => write!(f, "skin {i}"),
            Part::Scene(i) => write!(f, "scene {i}"),
            Part::Camera(i) => write!(f, "camera {i}"),
            Part::Light(i) => write!(f, "light {i}"),
            Part::Animation { animation, channel } => {
                write!(f, "animation {animation} channel {channel}")
            }
        }
    }
}

/// A glTF file could not be imported. Every message starts with the file (the `name`
/// given to [`crate::Model::from_slice`], or the path given to [`crate::Model::load`])
/// and names the part of the file at fault.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum GltfError {
    /// The `.gltf` / `.glb` file itself could not be read.
    #[error("{file}: cannot read the file: {source}")]
    Io {
        /// The file.
        file: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The GLB container is truncated or malformed (header, chunk lengths, chunk types).
    #[error("{file}: GLB container: {reason}")]
    Glb {
        /// The file.
        file: String,
        /// What is wrong.
        reason: String,
    },
    /// The JSON could not be parsed as glTF 2.0 (syntax, or a field of the wrong type).
    #[error("{file}: invalid glTF JSON: {message}")]
    Json {
        /// The file.
        file: String,
        /// The parser's message (with line and column).
        message: String,
    },
    /// The JSON parsed but breaks glTF's rules: an index out of range, a missing
    /// required field, an invalid enum value.
    #[error("{file}: invalid glTF: {message}")]
    Validation {
        /// The file.
        file: String,
        /// Every problem found, as `path: problem`, separated by `; `.
        message: String,
    },
    /// A URI was refused: remote (`http:`/`https:`), absolute, leaving the model's folder
    /// (`..` or a symlink), an external file without a folder to resolve it in, or an
    /// unsupported `data:` URI.
    #[error("{file}: {part}: URI `{uri}` refused: {reason}")]
    Uri {
        /// The file.
        file: String,
        /// The buffer or image with the URI.
        part: Part,
        /// The URI as written (truncated to 80 characters).
        uri: String,
        /// Why it was refused.
        reason: String,
    },
    /// An external file named by a URI could not be read.
    #[error("{file}: {part}: cannot read `{path}`: {source}")]
    MissingFile {
        /// The file.
        file: String,
        /// The buffer or image naming the external file.
        part: Part,
        /// The external file's path.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A `data:` URI's base64 payload is malformed.
    #[error("{file}: {part}: bad base64 in data URI: {reason}")]
    Base64 {
        /// The file.
        file: String,
        /// The buffer or image with the URI.
        part: Part,
        /// Where and what.
        reason: String,
    },
    /// A buffer's data is shorter than its declared `byteLength`, or a buffer without
    /// a URI has no GLB `BIN` chunk.
    #[error("{file}: buffer {buffer}: {reason}")]
    Buffer {
        /// The file.
        file: String,
        /// Index of the buffer.
        buffer: usize,
        /// What is wrong.
        reason: String,
    },
    /// A byte range of an accessor, buffer view or image lies outside what contains it.
    #[error("{file}: {part}: byte range {start}..{end} exceeds {container} ({length} bytes)")]
    ByteRange {
        /// The file.
        file: String,
        /// The accessor, buffer view or image whose range is wrong.
        part: Part,
        /// First byte of the range (relative to the container).
        start: u64,
        /// One past the last byte (relative to the container).
        end: u64,
        /// What it should lie in, e.g. `buffer view 1`.
        container: String,
        /// Length of the container in bytes.
        length: u64,
    },
    /// An accessor cannot be used as it is: wrong type or component type for its use,
    /// a byte stride smaller than an element, a sparse index out of range, a count
    /// that differs from the vertex count.
    #[error("{file}: accessor {accessor}: {reason}")]
    Accessor {
        /// The file.
        file: String,
        /// Index of the accessor.
        accessor: usize,
        /// What is wrong.
        reason: String,
    },
    /// A vertex index is not less than the primitive's vertex count.
    #[error(
        "{file}: mesh {mesh} primitive {primitive}: accessor {accessor}: index {index} at position {at} is out of range for {vertices} vertices"
    )]
    IndexOutOfRange {
        /// The file.
        file: String,
        /// Index of the mesh.
        mesh: usize,
        /// Index of the primitive within the mesh.
        primitive: usize,
        /// The index accessor.
        accessor: usize,
        /// The offending vertex index.
        index: u32,
        /// Its position in the index list.
        at: usize,
        /// Number of vertices (POSITION's count).
        vertices: usize,
    },
    /// A vertex position is NaN or infinite.
    #[error(
        "{file}: mesh {mesh} primitive {primitive}: accessor {accessor}: position {at} is not finite"
    )]
    NonFinitePosition {
        /// The file.
        file: String,
        /// Index of the mesh.
        mesh: usize,
        /// Index of the primitive within the mesh.
        primitive: usize,
        /// The POSITION accessor.
        accessor: usize,
        /// Index of the vertex.
        at: usize,
    },
    /// A primitive cannot become a Lucent mesh (no POSITION, bad attribute values).
    #[error("{file}: mesh {mesh} primitive {primitive}: {reason}")]
    Mesh {
        /// The file.
        file: String,
        /// Index of the mesh.
        mesh: usize,
        /// Index of the primitive within the mesh.
        primitive: usize,
        /// What is wrong.
        reason: String,
    },
    /// A skin cannot be used: a bad inverse bind matrix accessor, a joint that is not
    /// a node of the imported scene, or a mesh using more joints than the skin has.
    #[error("{file}: skin {skin}: {reason}")]
    Skin {
        /// The file.
        file: String,
        /// Index of the skin.
        skin: usize,
        /// What is wrong.
        reason: String,
    },
    /// A material has a value Lucent cannot use (a factor outside [0, 1], …).
    #[error("{file}: material {material}{}: {reason}", display_name(.name))]
    Material {
        /// The file.
        file: String,
        /// Index of the material.
        material: usize,
        /// Its glTF name, if any.
        name: Option<String>,
        /// What is wrong.
        reason: String,
    },
    /// The file requires extensions Lucent does not implement
    /// ([`crate::SUPPORTED_EXTENSIONS`] lists those it does).
    #[error("{file}: requires glTF extensions Lucent does not implement: {}", .names.join(", "))]
    UnsupportedExtensions {
        /// The file.
        file: String,
        /// Every required extension that is not supported.
        names: Vec<String>,
    },
    /// An image could not be decoded (format, or larger than
    /// [`lucent_scene::MAX_IMAGE_SIDE`]).
    #[error("{file}: image {image}: {reason}")]
    Image {
        /// The file.
        file: String,
        /// Index of the image.
        image: usize,
        /// What is wrong.
        reason: String,
    },
    /// A node's transform cannot be used: a zero or non-finite scale, a non-finite
    /// value, a zero rotation quaternion, or a matrix with skew or shear.
    #[error("{file}: node {node}{}: {reason}", display_name(.name))]
    Transform {
        /// The file.
        file: String,
        /// Index of the node.
        node: usize,
        /// Its glTF name, if any.
        name: Option<String>,
        /// What is wrong.
        reason: String,
    },
    /// A node is the child of two parents (or listed twice by one parent).
    #[error("{file}: node {node}: is a child of both node {first} and node {second}")]
    SharedChild {
        /// The file.
        file: String,
        /// Index of the child.
        node: usize,
        /// Its first parent.
        first: usize,
        /// Its second parent (the same as `first` when listed twice).
        second: usize,
    },
    /// A node is its own ancestor: the children lists form a cycle.
    #[error("{file}: node {node}: is its own ancestor (cycle {})", cycle_text(.cycle))]
    NodeCycle {
        /// The file.
        file: String,
        /// A node on the cycle.
        node: usize,
        /// The cycle, from `node` down its children back to `node`.
        cycle: Vec<usize>,
    },
    /// A node lies deeper than [`crate::MAX_NODE_DEPTH`] levels below its root.
    #[error("{file}: node {node}: is more than {limit} levels deep")]
    TooDeep {
        /// The file.
        file: String,
        /// Index of the node.
        node: usize,
        /// The limit.
        limit: usize,
    },
    /// A scene lists a node that is not a root.
    #[error(
        "{file}: scene {scene}: node {node} is listed as a root but is a child of node {parent}"
    )]
    SceneRoot {
        /// The file.
        file: String,
        /// Index of the scene.
        scene: usize,
        /// The node listed.
        node: usize,
        /// Its parent.
        parent: usize,
    },
    /// A camera cannot form a view (after conversion to Lucent's [`lucent_scene::Camera`]).
    #[error("{file}: camera {camera} (on node {node}): {reason}")]
    Camera {
        /// The file.
        file: String,
        /// Index of the glTF camera.
        camera: usize,
        /// The node it is attached to.
        node: usize,
        /// What is wrong.
        reason: String,
    },
    /// A `KHR_lights_punctual` light is invalid (after conversion to a Lucent light).
    #[error("{file}: light {light} (on node {node}): {reason}")]
    Light {
        /// The file.
        file: String,
        /// Index of the light.
        light: usize,
        /// The node it is attached to.
        node: usize,
        /// What is wrong.
        reason: String,
    },
    /// An animation channel's sampler is unusable: times not increasing or not finite,
    /// values not finite or not matching the times, a missing sampler.
    #[error("{file}: animation {animation} channel {channel}: {message}")]
    Animation {
        /// The file.
        file: String,
        /// Index of the animation.
        animation: usize,
        /// Index of the channel.
        channel: usize,
        /// What is wrong.
        message: String,
    },
    /// The file would need more memory than the importer allows (see
    /// [`crate::MAX_ELEMENTS`]).
    #[error("{file}: {part}: {reason}")]
    Limit {
        /// The file.
        file: String,
        /// The part that went over the limit.
        part: Part,
        /// Which limit.
        reason: String,
    },
}

fn display_name(name: &Option<String>) -> String {
    match name {
        Some(name) => format!(" `{name}`"),
        None => String::new(),
    }
}

fn cycle_text(cycle: &[usize]) -> String {
    cycle
        .iter()
        .map(|n| n.to_string())
        .collect::<Vec<_>>()
        .join(" → ")
}

impl GltfError {
    /// The part of the file the error names, where it names one.
    pub fn part(&self) -> Option<Part> {
        Some(match *self {
            GltfError::Glb { .. } => Part::Glb,
            GltfError::Uri { part, .. }
            | GltfError::MissingFile { part, .. }
            | GltfError::Base64 { part, .. }
            | GltfError::ByteRange { part, .. }
            | GltfError::Limit { part, .. } => part,
            GltfError::Buffer { buffer, .. } => Part::Buffer(buffer),
            GltfError::Accessor { accessor, .. } => Part::Accessor(accessor),
            GltfError::IndexOutOfRange {
                mesh, primitive, ..
            }
            | GltfError::NonFinitePosition {
                mesh, primitive, ..
            }
            | GltfError::Mesh {
                mesh, primitive, ..
            } => Part::Primitive { mesh, primitive },
            GltfError::Material { material, .. } => Part::Material(material),
            GltfError::Skin { skin, .. } => Part::Skin(skin),
            GltfError::Image { image, .. } => Part::Image(image),
            GltfError::Transform { node, .. }
            | GltfError::SharedChild { node, .. }
            | GltfError::NodeCycle { node, .. }
            | GltfError::TooDeep { node, .. } => Part::Node(node),
            GltfError::SceneRoot { scene, .. } => Part::Scene(scene),
            GltfError::Camera { camera, .. } => Part::Camera(camera),
            GltfError::Light { light, .. } => Part::Light(light),
            GltfError::Animation {
                animation, channel, ..
            } => Part::Animation { animation, channel },
            GltfError::Io { .. }
            | GltfError::Json { .. }
            | GltfError::Validation { .. }
            | GltfError::UnsupportedExtensions { .. } => {
                return None;
            }
        })
    }
}
