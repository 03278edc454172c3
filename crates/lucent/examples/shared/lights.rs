//! `examples/lights.ron` — every light kind and lighting model — with an orbit camera
//! (drag with the left button, arrow keys, wheel to zoom).

use lucent::app::{App, OrbitController};
use lucent::scene::{Camera, SceneFile};

/// The scene file of this example: `examples/lights.ron` at the workspace root (found
/// above the crate that compiled this file: the example's, or the tests').
pub fn scene_file() -> std::path::PathBuf {
    let start = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    start
        .ancestors()
        .map(|dir| dir.join("examples/lights.ron"))
        .find(|path| path.exists())
        .unwrap_or_else(|| start.join("examples/lights.ron"))
}

/// Builds the scene into `app`.
pub fn build(app: &mut App) -> Result<(), String> {
    let scene = SceneFile::load(&scene_file()).map_err(|e| e.to_string())?;
    let world = app.world_mut();
    scene.spawn(world);
    let mut cameras = world.query::<(bevy_ecs::entity::Entity, &Camera)>();
    let found: Vec<(bevy_ecs::entity::Entity, Camera)> =
        cameras.iter(world).map(|(e, c)| (e, *c)).collect();
    for (entity, camera) in found {
        world
            .entity_mut(entity)
            .insert(OrbitController::for_camera(&camera));
    }
    Ok(())
}
