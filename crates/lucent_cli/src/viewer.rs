//! `lucent view SCENE.ron|MODEL.gltf`: an interactive viewer on [`lucent::app::App`].
//!
//! An orbit camera ([`OrbitController`]: drag, arrow keys, wheel); 1 / 2 / 3 switch
//! every material to flat, Gouraud or Phong shading (0 back to the file's); T cycles
//! the transparency modes; the window title shows the mode and the frame statistics;
//! F12 writes the next frame to `lucent-view-N.png`.
//! The file is checked for changes twice a second: a changed file is loaded again
//! (scene files, with their textures and glTF models, or a glTF model), and a file
//! that fails to load leaves the last good scene on screen with the error in the title
//! and on stderr.

use bevy_ecs::prelude::*;
use lucent::app::{App, Input, Key, OrbitController, Time, Update, WindowStatus};
use lucent::scene::{Camera, Material, Shading, TransparencyMode};
use std::path::{Path, PathBuf};
use std::time::SystemTime;

/// Seconds between two looks at the file's modification time.
pub const POLL_SECONDS: f64 = 0.5;

/// What the viewer shows and remembers.
#[derive(Resource, Clone, Debug)]
pub struct Viewer {
    /// The file shown.
    pub path: PathBuf,
    /// Its modification time when last loaded (or tried).
    pub modified: Option<SystemTime>,
    /// The shading forced on every material (`None`: the file's).
    pub shading: Option<Shading>,
    /// The camera's transparency mode.
    pub transparency: TransparencyMode,
    /// The last load error, while the file stays broken.
    pub error: Option<String>,
    /// Loads done (the first included).
    pub loads: u32,
    last_poll: f64,
}

fn modified(path: &Path) -> Option<SystemTime> {
    std::fs::metadata(path).and_then(|m| m.modified()).ok()
}

fn is_gltf(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"))
}

/// What a load read: a scene file, parsed (spawned from the value, so the file is read
/// once), or a glTF model that imported (spawned by reading it again, as `lucent
/// render` frames and lights it; a file changing between the two reads fails the
/// second, leaving the viewer without a scene until the next save).
enum Loaded {
    Scene(Box<lucent::scene::SceneFile>),
    Model,
}

fn read(path: &Path) -> Result<Loaded, String> {
    if is_gltf(path) {
        lucent::gltf::Model::load(path, &Default::default()).map_err(|e| e.to_string())?;
        Ok(Loaded::Model)
    } else {
        lucent::load_scene(Some(path))
            .map(|scene| Loaded::Scene(Box::new(scene)))
            .map_err(|e| e.to_string())
    }
}

fn spawn(loaded: Loaded, path: &Path, world: &mut World) -> Result<(), String> {
    match loaded {
        Loaded::Scene(scene) => {
            scene.spawn(world);
            Ok(())
        }
        Loaded::Model => lucent::gltf_world::model_world_framed(
            path,
            &Default::default(),
            &lucent::gltf_world::Pose::default(),
            &world
                .get_resource::<ViewFraming>()
                .map(|f| f.0)
                .unwrap_or_default(),
            world,
        )
        .map(|_| ())
        .map_err(|e| e.to_string()),
    }
}

/// The entities the viewer spawned from the file (the world's other entities — its
/// resources among them — are not the scene's).
#[derive(Resource, Default)]
struct SceneEntities(Vec<Entity>);

/// Replaces the entities loaded from the file with those of `path`, keeping the
/// world's resources and the orbit camera's view, and removes the meshes and textures
/// no entity uses any more (`lucent_scene::remove_unused_assets`; the renderer frees
/// their GPU copies at the next frame), so a long editing session keeps its memory
/// flat. Resources a file sets (ambient, clear colour) keep the last value set. A file
/// that fails to load changes nothing.
pub fn reload(app_world: &mut World, path: &Path) -> Result<(), String> {
    // Read first, so a bad file changes nothing.
    let loaded = read(path)?;
    // Commands queued by earlier spawns (hooks) apply first.
    app_world.flush();
    let old = app_world
        .remove_resource::<SceneEntities>()
        .unwrap_or_default();
    // The views the user orbited to, one per camera in spawn order.
    let views: Vec<OrbitController> = old
        .0
        .iter()
        .filter_map(|&e| app_world.get::<OrbitController>(e).copied())
        .collect();
    for entity in old.0 {
        // Children go with their parents; skip what is gone already.
        if app_world.get_entity(entity).is_ok() {
            app_world.despawn(entity);
            // Hooks (children despawned with their parent) run now, not later.
            app_world.flush();
        }
    }
    let before: std::collections::HashSet<Entity> =
        app_world.iter_entities().map(|e| e.id()).collect();
    spawn(loaded, path, app_world)?;
    app_world.flush();
    // The scene's entities: placed ones, cameras and lights (resources inserted by the
    // load are entities too, and must stay).
    let spawned: Vec<Entity> = app_world
        .iter_entities()
        .filter(|e| {
            e.contains::<lucent::scene::Transform>()
                || e.contains::<Camera>()
                || e.contains::<lucent::scene::ScreenPosition>()
                || e.contains::<lucent::scene::PointLight>()
                || e.contains::<lucent::scene::SpotLight>()
                || e.contains::<lucent::scene::DirectionalLight>()
        })
        .map(|e| e.id())
        .filter(|e| !before.contains(e))
        .collect();
    let mut spawned = spawned;
    let cameras: Vec<Entity> = app_world
        .query_filtered::<Entity, With<Camera>>()
        .iter(app_world)
        .collect();
    for (k, entity) in cameras.into_iter().enumerate() {
        // A model's camera lives in its node's frame; the viewer orbits in world space,
        // so the camera moves to an entity of its own, placed where the node put it,
        // with its viewport and layers (several cameras: SPEC §11).
        let Some(camera) = lucent::scene::world_camera(app_world, entity) else {
            continue;
        };
        let mut old = app_world.entity_mut(entity);
        old.remove::<Camera>();
        let viewport = old.take::<lucent::scene::CameraViewport>();
        let layers = old.take::<lucent::scene::RenderLayers>();
        // The view the user orbited to survives a save.
        let orbit = views
            .get(k)
            .copied()
            .unwrap_or_else(|| OrbitController::for_camera(&camera));
        let mut moved = app_world.spawn((camera, orbit));
        if let Some(viewport) = viewport {
            moved.insert(viewport);
        }
        if let Some(layers) = layers {
            moved.insert(layers);
        }
        spawned.push(moved.id());
    }
    app_world.insert_resource(SceneEntities(spawned));
    lucent::scene::remove_unused_assets(app_world);
    Ok(())
}

/// How a glTF model without a camera is framed (as `lucent render` frames it).
#[derive(Resource, Clone, Copy, Debug, Default)]
pub struct ViewFraming(pub lucent::gltf::Framing);

/// An app showing `path` with the viewer's systems; fails when the file cannot be
/// loaded the first time.
pub fn viewer(path: &Path) -> Result<App, String> {
    viewer_framed(path, lucent::gltf::Framing::default())
}

/// [`viewer`] with a model without a camera framed by `framing` (on every load).
pub fn viewer_framed(path: &Path, framing: lucent::gltf::Framing) -> Result<App, String> {
    let mut app = App::new();
    app.set_title(format!("lucent view {}", path.display()))
        .set_title_statistics(true);
    app.world_mut().insert_resource(ViewFraming(framing));
    reload(app.world_mut(), path)?;
    let transparency = {
        let world = app.world_mut();
        world
            .query::<&Camera>()
            .iter(world)
            .next()
            .map(|c| c.transparency)
            .unwrap_or_default()
    };
    app.world_mut().insert_resource(Viewer {
        path: path.to_owned(),
        modified: modified(path),
        shading: None,
        transparency,
        error: None,
        loads: 1,
        last_poll: 0.0,
    });
    // The file and the mode on screen too (SPEC §10), in the bottom-left corner.
    app.world_mut().spawn((
        lucent::scene::Text::new("").with_size(14.0),
        lucent::scene::ScreenPosition::new(
            lucent::scene::Anchor::BottomLeft,
            lucent::scene::glam::Vec2::new(8.0, -6.0),
        ),
        StatusLabel,
    ));
    show_status(app.world_mut(), status(transparency, None, None));
    app.add_systems(Update, (watch, keys).chain());
    Ok(app)
}

/// The text entity that shows the file and the mode.
#[derive(Component)]
pub struct StatusLabel;

/// Shows `status` in the window's title and, with the file's name, in the label.
fn show_status(world: &mut World, status: String) {
    let name = world
        .get_resource::<Viewer>()
        .and_then(|v| v.path.file_name().map(|n| n.to_string_lossy().into_owned()))
        .unwrap_or_default();
    let says = format!("{name} — {status}");
    for mut text in world
        .query_filtered::<&mut lucent::scene::Text, With<StatusLabel>>()
        .iter_mut(world)
    {
        if text.text != says {
            text.text = says.clone();
        }
    }
    match world.get_resource_mut::<WindowStatus>() {
        Some(mut current) => current.0 = status,
        None => world.insert_resource(WindowStatus(status)),
    }
}

fn status(mode: TransparencyMode, shading: Option<Shading>, error: Option<&str>) -> String {
    let shading = shading.map_or("file's shading", |s| s.name());
    match error {
        Some(e) => format!(
            "{shading}, {} — ERROR: {e}",
            crate::transparency::mode_name(mode)
        ),
        None => format!("{shading}, {}", crate::transparency::mode_name(mode)),
    }
}

/// Reloads the file when it changed (at most every [`POLL_SECONDS`]).
pub fn watch(world: &mut World) {
    let elapsed = world.resource::<Time>().elapsed();
    let due = {
        let viewer = world.resource::<Viewer>();
        elapsed - viewer.last_poll >= POLL_SECONDS || viewer.last_poll == 0.0
    };
    if !due {
        return;
    }
    let path = world.resource::<Viewer>().path.clone();
    let now = modified(&path);
    let changed = {
        let mut viewer = world.resource_mut::<Viewer>();
        viewer.last_poll = elapsed.max(f64::MIN_POSITIVE);
        now != viewer.modified
    };
    if !changed {
        return;
    }
    let result = reload(world, &path);
    let (shading, transparency) = {
        let mut viewer = world.resource_mut::<Viewer>();
        viewer.modified = now;
        viewer.loads += 1;
        match &result {
            Ok(()) => viewer.error = None,
            Err(e) => {
                eprintln!("lucent view: {e} (showing the last good scene)");
                viewer.error = Some(e.clone());
            }
        }
        (viewer.shading, viewer.transparency)
    };
    if result.is_ok() {
        apply(world, shading, transparency);
    }
    let error = world.resource::<Viewer>().error.clone();
    show_status(world, status(transparency, shading, error.as_deref()));
}

/// Forces `shading` (when set) on every material and `transparency` on the camera.
fn apply(world: &mut World, shading: Option<Shading>, transparency: TransparencyMode) {
    if let Some(shading) = shading {
        for mut material in world.query::<&mut Material>().iter_mut(world) {
            if material.shading != shading {
                material.shading = shading;
            }
        }
    }
    for mut camera in world.query::<&mut Camera>().iter_mut(world) {
        // A multisampled camera (a reloaded file may say so) keeps a sorting mode.
        let allowed = camera.msaa == 1
            || !matches!(
                transparency,
                TransparencyMode::DepthPeeling { .. } | TransparencyMode::WeightedBlended
            );
        if allowed && camera.transparency != transparency {
            camera.transparency = transparency;
        }
    }
}

/// The mode after `mode` in T's cycle; without the order-independent modes when the
/// camera is multisampled (they refuse it).
pub fn next_mode(mode: TransparencyMode, multisampled: bool) -> TransparencyMode {
    let next = match mode {
        TransparencyMode::SortedBackToFront => TransparencyMode::Unsorted,
        TransparencyMode::Unsorted => TransparencyMode::SortedTriangles,
        TransparencyMode::SortedTriangles if multisampled => TransparencyMode::SortedBackToFront,
        TransparencyMode::SortedTriangles => TransparencyMode::DepthPeeling { layers: 4 },
        TransparencyMode::DepthPeeling { .. } => TransparencyMode::WeightedBlended,
        TransparencyMode::WeightedBlended => TransparencyMode::SortedBackToFront,
    };
    if multisampled
        && matches!(
            next,
            TransparencyMode::DepthPeeling { .. } | TransparencyMode::WeightedBlended
        )
    {
        TransparencyMode::SortedBackToFront
    } else {
        next
    }
}

/// 1 / 2 / 3: flat, Gouraud, Phong; 0: the file's (reloads it); T: the next
/// transparency mode.
pub fn keys(world: &mut World) {
    let input = world.resource::<Input>();
    let pressed = |key| input.just_pressed(key);
    let shading_key = [
        (Key::Digit1, Shading::Flat),
        (Key::Digit2, Shading::Gouraud),
        (Key::Digit3, Shading::Phong),
    ]
    .into_iter()
    .rev()
    .find(|&(key, _)| pressed(key))
    .map(|(_, s)| s);
    let (cycle, restore) = (pressed(Key::T), pressed(Key::Digit0));
    if pressed(Key::F12) {
        // F12: the next frame to `lucent-view-N.png` in the working folder.
        let n = (1..)
            .find(|n| !Path::new(&format!("lucent-view-{n}.png")).exists())
            .unwrap_or(1);
        let path = PathBuf::from(format!("lucent-view-{n}.png"));
        eprintln!("lucent view: F12: the next frame to {}", path.display());
        world.insert_resource(lucent::app::ScreenshotRequest(path));
    }
    if shading_key.is_none() && !cycle && !restore {
        return;
    }
    let (mut shading, mut transparency) = {
        let v = world.resource::<Viewer>();
        (v.shading, v.transparency)
    };
    if shading_key.is_some() {
        shading = shading_key;
    }
    if cycle {
        // The order-independent modes refuse a multisampled camera: skipped for one.
        let multisampled = world.query::<&Camera>().iter(world).any(|c| c.msaa > 1);
        transparency = next_mode(transparency, multisampled);
    }
    if restore {
        shading = None;
        // The file's materials back: load it again.
        let path = world.resource::<Viewer>().path.clone();
        if let Err(e) = reload(world, &path) {
            world.resource_mut::<Viewer>().error = Some(e);
        }
    }
    {
        let mut viewer = world.resource_mut::<Viewer>();
        viewer.shading = shading;
        viewer.transparency = transparency;
    }
    apply(world, shading, transparency);
    let error = world.resource::<Viewer>().error.clone();
    show_status(world, status(transparency, shading, error.as_deref()));
}
