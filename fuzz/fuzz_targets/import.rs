//! Feeds arbitrary bytes to the glTF importer: it must return an error or a model
//! whose summary and spawn agree, never panic or hang, within the memory bounds of
//! `lucent_gltf::MAX_ELEMENTS` and `MAX_IMPORT_TEXELS`.

#![no_main]

use bevy_ecs::world::World;
use libfuzzer_sys::fuzz_target;
use lucent_gltf::{ImportOptions, Model};
use lucent_scene::{MeshHandle, Meshes};

fuzz_target!(|data: &[u8]| {
    let Ok(model) = Model::from_slice(data, "fuzz.glb", None, &ImportOptions::default()) else {
        return;
    };
    let summary = model.summary();
    let mut world = World::new();
    let spawned = model.spawn(&mut world, None);
    assert_eq!(spawned.entities.len(), summary.entities);
    let meshes = world.resource::<Meshes>();
    for &entity in &spawned.entities {
        if let Some(&handle) = world.entity(entity).get::<MeshHandle>() {
            let mesh = meshes.get(handle).expect("spawned mesh is in the store");
            let vertices = mesh.positions().len();
            assert!(mesh.indices().iter().all(|&i| (i as usize) < vertices));
        }
    }
});
