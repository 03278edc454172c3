//! [`Model`]: a glTF file imported as plain data.

use crate::ImportOptions;
use crate::accessor::Reader;
use crate::buffers::{Source, split_glb};
use crate::error::GltfError;
use crate::extensions::Extensions;
use crate::material::{Converter, ImportedMaterial};
use crate::mesh::Primitive;
use crate::nodes::{Light, Node};
use gltf::json;
use gltf::json::mesh::Semantic;
use gltf::json::validation::Checked;
use lucent_scene::{Camera, Texture};
use std::path::Path;
use std::sync::Arc;

/// A glTF 2.0 file imported into Lucent's data model, without any ECS: the drawn
/// primitives (each a validated [`lucent_scene::Mesh`], shared by every node using its
/// glTF mesh), the materials and textures, the node tree of the imported scene, its
/// cameras and lights (placed by the rest pose), and the warnings about what was
/// skipped. [`Model::spawn`] puts it into a `World`.
#[derive(Clone, Debug)]
pub struct Model {
    /// Distinct per import (clones share it): the key of the world's handle cache.
    pub(crate) id: u64,
    pub(crate) name: String,
    pub(crate) primitives: Vec<Primitive>,
    pub(crate) materials: Vec<ImportedMaterial>,
    pub(crate) textures: Vec<Arc<Texture>>,
    pub(crate) nodes: Vec<Node>,
    pub(crate) roots: Vec<usize>,
    pub(crate) cameras: Vec<Camera>,
    pub(crate) lights: Vec<Light>,
    pub(crate) animations: Vec<crate::ImportedAnimation>,
    pub(crate) skins: Vec<crate::Skin>,
    pub(crate) extensions: Extensions,
    pub(crate) warnings: Vec<String>,
}

/// Rejects a POSITION attribute naming an accessor that does not exist. The `gltf`
/// crate's validation indexes the accessor list with it unchecked (and would panic),
/// so this runs first.
fn precheck(file: &str, root: &json::Root) -> Result<(), GltfError> {
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            if let Some(index) = primitive
                .attributes
                .get(&Checked::Valid(Semantic::Positions))
                && index.value() >= root.accessors.len()
            {
                return Err(GltfError::Validation {
                    file: file.to_owned(),
                    message: format!(
                        "meshes[{m}].primitives[{p}].attributes[\"POSITION\"]: index {} out of range ({} accessors)",
                        index.value(),
                        root.accessors.len()
                    ),
                });
            }
        }
    }
    Ok(())
}

/// Parses and validates the JSON (the `gltf` crate's rules: indices in range,
/// required fields present, enum values valid) after Lucent's extension check
/// ([`crate::extensions::check`]).
fn parse(
    file: &str,
    json_bytes: &[u8],
    warnings: &mut Vec<String>,
) -> Result<(json::Root, Extensions), GltfError> {
    let mut root: json::Root =
        json::deserialize::from_slice(json_bytes).map_err(|e| GltfError::Json {
            file: file.to_owned(),
            message: e.to_string(),
        })?;
    let extensions = crate::extensions::check(file, &mut root, warnings)?;
    precheck(file, &root)?;
    match gltf::Document::from_json(root) {
        Ok(document) => Ok((document.into_json(), extensions)),
        Err(gltf::Error::Validation(errors)) => {
            let mut message: Vec<String> = errors
                .iter()
                .take(8)
                .map(|(path, error)| format!("{path}: {error}"))
                .collect();
            if errors.len() > 8 {
                message.push(format!("and {} more", errors.len() - 8));
            }
            Err(GltfError::Validation {
                file: file.to_owned(),
                message: message.join("; "),
            })
        }
        Err(other) => Err(GltfError::Validation {
            file: file.to_owned(),
            message: other.to_string(),
        }),
    }
}

impl Model {
    /// Reads and imports a `.gltf` or `.glb` file. External URIs resolve in the file's
    /// folder; errors name the file as `path` displays.
    pub fn load(path: &Path, options: &ImportOptions) -> Result<Model, GltfError> {
        let file = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|source| GltfError::Io {
            file: file.clone(),
            source,
        })?;
        let base = match path.parent() {
            Some(parent) if !parent.as_os_str().is_empty() => parent,
            _ => Path::new("."),
        };
        Model::from_slice(&bytes, &file, Some(base), options)
    }

    /// Imports glTF JSON or GLB bytes. `name` is the file as messages show it; its file
    /// stem is the model's name. External URIs resolve in `base_dir`; with `None`,
    /// any external URI is an error (only GLB and `data:` buffers and images work).
    pub fn from_slice(
        bytes: &[u8],
        name: &str,
        base_dir: Option<&Path>,
        options: &ImportOptions,
    ) -> Result<Model, GltfError> {
        let file = name;
        let (json_bytes, bin) = if bytes.starts_with(b"glTF") {
            let glb = split_glb(file, bytes)?;
            (glb.json, glb.bin)
        } else {
            (bytes, None)
        };
        let mut warnings = Vec::new();
        let (root, extensions) = parse(file, json_bytes, &mut warnings)?;
        let model_name = Path::new(name)
            .file_stem()
            .and_then(|s| s.to_str())
            .filter(|s| !s.is_empty())
            .unwrap_or(name)
            .to_owned();
        let source = Source {
            file,
            base_dir,
            allow_outside_folder: options.allow_outside_folder,
        };
        let buffers = source.load_buffers(&root.buffers, bin)?;
        let mut reader = Reader {
            file,
            root: &root,
            buffers: &buffers,
            elements: 0,
        };
        let materials =
            Converter::new(&reader, &source, options, &model_name, &mut warnings).convert()?;
        let meshes = crate::mesh::convert(
            &mut reader,
            &model_name,
            &materials.materials,
            &mut warnings,
        )?;
        let mut tree = crate::nodes::convert(file, &root, &meshes.by_mesh, &mut warnings)?;
        let mut in_scene = vec![false; tree.nodes.len()];
        for (i, _, _) in crate::nodes::walk(&tree.nodes, &tree.roots) {
            if let Some(flag) = in_scene.get_mut(i) {
                *flag = true;
            }
        }
        let skins = crate::skin::convert(
            &mut reader,
            &root,
            &mut tree.nodes,
            &in_scene,
            &meshes.primitives,
            &mut warnings,
        )?;
        let animations =
            crate::animation::convert(&mut reader, &root, &in_scene, &tree.nodes, &mut warnings)?;
        static NEXT_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
        Ok(Model {
            id: NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            name: model_name,
            primitives: meshes.primitives,
            materials: materials.materials,
            textures: materials.textures,
            nodes: tree.nodes,
            roots: tree.roots,
            cameras: tree.cameras,
            lights: tree.lights,
            animations,
            skins,
            extensions,
            warnings,
        })
    }

    /// The skins, by glTF index.
    pub fn skins(&self) -> &[crate::Skin] {
        &self.skins
    }

    /// The animations (node transforms and morph weights).
    pub fn animations(&self) -> &[crate::ImportedAnimation] {
        &self.animations
    }

    /// The animation named `name`, or at index `name` if it is a number.
    pub fn find_animation(&self, name: &str) -> Option<usize> {
        self.animations
            .iter()
            .position(|a| a.clip.name == name)
            .or_else(|| {
                name.parse::<usize>()
                    .ok()
                    .filter(|&i| i < self.animations.len())
            })
    }

    /// A copy of the model whose node transforms and morph weights are animation
    /// `index` at time `t`
    /// (seconds, held at the ends): its [`Model::summary`] bounds the posed model.
    /// `None` for an unknown animation.
    pub fn posed(&self, index: usize, t: f32) -> Option<Model> {
        let animation = self.animations.get(index)?;
        let mut posed = self.clone();
        for channel in &animation.clip.channels {
            if let Some(node) = animation
                .nodes
                .get(channel.target)
                .and_then(|&n| posed.nodes.get_mut(n))
            {
                channel.keyframes.apply(t, &mut node.transform);
                channel.keyframes.apply_weights(t, &mut node.weights);
            }
        }
        Some(posed)
    }

    /// The model's name: the file stem of the name it was loaded with (`Box` for
    /// `models/Box.gltf`). The root entity and every mesh name carry it.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// What was skipped or approximated, one line each, e.g.
    /// `mesh 2 primitive 0: mode LINES skipped`.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// The glTF extensions the file uses (`extensionsUsed`, and any
    /// `extensionsRequired` it forgot to list there).
    pub fn extensions_used(&self) -> &[String] {
        &self.extensions.used
    }

    /// The extensions the file uses that Lucent does not implement (each also a
    /// warning; a required one would have been an error).
    pub fn extensions_unsupported(&self) -> &[String] {
        &self.extensions.unsupported
    }

    /// Every drawn primitive of every glTF mesh (also of meshes no scene node uses).
    pub fn primitives(&self) -> &[Primitive] {
        &self.primitives
    }

    /// One material per glTF material, then the glTF default material (last).
    pub fn materials(&self) -> &[ImportedMaterial] {
        &self.materials
    }

    /// One texture per distinct (image, sampler) used as a base colour or emissive
    /// texture; sRGB.
    pub fn textures(&self) -> &[Arc<Texture>] {
        &self.textures
    }

    /// Every glTF node, by glTF index (also those outside the imported scene).
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    /// The root nodes of the imported scene (the default scene, else scene 0, else
    /// every node without a parent).
    pub fn roots(&self) -> &[usize] {
        &self.roots
    }

    /// Every camera of the scene's nodes, in spawn order (pre-order), placed by the
    /// rest pose. [`Model::spawn`] spawns only the first.
    pub fn cameras(&self) -> &[Camera] {
        &self.cameras
    }

    /// Every `KHR_lights_punctual` light of the scene's nodes, in spawn order.
    pub fn lights(&self) -> &[Light] {
        &self.lights
    }
}
