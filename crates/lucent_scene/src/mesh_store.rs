//! The mesh store ([`Meshes`]) and the component naming one of its meshes
//! ([`MeshHandle`]).

use crate::Mesh;
use bevy_ecs::component::Component;
use bevy_ecs::resource::Resource;

/// Which mesh of the [`Meshes`] store an entity draws. Many entities may share one.
/// An entity spawned with a mesh but without a [`crate::Transform`] or a
/// [`crate::Material`] gets the default one (at the origin; OpenGL's default material),
/// so it is drawn rather than silently left out.
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[require(crate::Transform, crate::Material, crate::WorldBounds)]
pub struct MeshHandle(pub u32);

/// The mesh store: meshes are immutable once added and shared by handle, so renderers
/// upload each one once. A mesh can be removed ([`crate::remove_mesh`] refuses one an
/// entity still draws, [`crate::remove_unused_assets`] removes every unused one); its
/// handle is never issued again (the slot keeps an 8-byte tombstone), so nothing that
/// remembered it can mistake another mesh for it.
#[derive(Resource, Default, Debug)]
pub struct Meshes {
    meshes: crate::slots::Slots<Box<Mesh>>,
}

impl Meshes {
    /// Stores `mesh` and returns its handle; handles count up from 0.
    pub fn add(&mut self, mesh: Mesh) -> MeshHandle {
        MeshHandle(self.meshes.push(Box::new(mesh)))
    }

    /// The mesh behind `handle`, or `None` if this store never issued it or it was
    /// removed.
    pub fn get(&self, handle: MeshHandle) -> Option<&Mesh> {
        self.meshes.get(handle.0).map(|m| &**m)
    }

    /// Removes the mesh behind `handle` whether or not an entity still draws it (such
    /// an entity is then reported as drawing an unknown mesh); see
    /// [`crate::remove_mesh`] for the checked removal.
    pub fn remove(&mut self, handle: MeshHandle) -> Option<Mesh> {
        self.meshes.remove(handle.0).map(|m| *m)
    }

    /// Every stored mesh with its handle.
    pub fn iter(&self) -> impl Iterator<Item = (MeshHandle, &Mesh)> {
        self.meshes.iter().map(|(i, m)| (MeshHandle(i), &**m))
    }

    /// How many meshes were ever removed: renderers free their copies when it changes.
    pub fn removals(&self) -> u64 {
        self.meshes.removals()
    }

    /// Number of meshes stored.
    pub fn len(&self) -> usize {
        self.meshes.len()
    }

    /// Whether no mesh is stored.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}
