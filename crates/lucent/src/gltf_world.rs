//! glTF models as things to render: a model file becomes a complete world (framed by a
//! camera and lit when the file has neither), and scene files place models with
//! `mesh: Gltf("file")` through [`GltfImporter`].

use bevy_ecs::entity::Entity;
use bevy_ecs::query::With;
use bevy_ecs::world::World;
use glam::Vec3;
use lucent_gltf::{Framing, GltfError, ImportOptions, Model};
use lucent_scene::{
    Ambient, Camera, ClearColor, DirectionalLight, Lighting, LightingModel, Material,
    ModelImporter, ModelPose, OutputEncoding, SceneModel,
};
use std::path::Path;
use std::sync::Arc;

/// Whether `path` names a glTF model (`.gltf` or `.glb`, any case).
pub fn is_model(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"))
}

/// Which animation [`model_world`] poses, and when.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Pose {
    /// The animation's name or index (default: the first).
    pub animation: Option<String>,
    /// Seconds into it (default 0).
    pub time: f32,
}

/// What [`model_world`] added so the model renders.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ModelWorld {
    /// The import's warnings (skipped primitives, ignored textures …).
    pub warnings: Vec<String>,
    /// The file had no camera: one frames the model's bounds
    /// ([`lucent_gltf::frame_camera_with`]).
    pub framed: bool,
    /// The file had no light: [`DEFAULT_AMBIENT`] and a directional light over the
    /// camera's shoulder were added.
    pub default_light: bool,
}

/// Ambient intensity added to models without lights.
pub const DEFAULT_AMBIENT: f32 = 0.25;
/// Background of model renders: a dark neutral grey (linear), so dark models show.
pub const MODEL_CLEAR: [f32; 4] = [0.02, 0.02, 0.025, 1.0];

/// Why [`model_world`] failed.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// The file could not be imported.
    #[error(transparent)]
    Import(#[from] GltfError),
    /// `--animation` names no animation of the file.
    #[error("{file}: no animation `{name}` (the file has {count})")]
    NoAnimation {
        /// The file.
        file: String,
        /// The name or index asked for.
        name: String,
        /// How many animations the file has.
        count: usize,
    },
    /// The pose time is not a finite number.
    #[error("animation time {0} is not a finite number of seconds")]
    BadTime(f32),
}

/// The index of `pose`'s animation in `model` (`None`: the model has none and none was
/// asked for).
pub fn pose_index(model: &Model, file: &Path, pose: &Pose) -> Result<Option<usize>, ModelError> {
    if !pose.time.is_finite() {
        return Err(ModelError::BadTime(pose.time));
    }
    match &pose.animation {
        None if model.animations().is_empty() && pose.time != 0.0 => Err(ModelError::NoAnimation {
            file: file.display().to_string(),
            name: "0".into(),
            count: 0,
        }),
        None => Ok((!model.animations().is_empty()).then_some(0)),
        Some(name) => model
            .find_animation(name)
            .map(Some)
            .ok_or_else(|| ModelError::NoAnimation {
                file: file.display().to_string(),
                name: name.clone(),
                count: model.animations().len(),
            }),
    }
}

/// Imports the model at `path` into `world` as a complete scene: its nodes posed by
/// `pose` (the first animation at 0 s by default; the player stays on the model's
/// root entity), its first camera (or a camera framing its posed bounds), its lights
/// (or [`DEFAULT_AMBIENT`] plus a directional light of intensity 1 shining from behind
/// and above the camera), a dark background, and the camera's output sRGB-encoded
/// (glTF colours are linear and meant for an sRGB display). The world's transforms
/// are propagated, so the reference renderer sees the same pose as the GPU.
pub fn model_world(
    path: &Path,
    options: &ImportOptions,
    pose: &Pose,
    world: &mut World,
) -> Result<ModelWorld, ModelError> {
    model_world_framed(path, options, pose, &Framing::default(), world)
}

/// [`model_world`] with the framing camera (of a model without one) looking from
/// `framing`'s direction at an image of its aspect ([`lucent_gltf::frame_camera_with`]).
pub fn model_world_framed(
    path: &Path,
    options: &ImportOptions,
    pose: &Pose,
    framing: &Framing,
    world: &mut World,
) -> Result<ModelWorld, ModelError> {
    let model = Model::load(path, options)?;
    let animation = pose_index(&model, path, pose)?;
    let spawned = model.spawn(world, None);
    let mut bounds = model.summary().bounds;
    if let Some(index) = animation
        && let Some(mut player) = model.player(index, &spawned)
    {
        player.seek(pose.time);
        // The clip time the player samples (looped): frame what it shows.
        bounds = model
            .posed(index, player.sample_time())
            .and_then(|m| m.summary().bounds);
        world.entity_mut(spawned.root).insert(player);
    }
    lucent_scene::pose_world(world);
    let mut report = ModelWorld {
        warnings: model.warnings().to_vec(),
        ..ModelWorld::default()
    };
    if spawned.cameras == 0 {
        let camera = match bounds {
            Some(bounds) => lucent_gltf::frame_camera_with(&bounds, framing),
            None => Camera::default(),
        };
        world.spawn(camera);
        report.framed = true;
    }
    for mut camera in world.query::<&mut Camera>().iter_mut(world) {
        camera.output = OutputEncoding::Srgb;
    }
    if spawned.lights == 0 {
        // The camera as it sees the model: in world space (a model's camera is in its
        // node's frame).
        let camera = world
            .query_filtered::<Entity, With<Camera>>()
            .single(world)
            .ok()
            .and_then(|entity| lucent_scene::world_camera(world, entity))
            .unwrap_or_default();
        let forward = (camera.target - camera.position).normalize_or_zero();
        let right = forward.cross(camera.up).normalize_or_zero();
        let up = right.cross(forward);
        let direction = (forward - 0.6 * up - 0.4 * right).normalize_or(Vec3::NEG_Y);
        world.spawn(DirectionalLight {
            shadows: None,
            direction,
            intensity: Vec3::ONE,
        });
        world.insert_resource(Ambient(Vec3::splat(DEFAULT_AMBIENT)));
        report.default_light = true;
    }
    world.insert_resource(ClearColor(glam::Vec4::from_array(MODEL_CLEAR)));
    Ok(report)
}

/// Replaces the reflection model of every material in `world` (the CLI's
/// `--lighting`). Cook-Torrance takes the roughness whose Blinn-Phong exponent is the
/// material's shininess (the inverse of [`lucent_gltf::roughness_to_shininess`]:
/// `α = √(2 / (f + 2))`, roughness `√α`, clamped to [0.01, 1]) and metallic 0.
pub fn override_lighting(world: &mut World, model: LightingModel) {
    for mut material in world.query::<&mut Material>().iter_mut(world) {
        material.lighting = match model {
            LightingModel::Phong => Lighting::Phong,
            LightingModel::BlinnPhong => Lighting::BlinnPhong,
            LightingModel::CookTorrance => match material.lighting {
                keep @ Lighting::CookTorrance { .. } => keep,
                _ => Lighting::CookTorrance {
                    roughness: (2.0 / (material.shininess.max(0.0) + 2.0))
                        .sqrt()
                        .sqrt()
                        .clamp(0.01, 1.0),
                    metallic: 0.0,
                },
            },
        };
    }
}

/// Imports the `Gltf("file")` meshes of scene files with `lucent_gltf`.
#[derive(Clone, Debug, Default)]
pub struct GltfImporter {
    /// How models are converted.
    pub options: ImportOptions,
}

/// A model placed by a scene file, and the file it came from (for its warnings).
#[derive(Debug)]
struct PlacedModel {
    model: Model,
    file: String,
}

impl SceneModel for PlacedModel {
    fn spawn_under(&self, world: &mut World, parent: bevy_ecs::entity::Entity, pose: &ModelPose) {
        let spawned = self.model.spawn(world, Some(parent));
        // The scene has its own camera; a model's would make two.
        for entity in spawned.entities.iter().copied() {
            world.entity_mut(entity).remove::<Camera>();
        }
        // The player `spawn` made plays animation 0 from 0 s; another pose replaces it
        // (checked by `check_pose` when the scene was loaded).
        if *pose != ModelPose::default()
            && let Ok(Some(index)) = pose_index(&self.model, Path::new(&self.file), &as_pose(pose))
            && let Some(mut player) = self.model.player(index, &spawned)
        {
            player.seek(pose.time);
            world.entity_mut(spawned.root).insert(player);
        }
    }

    fn check_pose(&self, pose: &ModelPose) -> Result<(), String> {
        pose_index(&self.model, Path::new(&self.file), &as_pose(pose))
            .map(|_| ())
            .map_err(|e| e.to_string())
    }

    fn warnings(&self) -> Vec<String> {
        self.model
            .warnings()
            .iter()
            .map(|w| format!("{}: {w}", self.file))
            .collect()
    }
}

fn as_pose(pose: &ModelPose) -> Pose {
    Pose {
        animation: pose.animation.clone(),
        time: pose.time,
    }
}

impl ModelImporter for GltfImporter {
    fn import(&self, path: &Path) -> Result<Arc<dyn SceneModel>, String> {
        Model::load(path, &self.options)
            .map(|model| {
                Arc::new(PlacedModel {
                    model,
                    file: path.display().to_string(),
                }) as Arc<dyn SceneModel>
            })
            .map_err(|e| e.to_string())
    }
}
