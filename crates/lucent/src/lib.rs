//! # lucent — an entity-component scene engine on bevy_ecs and wgpu
//!
//! The crate a game or scene depends on. It re-exports the engine's crates and holds
//! what every front end needs: the game loop and window ([`app`]), glTF files as
//! complete worlds ([`gltf_world`]), loading a scene or the showcase, and writing
//! images safely.
//!
//! | crate | owns |
//! |---|---|
//! | [`scene`] (`lucent_scene`) | components, meshes, materials, lights, cameras, the RON scene file |
//! | [`render`] (`lucent_render`) | wgpu device, typed pipelines, the render-graph systems, readback |
//! | [`reference`](mod@reference) (`lucent_reference`) | the CPU reference renderer (f64), the yardstick of every GPU image |
//! | [`gltf`] (`lucent_gltf`) | glTF 2.0 import into the scene model |
//!
//! The `lucent` command-line tool, the benchmarks and the image metrics live in the
//! separate crate `lucent_cli`, so a game compiles none of them.

#![warn(missing_docs)]

/// bevy_ecs, the version Lucent is built on (with its `debug` feature, so messages name
/// systems): a game needs no bevy_ecs dependency line of its own.
pub use bevy_ecs as ecs;
pub use lucent_gltf as gltf;
pub use lucent_reference as reference;
pub use lucent_render as render;
pub use lucent_scene as scene;
pub use lucent_text as text;

pub mod prelude;

pub mod app;
mod atomic_write;
pub mod gltf_world;
pub use atomic_write::{OutputError, require_png, write_png, write_text};

use bevy_ecs::world::World;
use lucent_scene::{SceneError, SceneFile};
use std::path::Path;

/// Loads the scene file at `path`, or the built-in showcase when `path` is `None`.
/// `Gltf("file")` meshes are imported with [`gltf_world::GltfImporter`].
pub fn load_scene(path: Option<&Path>) -> Result<SceneFile, SceneError> {
    match path {
        Some(path) => SceneFile::load_with(path, &gltf_world::GltfImporter::default()),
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
