//! # lucent_scene — the scene data model
//!
//! Everything a Lucent scene *is*, and nothing about how it is drawn: this crate has no
//! wgpu dependency, so the GPU renderer (`lucent_render`) and the CPU reference renderer
//! (`lucent_reference`) read the very same data.
//!
//! - [`Transform`] (local to the parent), [`GlobalTransform`], [`Material`],
//!   [`MeshHandle`], [`Camera`], [`PointLight`], [`DirectionalLight`], [`SpotLight`] and
//!   [`AnimationPlayer`] are bevy_ecs components, with bevy's [`ChildOf`]/[`Children`]
//!   for the hierarchy; [`Ambient`], [`ClearColor`], the mesh store [`Meshes`] and the
//!   texture store [`Textures`] are resources.
//! - Systems every frame runs first: [`animate`] (players that changed pose their
//!   targets), [`propagate_transforms`] (only changed subtrees), [`update_skins`]
//!   (joint matrices of skeletons that moved), [`update_world_bounds`].
//! - [`deform`]: skinning ([`SkinnedMesh`], [`SkinPose`]) and morph targets
//!   ([`MorphWeights`]) — the data, the maths both renderers follow, posed bounds.
//! - [`Texture`]s carry their colour space, [`Sampler`] and mipmap chain;
//!   [`animation`] holds keyframes and clips.
//! - [`Mesh`] holds validated triangle data; [`primitives`] builds the cube, sphere, plane
//!   and quad with exact normals.
//! - [`scene_file`] is the user-facing RON format ([`SceneFile`]), parsed with precise
//!   errors and spawned into a `World` by [`SceneFile::spawn`].
//! - [`showcase`] is the built-in demo scene.
//!
//! The meaning of every field is fixed by the contract, `docs/SPEC.md` in the repository;
//! this crate stores values, it never evaluates the lighting equation.

#![warn(missing_docs)]

mod aabb;
pub mod animation;
mod assets;
mod bounds;
mod camera;
pub mod deform;
mod hierarchy;
mod light;
mod material;
mod mesh;
mod mesh_store;
mod names;
mod placement;
pub mod primitives;
mod raycast;
pub mod scene_file;
mod shadow;
pub mod shadow_views;
pub mod showcase;
mod slots;
mod surface;
mod tangents;
mod texture;
mod topology;
mod transform;
mod ui;
mod views;
mod visibility;

pub use aabb::{Aabb, Ray};
pub use animation::{AnimationClip, AnimationPlayer, animate, pose_world};
pub use assets::{AssetError, RemovedAssets, remove_mesh, remove_texture, remove_unused_assets};
/// bevy_ecs's parent–child relationship, re-exported: [`ChildOf`] on the child,
/// [`Children`] maintained on the parent.
pub use bevy_ecs::hierarchy::{ChildOf, Children};
pub use bounds::{WorldBounds, update_world_bounds};
pub use camera::{Camera, MAX_PEEL_LAYERS, OutputEncoding, Projection, TransparencyMode, View};
pub use deform::{
    DeformError, MeshSkin, MorphTarget, MorphWeights, SkinPose, SkinnedMesh, update_skins,
};
pub use hierarchy::{
    GlobalTransform, MAX_DEPTH, SceneKeptCurrent, check_placement, compose_world_matrix,
    propagate_transforms,
};
pub use light::{Ambient, Attenuation, ClearColor, DirectionalLight, PointLight, SpotLight};
pub use material::{AlphaMode, Lighting, LightingModel, Material, Shading};
pub use mesh::{Mesh, MeshError};
pub use mesh_store::{MeshHandle, Meshes};
pub use names::entity_label;
pub use placement::{BAD_CAMERA_TRANSFORM, world_camera};
pub use raycast::{RayCast, RayCastSettings, RayHit, ray_cast};
pub use scene_file::{
    CameraDescription, ModelImporter, ModelPose, SceneError, SceneFile, SceneModel, UiElement,
};
pub use shadow::{MAX_SHADOWED_LIGHTS, ShadowBias, ShadowFilter, ShadowSettings, Shadowing};
pub use surface::{SurfaceMaps, TextureSlot, UvTransform};
pub use texture::{
    AddressMode, ColorSpace, Filter, MAX_IMAGE_ALLOC, MAX_IMAGE_SIDE, MipLevel, Sampler, Texture,
    TextureError, TextureHandle, Textures, decode_image, decode_rgba8, image_dimensions,
    linear_to_srgb, srgb_to_linear,
};
pub use transform::Transform;
pub use ui::{
    Anchor, FontHandle, MAX_SCREEN_EXTENT, MAX_TEXT_SIZE, ScreenPosition, Text, TextAlign, UiImage,
    UiRect, image_texel,
};
pub use views::{
    CameraView, CameraViewport, PixelRect, RenderLayers, ViewRect, WorldLabel, camera_count,
    camera_views, frame_views, order_views,
};
pub use visibility::{
    InheritedVisibility, Visibility, is_visible, propagate_visibility, resolve_visibility,
};

/// Re-exported so users of the scene model need no direct glam dependency.
pub use glam;
