//! The RON scene file: Lucent's user-facing scene description.
//!
//! ```ron
//! Scene(
//!   clear_color: (0.0, 0.0, 0.0, 1.0),
//!   ambient: (0.1, 0.1, 0.1),
//!   camera: (
//!     projection: Perspective(fov_y_degrees: 45.0, near: 0.1, far: 100.0),
//!     position: (0.0, 0.0, 5.0), target: (0.0, 0.0, 0.0), up: (0.0, 1.0, 0.0),
//!   ),
//!   lights: [ Point(position: (2.0, 3.0, 4.0), intensity: (1.0, 1.0, 1.0)) ],
//!   entities: [(
//!     mesh: Sphere(radius: 1.0, sectors: 64, stacks: 32),
//!     material: (diffuse: (1.0, 0.2, 0.2), shading: Phong),
//!   )],
//! )
//! ```
//!
//! Defaults (every field may be left out):
//!
//! | field | default |
//! |---|---|
//! | `clear_color` | `(0, 0, 0, 1)`, opaque black |
//! | `ambient` | `(0, 0, 0)`, no ambient light |
//! | `camera.projection` | `Perspective(fov_y_degrees: 45, near: 0.1, far: 100)` |
//! | `camera.position` / `target` / `up` | `(0, 0, 5)` / `(0, 0, 0)` / `(0, 1, 0)` |
//! | `lights`, `entities` | empty |
//! | entity `name` | none (errors then name the entity by its index) |
//! | entity `transform` | identity: `translation (0,0,0)`, `rotation_degrees (0,0,0)`, `scale (1,1,1)` |
//! | entity `material` | OpenGL's default: `ambient 0.2`, `diffuse 0.8`, `specular 0`, `shininess 0`, `Phong` |
//! | material `alpha` / `alpha_mode` / `two_sided` | `1` / `Opaque` / `false` (`Blend`, `Premultiplied`, `Add`, `Multiply` draw it transparent with that blend equation; `Mask(cutoff)` alpha-tests it) |
//! | `camera.transparency` | `SortedBackToFront` (or `Unsorted`, the lecture's fudge, or `SortedTriangles`: every transparent triangle back to front, or `DepthPeeling(layers: 4)`, or `WeightedBlended`) |
//! | `camera.msaa` | `1` (or `4`: multisampled edges, sorting transparency modes only) |
//! | `Point(attenuation)`, `Spot(attenuation)` | `(1, 0, 0)`: `(k_c, k_l, k_q)` of `1/(k_c + k_l d + k_q d²)` |
//! | `Spot(exponent)` (`cutoff_degrees` is required, in (0, 90]) | `0` |
//! | material `lighting` | `Phong` (or `BlinnPhong`, `CookTorrance(roughness: 0.5, metallic: 0)`) |
//! | material `unlit` | `false` (`true`: the output is `ρ_d`, no lighting) |
//! | material `diffuse_texture` | none; a path relative to the scene file (PNG, linear; its alpha multiplies the material's; sampled trilinearly with mipmaps, repeating) |
//! | `Triangles(uvs)`, `Triangles(colors)`, `Triangles(alphas)` | none (the primitives have texture coordinates); alphas multiply the material's |
//! | `Cube(size)` | `1` |
//! | `Sphere(radius, sectors, stacks)` | `1`, `32`, `16` |
//! | `Plane(size)`, `Quad(width, height)` | `1`; `1`, `1` |
//! | `Triangles(normals)` | computed: area-weighted vertex normals |
//! | `Triangles(indices)` | `0, 1, 2, …` (one triangle per three positions) |
//! | entity `mesh` | none: a group node that only places its `children` |
//! | entity `children` | none; each child's `transform` is relative to its parent (SPEC §6) |
//! | `Gltf("model.gltf")` | a glTF model (path relative to the scene file) spawned under the entity, with its own materials; needs an importer ([`SceneFile::load_with`]; `lucent::load_scene` has one) |
//! | material `emissive` | `(0, 0, 0)`: `ρ_e ≥ 0`, added before clamping |
//! | material `emissive_texture` | none; like `diffuse_texture`, multiplies `emissive` |
//! | material `alpha_mode: Mask(cutoff)` | alpha test: fragments with alpha < cutoff are discarded |
//! | camera `output` | `Linear` (or `Srgb`: the sRGB transfer function as the last step) |
//! | camera `viewport` | none: the whole target, cleared, order 0; `(order: 1, rect: Fraction(x: 0.5, y: 0, width: 0.5, height: 1), clear: true)` (or `rect: Pixels(x: 0, y: 0, width: 320, height: 240)`, `Full`) — SPEC §11 |
//! | camera `layers`, entity `layers` | none: layer 0; `[0, 2]` (each below 32): a camera draws the entities whose layers meet its own |
//! | `cameras` | empty; more cameras, each written like `camera` (`camera` itself is always spawned too, with its defaults if the file leaves it out) |
//! | `ui` | empty; `Text(text: "Score", size: 24, color: (1, 1, 1, 1), anchor: TopLeft, offset: (0, 0), z: 0, align: Left, wrap_width: None, line_height: 1.2)` and `Rect(size: (w, h), color, anchor, offset, z)` (SPEC §10) |
//!
//! `rotation_degrees: (x, y, z)` rotates first about the world X axis, then Y, then Z.
//! Unknown fields are errors that name the field and its line. Values are checked when
//! the file is loaded: colours in [0, 1], intensities ≥ 0, finite numbers, non-zero
//! scale, valid meshes and camera.

use crate::{
    AlphaMode, Ambient, Attenuation, Camera, ClearColor, DirectionalLight, Lighting, Material,
    Mesh, MeshError, MeshHandle, Meshes, OutputEncoding, PointLight, Projection, Shading,
    SpotLight, Texture, TextureHandle, Textures, Transform, TransparencyMode, primitives,
};
use bevy_ecs::entity::Entity;
use bevy_ecs::hierarchy::ChildOf;
use bevy_ecs::world::World;
use glam::{Vec3, Vec4};
use serde::Deserialize;
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;
use thiserror::Error;

/// A scene file could not be loaded. Every variant names the file (`origin`).
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum SceneError {
    /// The scene file could not be read.
    #[error("{origin}: cannot read the scene file: {source}")]
    Io {
        /// The file: its path, or the name given to [`SceneFile::parse`].
        origin: String,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// The text is not a well-formed scene: bad RON syntax, an unknown field, a wrong type.
    #[error("{origin}:{line}:{column}: {message}")]
    Parse {
        /// The file: its path, or the name given to [`SceneFile::parse`].
        origin: String,
        /// Line of the error, counted from 1.
        line: usize,
        /// Column of the error, counted from 1.
        column: usize,
        /// The parser's description of the error.
        message: String,
    },
    /// A value is out of range or unusable (or a texture it names cannot be loaded).
    #[error("{origin}: {field}: {reason}")]
    Invalid {
        /// The file: its path, or the name given to [`SceneFile::parse`].
        origin: String,
        /// Path of the offending field, e.g. ``entities[2] `cube`.material.alpha``.
        field: String,
        /// What is wrong with the value.
        reason: String,
    },
    /// An entity's mesh could not be built.
    #[error("{origin}: {field}: {source}")]
    Mesh {
        /// The file: its path, or the name given to [`SceneFile::parse`].
        origin: String,
        /// Path of the mesh field, e.g. `entities[0].mesh`.
        field: String,
        /// Why the mesh was rejected.
        source: MeshError,
    },
}

/// A light as written in a scene file.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// A `Point(...)` entry: a [`PointLight`].
    Point(PointLight),
    /// A `Directional(...)` entry: a [`DirectionalLight`].
    Directional(DirectionalLight),
    /// A `Spot(...)` entry: a [`SpotLight`].
    Spot(SpotLight),
}

/// Which animation of a placed model plays, and from when (`pose: (animation:
/// "Walk", time: 1.5)` on the entity). The default — no `pose` — is the meaning of "no
/// time" everywhere (`lucent render MODEL`, `lucent inspect MODEL`, scene files): the
/// first animation at 0 s, or the rest pose for a model without animations.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ModelPose {
    /// The animation's name or index (`None`: the first).
    pub animation: Option<String>,
    /// Seconds into it (it loops); finite.
    pub time: f32,
}

/// A model a scene file places with `mesh: Gltf("file")`, imported when the file is
/// loaded (by a [`ModelImporter`]) and spawned as a subtree of its entity.
pub trait SceneModel: Send + Sync + std::fmt::Debug {
    /// Spawns the model's entities into `world` as descendants of `parent` (`ChildOf`),
    /// its animation player set to `pose`. A model's cameras are not spawned: the scene's
    /// own cameras are the ones drawn.
    fn spawn_under(&self, world: &mut World, parent: Entity, pose: &ModelPose);

    /// Whether the model can take `pose` (its animation exists); the error text is
    /// shown with the field's name. Checked when the scene file is loaded.
    fn check_pose(&self, pose: &ModelPose) -> Result<(), String> {
        let _ = pose;
        Ok(())
    }

    /// What the import skipped or approximated, one line each, naming the file (shown
    /// by `lucent render` as it shows a model's own).
    fn warnings(&self) -> Vec<String> {
        Vec::new()
    }
}

/// Imports the models of `Gltf(...)` meshes (the `lucent` crate provides one built on
/// `lucent_gltf`; this crate knows no model format).
pub trait ModelImporter {
    /// Imports the model at `path`; the error text is shown with the field's name.
    fn import(&self, path: &Path) -> Result<Arc<dyn SceneModel>, String>;
}

/// One entity of a loaded scene file.
#[derive(Clone, Debug)]
pub struct EntityDescription {
    /// The entity's `name`, if the file gives one; errors about the entity show it.
    pub name: Option<String>,
    /// The entity's primitive or triangle mesh, shared between entities whose
    /// primitives are identical (same kind and parameters), so [`SceneFile::spawn`]
    /// stores one mesh for all of them and the renderer instances them. `None` for a
    /// group node (no `mesh`) or a model.
    pub mesh: Option<Arc<Mesh>>,
    /// The model of a `Gltf("file")` mesh, spawned under the entity.
    pub model: Option<Arc<dyn SceneModel>>,
    /// The model's pose (`pose: (...)`; default: [`ModelPose::default`]).
    pub pose: ModelPose,
    /// Placement of the entity, relative to its parent entity for children.
    pub transform: Transform,
    /// Its material (used with `mesh` only); a `diffuse_texture` handle indexes
    /// [`SceneFile::textures`].
    pub material: Material,
    /// Entities placed relative to this one (`children: [...]` in the file).
    pub children: Vec<EntityDescription>,
    /// `casts_shadows` and `receives_shadows` (both `true` by default); spawned as a
    /// [`crate::Shadowing`] component only when one of them is false.
    pub shadowing: crate::Shadowing,
    /// `layers: [0, 2]`: its [`crate::RenderLayers`] (none: layer 0).
    pub layers: Option<crate::RenderLayers>,
}

/// A camera of a scene file with where it draws and what (SPEC §11).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraDescription {
    /// The camera, validated.
    pub camera: Camera,
    /// `viewport: (order, rect, clear)`, if given.
    pub viewport: Option<crate::CameraViewport>,
    /// `layers: [..]`, if given.
    pub layers: Option<crate::RenderLayers>,
}

/// An element of the screen-space layer of a scene file (`ui: [Text(..), Rect(..)]`,
/// SPEC §10), validated.
#[derive(Clone, Debug, PartialEq)]
pub struct UiElement {
    /// Where it sits.
    pub position: crate::ScreenPosition,
    /// Its text, for `Text(..)`.
    pub text: Option<crate::Text>,
    /// Its rectangle, for `Rect(..)`.
    pub rect: Option<crate::UiRect>,
}

/// A loaded and validated scene file; [`SceneFile::spawn`] puts it into a `World`.
#[derive(Clone, Debug)]
pub struct SceneFile {
    /// The [`ClearColor`]: RGBA, each component in [0, 1] (default opaque black).
    pub clear_color: Vec4,
    /// The [`Ambient`] intensity `I_a`: RGB, each component ≥ 0 (default black).
    pub ambient: Vec3,
    /// The scene's (first) camera, validated.
    pub camera: Camera,
    /// The first camera's `viewport`, if the file gives one.
    pub camera_viewport: Option<crate::CameraViewport>,
    /// The first camera's `layers`, if the file gives them.
    pub camera_layers: Option<crate::RenderLayers>,
    /// `cameras: [..]`: the cameras besides the first, in file order.
    pub cameras: Vec<CameraDescription>,
    /// `ui: [..]`: the screen-space layer's elements, in file order.
    pub ui: Vec<UiElement>,
    /// The light sources, in file order.
    pub lights: Vec<Light>,
    /// The entities, in file order (which is also their spawn order).
    pub entities: Vec<EntityDescription>,
    /// The images the materials refer to; `TextureHandle(i)` in an entity's material
    /// is `textures[i]` until [`SceneFile::spawn`] moves them into the world's store.
    pub textures: Vec<Texture>,
}

impl SceneFile {
    /// Reads and validates a scene file.
    pub fn load(path: &Path) -> Result<Self, SceneError> {
        Self::read(path, None)
    }

    /// [`SceneFile::load`] with `Gltf(...)` meshes imported by `importer` (paths relative
    /// to the scene file's folder).
    pub fn load_with(path: &Path, importer: &dyn ModelImporter) -> Result<Self, SceneError> {
        Self::read(path, Some(importer))
    }

    fn read(path: &Path, importer: Option<&dyn ModelImporter>) -> Result<Self, SceneError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            origin: origin.clone(),
            source,
        })?;
        let base = path.parent().unwrap_or(Path::new("."));
        Self::parse_with(&text, &origin, base, importer)
    }

    /// Parses and validates scene text; `origin` names it in errors (a path, say).
    /// Texture paths are relative to the current directory.
    pub fn parse(text: &str, origin: &str) -> Result<Self, SceneError> {
        Self::parse_in(text, origin, Path::new("."))
    }

    /// Parses and validates scene text whose texture paths are relative to `base`.
    pub fn parse_in(text: &str, origin: &str, base: &Path) -> Result<Self, SceneError> {
        Self::parse_with(text, origin, base, None)
    }

    /// [`SceneFile::parse_in`] with `Gltf(...)` meshes imported by `importer`; without
    /// one they are errors.
    pub fn parse_with(
        text: &str,
        origin: &str,
        base: &Path,
        importer: Option<&dyn ModelImporter>,
    ) -> Result<Self, SceneError> {
        // `implicit_some`: optional fields are written plainly (`name: "cube"`);
        // `Some(...)` is accepted too.
        let options = ron::Options::default()
            .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
        let raw: raw::Scene = options.from_str(text).map_err(|e| SceneError::Parse {
            origin: origin.to_owned(),
            line: e.span.start.line,
            column: e.span.start.col,
            message: e.code.to_string(),
        })?;
        raw.validate(origin, base, importer)
    }

    /// The import warnings of every model the file places, once per model file, in the
    /// order the entities name them.
    pub fn model_warnings(&self) -> Vec<String> {
        fn walk(entities: &[EntityDescription], seen: &mut Vec<*const ()>, out: &mut Vec<String>) {
            for e in entities {
                if let Some(model) = &e.model {
                    let key = Arc::as_ptr(model) as *const ();
                    if !seen.contains(&key) {
                        seen.push(key);
                        out.extend(model.warnings());
                    }
                }
                walk(&e.children, seen, out);
            }
        }
        let mut out = Vec::new();
        walk(&self.entities, &mut Vec::new(), &mut out);
        out
    }

    /// Spawns the camera, lights and entities into `world` and sets its [`Ambient`] and
    /// [`ClearColor`] resources. Meshes are added to the world's [`Meshes`] store.
    pub fn spawn(&self, world: &mut World) {
        world.insert_resource(Ambient(self.ambient));
        world.insert_resource(ClearColor(self.clear_color));
        let main = CameraDescription {
            camera: self.camera,
            viewport: self.camera_viewport,
            layers: self.camera_layers,
        };
        for camera in std::iter::once(&main).chain(&self.cameras) {
            let mut spawned = world.spawn(camera.camera);
            if let Some(viewport) = camera.viewport {
                spawned.insert(viewport);
            }
            if let Some(layers) = camera.layers {
                spawned.insert(layers);
            }
        }
        for element in &self.ui {
            let mut spawned = world.spawn(element.position);
            if let Some(text) = &element.text {
                spawned.insert(text.clone());
            }
            if let Some(rect) = element.rect {
                spawned.insert(rect);
            }
        }
        for light in &self.lights {
            match *light {
                Light::Point(l) => world.spawn(l),
                Light::Directional(l) => world.spawn(l),
                Light::Spot(l) => world.spawn(l),
            };
        }
        world.init_resource::<Meshes>();
        world.init_resource::<Textures>();
        let handles: Vec<TextureHandle> = {
            let mut store = world.resource_mut::<Textures>();
            self.textures.iter().map(|t| store.add(t.clone())).collect()
        };
        // One store entry per distinct mesh: entities that share an `Arc` share a handle.
        let mut shared: HashMap<*const Mesh, MeshHandle> = HashMap::new();
        for entity in &self.entities {
            spawn_entity(world, entity, None, &handles, &mut shared);
        }
    }

    /// Replaces the shading model of every material (the CLI's `--shading`); models
    /// keep theirs (import them with the override instead).
    pub fn override_shading(&mut self, shading: Shading) {
        fn visit(entities: &mut [EntityDescription], shading: Shading) {
            for entity in entities {
                entity.material.shading = shading;
                visit(&mut entity.children, shading);
            }
        }
        visit(&mut self.entities, shading);
    }
}

/// Spawns `entity` (under `parent`), its model and its children, depth first.
fn spawn_entity(
    world: &mut World,
    entity: &EntityDescription,
    parent: Option<Entity>,
    textures: &[TextureHandle],
    shared: &mut HashMap<*const Mesh, MeshHandle>,
) {
    let mut spawned = world.spawn(entity.transform);
    if let Some(parent) = parent {
        spawned.insert(ChildOf(parent));
    }
    if entity.shadowing != crate::Shadowing::BOTH {
        spawned.insert(entity.shadowing);
    }
    if let Some(layers) = entity.layers {
        spawned.insert(layers);
    }
    let id = spawned.id();
    if let Some(mesh) = &entity.mesh {
        let handle = *shared
            .entry(Arc::as_ptr(mesh))
            .or_insert_with(|| world.resource_mut::<Meshes>().add((**mesh).clone()));
        let mut material = entity.material;
        let global = |local: Option<TextureHandle>| {
            local.and_then(|local| textures.get(local.0 as usize).copied())
        };
        material.diffuse_texture = global(material.diffuse_texture);
        material.emissive_texture = global(material.emissive_texture);
        world.entity_mut(id).insert((handle, material));
    }
    if let Some(model) = &entity.model {
        model.spawn_under(world, id, &entity.pose);
        if entity.shadowing != crate::Shadowing::BOTH {
            // A model's meshes are its entity's descendants: the flags cover them.
            let mut stack = vec![id];
            while let Some(e) = stack.pop() {
                if let Some(children) = world.get::<crate::Children>(e) {
                    stack.extend(children.iter());
                }
                world.entity_mut(e).insert(entity.shadowing);
            }
        }
    }
    for child in &entity.children {
        spawn_entity(world, child, Some(id), textures, shared);
    }
}

/// The serde mirror of the file. Kept private: the public [`SceneFile`] only ever holds
/// validated values.
mod raw;
