//! What a game uses, in one import: `use lucent::prelude::*;` — the [`crate::app::App`] and its
//! schedules, time and input, the scene's components and resources, the primitives,
//! glam's vector types, and bevy_ecs's prelude (`Query`, `Res`, `Commands`, `Entity`,
//! `With`, …).

pub use crate::app::{
    App, FixedUpdate, FlyController, Input, Key, MouseButton, OrbitController, PostUpdate,
    PreUpdate, ScreenshotRequest, Startup, Time, Update, WindowSize,
};
pub use crate::gltf::{ImportOptions, Model};
pub use crate::scene::glam::{Mat4, Quat, Vec2, Vec3, Vec4};
pub use crate::scene::{
    Aabb, AlphaMode, Ambient, Anchor, AnimationPlayer, Attenuation, Camera, CameraViewport,
    ChildOf, Children, ClearColor, DirectionalLight, GlobalTransform, Lighting, Material, Mesh,
    MeshHandle, Meshes, MorphWeights, PointLight, Projection, Ray, RayCast, RayCastSettings,
    RayHit, RenderLayers, ScreenPosition, Shading, SkinnedMesh, SpotLight, Text, TextAlign,
    Texture, TextureHandle, Textures, Transform, UiImage, UiRect, ViewRect, Visibility,
    WorldBounds, WorldLabel, primitives,
};
pub use crate::text::Fonts;
pub use bevy_ecs::prelude::*;
