//! # lucent — an entity-component scene engine on bevy_ecs and wgpu
//!
//! This facade re-exports the engine's crates and holds the few helpers every front end
//! needs (writing images safely, loading a scene or the showcase). The `lucent` binary
//! (`src/main.rs`) is the command-line front end built on them.
//!
//! | crate | owns |
//! |---|---|
//! | [`scene`] (`lucent_scene`) | components, meshes, materials, lights, cameras, the RON scene file |
//! | [`render`] (`lucent_render`) | wgpu device, typed pipelines, the render-graph systems, readback |
//! | [`reference`](mod@reference) (`lucent_reference`) | the CPU reference renderer (f64), the yardstick of every GPU image |
//!
//! [`compare`] holds the image metrics (`lucent diff`, the accuracy tests).

#![warn(missing_docs)]

pub use lucent_gltf as gltf;
pub use lucent_reference as reference;
pub use lucent_render as render;
pub use lucent_scene as scene;

pub mod accuracy;
pub mod app;
pub mod bench;
pub mod compare;
pub mod model;
mod output;
pub mod transparency;
pub mod view;
pub use output::{OutputError, require_png, write_png, write_text};

use bevy_ecs::world::World;
use lucent_scene::{SceneError, SceneFile};
use std::path::Path;

/// Loads the scene file at `path`, or the built-in showcase when `path` is `None`.
/// `Gltf("file")` meshes are imported with [`model::GltfImporter`].
pub fn load_scene(path: Option<&Path>) -> Result<SceneFile, SceneError> {
    match path {
        Some(path) => SceneFile::load_with(path, &model::GltfImporter::default()),
        None => lucent_scene::showcase::showcase(),
    }
}

/// A fresh world holding `scene`, posed: the animation players of the models it places
/// have written their first pose and transforms are propagated, so the reference
/// renderer draws what the GPU's first frame does.
pub fn world_from(scene: &SceneFile) -> World {
    let mut world = World::new();
    scene.spawn(&mut world);
    lucent_scene::pose_world(&mut world);
    world
}
