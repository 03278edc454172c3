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
//! | material `alpha` / `alpha_mode` / `two_sided` | `1` / `Opaque` / `false` (`alpha_mode: Blend` draws it transparent) |
//! | `camera.transparency` | `SortedBackToFront` (or `Unsorted`, the lecture's fudge) |
//! | `Point(attenuation)`, `Spot(attenuation)` | `(1, 0, 0)`: `(k_c, k_l, k_q)` of `1/(k_c + k_l d + k_q d²)` |
//! | `Spot(exponent)` (`cutoff_degrees` is required, in (0, 90]) | `0` |
//! | material `lighting` | `Phong` (or `BlinnPhong`, `CookTorrance(roughness: 0.5, metallic: 0)`) |
//! | material `unlit` | `false` (`true`: the output is `ρ_d`, no lighting) |
//! | material `diffuse_texture` | none; a path relative to the scene file (PNG, used as linear RGB) |
//! | `Triangles(uvs)`, `Triangles(colors)` | none (the primitives have texture coordinates) |
//! | `Cube(size)` | `1` |
//! | `Sphere(radius, sectors, stacks)` | `1`, `32`, `16` |
//! | `Plane(size)`, `Quad(width, height)` | `1`; `1`, `1` |
//! | `Triangles(normals)` | computed: area-weighted vertex normals |
//! | `Triangles(indices)` | `0, 1, 2, …` (one triangle per three positions) |
//!
//! `rotation_degrees: (x, y, z)` rotates first about the world X axis, then Y, then Z.
//! Unknown fields are errors that name the field and its line. Values are checked when
//! the file is loaded: colours in [0, 1], intensities ≥ 0, finite numbers, non-zero
//! scale, valid meshes and camera.

use crate::{
    AlphaMode, Ambient, Attenuation, Camera, ClearColor, DirectionalLight, Lighting, Material,
    Mesh, MeshError, Meshes, PointLight, Projection, Shading, SpotLight, Texture, TextureHandle,
    Textures, Transform, TransparencyMode, primitives,
};
use bevy_ecs::world::World;
use glam::{Vec3, Vec4};
use serde::Deserialize;
use std::path::Path;
use thiserror::Error;

/// A scene file could not be loaded. Every variant names the file (`origin`).
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum SceneError {
    #[error("{origin}: cannot read the scene file: {source}")]
    Io {
        origin: String,
        source: std::io::Error,
    },
    #[error("{origin}:{line}:{column}: {message}")]
    Parse {
        origin: String,
        line: usize,
        column: usize,
        message: String,
    },
    #[error("{origin}: {field}: {reason}")]
    Invalid {
        origin: String,
        field: String,
        reason: String,
    },
    #[error("{origin}: {field}: {source}")]
    Mesh {
        origin: String,
        field: String,
        source: MeshError,
    },
}

/// A light as written in a scene file.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    Point(PointLight),
    Directional(DirectionalLight),
    Spot(SpotLight),
}

/// One entity of a loaded scene file.
#[derive(Clone, Debug)]
pub struct EntityDescription {
    pub name: Option<String>,
    pub mesh: Mesh,
    pub transform: Transform,
    pub material: Material,
}

/// A loaded and validated scene file; [`SceneFile::spawn`] puts it into a `World`.
#[derive(Clone, Debug)]
pub struct SceneFile {
    pub clear_color: Vec4,
    pub ambient: Vec3,
    pub camera: Camera,
    pub lights: Vec<Light>,
    pub entities: Vec<EntityDescription>,
    /// The images the materials refer to; `TextureHandle(i)` in an entity's material
    /// is `textures[i]` until [`SceneFile::spawn`] moves them into the world's store.
    pub textures: Vec<Texture>,
}

impl SceneFile {
    /// Reads and validates a scene file.
    pub fn load(path: &Path) -> Result<Self, SceneError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            origin: origin.clone(),
            source,
        })?;
        let base = path.parent().unwrap_or(Path::new("."));
        Self::parse_in(&text, &origin, base)
    }

    /// Parses and validates scene text; `origin` names it in errors (a path, say).
    /// Texture paths are relative to the current directory.
    pub fn parse(text: &str, origin: &str) -> Result<Self, SceneError> {
        Self::parse_in(text, origin, Path::new("."))
    }

    /// Parses and validates scene text whose texture paths are relative to `base`.
    pub fn parse_in(text: &str, origin: &str, base: &Path) -> Result<Self, SceneError> {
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
        raw.validate(origin, base)
    }

    /// Spawns the camera, lights and entities into `world` and sets its [`Ambient`] and
    /// [`ClearColor`] resources. Meshes are added to the world's [`Meshes`] store.
    pub fn spawn(&self, world: &mut World) {
        world.insert_resource(Ambient(self.ambient));
        world.insert_resource(ClearColor(self.clear_color));
        world.spawn(self.camera);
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
        for entity in &self.entities {
            let handle = world.resource_mut::<Meshes>().add(entity.mesh.clone());
            let mut material = entity.material;
            material.diffuse_texture = material
                .diffuse_texture
                .and_then(|local| handles.get(local.0 as usize).copied());
            world.spawn((handle, entity.transform, material));
        }
    }

    /// Replaces the shading model of every material (the CLI's `--shading`).
    pub fn override_shading(&mut self, shading: Shading) {
        for entity in &mut self.entities {
            entity.material.shading = shading;
        }
    }
}

/// The serde mirror of the file. Kept private: the public [`SceneFile`] only ever holds
/// validated values.
mod raw {
    use super::*;

    pub type Rgb = (f32, f32, f32);
    pub type Rgba = (f32, f32, f32, f32);

    fn v3(t: Rgb) -> Vec3 {
        Vec3::new(t.0, t.1, t.2)
    }

    #[derive(Deserialize)]
    #[serde(rename = "Scene", deny_unknown_fields)]
    pub struct Scene {
        #[serde(default = "opaque_black")]
        clear_color: Rgba,
        #[serde(default)]
        ambient: Rgb,
        #[serde(default)]
        camera: CameraDesc,
        #[serde(default)]
        lights: Vec<LightDesc>,
        #[serde(default)]
        entities: Vec<EntityDesc>,
    }

    fn opaque_black() -> Rgba {
        (0.0, 0.0, 0.0, 1.0)
    }

    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct CameraDesc {
        #[serde(default)]
        projection: ProjectionDesc,
        #[serde(default = "default_eye")]
        position: Rgb,
        #[serde(default)]
        target: Rgb,
        #[serde(default = "default_up")]
        up: Rgb,
        #[serde(default)]
        transparency: TransparencyMode,
    }

    fn default_eye() -> Rgb {
        (0.0, 0.0, 5.0)
    }
    fn default_up() -> Rgb {
        (0.0, 1.0, 0.0)
    }

    impl Default for CameraDesc {
        fn default() -> Self {
            Self {
                projection: ProjectionDesc::default(),
                position: default_eye(),
                target: (0.0, 0.0, 0.0),
                up: default_up(),
                transparency: TransparencyMode::default(),
            }
        }
    }

    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    pub enum ProjectionDesc {
        Perspective {
            #[serde(default = "default_fov")]
            fov_y_degrees: f32,
            #[serde(default = "default_near")]
            near: f32,
            #[serde(default = "default_far")]
            far: f32,
        },
        Orthographic {
            #[serde(default = "one")]
            height: f32,
            #[serde(default = "default_near")]
            near: f32,
            #[serde(default = "default_far")]
            far: f32,
        },
    }

    fn default_fov() -> f32 {
        45.0
    }
    fn default_near() -> f32 {
        0.1
    }
    fn default_far() -> f32 {
        100.0
    }
    fn one() -> f32 {
        1.0
    }

    impl Default for ProjectionDesc {
        fn default() -> Self {
            ProjectionDesc::Perspective {
                fov_y_degrees: default_fov(),
                near: default_near(),
                far: default_far(),
            }
        }
    }

    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    pub enum LightDesc {
        Point {
            position: Rgb,
            intensity: Rgb,
            #[serde(default = "no_attenuation")]
            attenuation: Rgb,
        },
        Directional {
            direction: Rgb,
            intensity: Rgb,
        },
        Spot {
            position: Rgb,
            direction: Rgb,
            cutoff_degrees: f32,
            #[serde(default)]
            exponent: f32,
            intensity: Rgb,
            #[serde(default = "no_attenuation")]
            attenuation: Rgb,
        },
    }

    fn no_attenuation() -> Rgb {
        (1.0, 0.0, 0.0)
    }

    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    pub enum LightingDesc {
        Phong,
        BlinnPhong,
        CookTorrance {
            #[serde(default = "half")]
            roughness: f32,
            #[serde(default)]
            metallic: f32,
        },
    }

    fn half() -> f32 {
        0.5
    }

    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct EntityDesc {
        #[serde(default)]
        name: Option<String>,
        mesh: MeshDesc,
        #[serde(default)]
        transform: TransformDesc,
        #[serde(default)]
        material: MaterialDesc,
    }

    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    pub enum MeshDesc {
        Cube {
            #[serde(default = "one")]
            size: f32,
        },
        Sphere {
            #[serde(default = "one")]
            radius: f32,
            #[serde(default = "default_sectors")]
            sectors: u32,
            #[serde(default = "default_stacks")]
            stacks: u32,
        },
        Plane {
            #[serde(default = "one")]
            size: f32,
        },
        Quad {
            #[serde(default = "one")]
            width: f32,
            #[serde(default = "one")]
            height: f32,
        },
        Triangles {
            positions: Vec<Rgb>,
            #[serde(default)]
            normals: Option<Vec<Rgb>>,
            #[serde(default)]
            indices: Option<Vec<u32>>,
            #[serde(default)]
            uvs: Option<Vec<(f32, f32)>>,
            #[serde(default)]
            colors: Option<Vec<Rgb>>,
        },
    }

    fn default_sectors() -> u32 {
        32
    }
    fn default_stacks() -> u32 {
        16
    }

    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct TransformDesc {
        #[serde(default)]
        translation: Rgb,
        #[serde(default)]
        rotation_degrees: Rgb,
        #[serde(default = "unit_scale")]
        scale: Rgb,
    }

    fn unit_scale() -> Rgb {
        (1.0, 1.0, 1.0)
    }

    impl Default for TransformDesc {
        fn default() -> Self {
            Self {
                translation: (0.0, 0.0, 0.0),
                rotation_degrees: (0.0, 0.0, 0.0),
                scale: unit_scale(),
            }
        }
    }

    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct MaterialDesc {
        #[serde(default = "gl_ambient")]
        ambient: Rgb,
        #[serde(default = "gl_diffuse")]
        diffuse: Rgb,
        #[serde(default)]
        specular: Rgb,
        #[serde(default)]
        shininess: f32,
        #[serde(default)]
        shading: Shading,
        #[serde(default = "one")]
        alpha: f32,
        #[serde(default)]
        alpha_mode: AlphaMode,
        #[serde(default)]
        two_sided: bool,
        #[serde(default = "phong_lighting")]
        lighting: LightingDesc,
        #[serde(default)]
        unlit: bool,
        #[serde(default)]
        diffuse_texture: Option<String>,
    }

    fn phong_lighting() -> LightingDesc {
        LightingDesc::Phong
    }

    fn gl_ambient() -> Rgb {
        (0.2, 0.2, 0.2)
    }
    fn gl_diffuse() -> Rgb {
        (0.8, 0.8, 0.8)
    }

    impl Default for MaterialDesc {
        fn default() -> Self {
            Self {
                ambient: gl_ambient(),
                diffuse: gl_diffuse(),
                specular: (0.0, 0.0, 0.0),
                shininess: 0.0,
                shading: Shading::default(),
                alpha: 1.0,
                alpha_mode: AlphaMode::default(),
                two_sided: false,
                lighting: LightingDesc::Phong,
                unlit: false,
                diffuse_texture: None,
            }
        }
    }

    /// Collects the checks of one file so each error names its field path.
    struct Checker<'a> {
        origin: &'a str,
        /// Folder that texture paths are relative to.
        base: &'a Path,
        /// Textures loaded so far, by the path written in the file (each loaded once).
        textures: std::cell::RefCell<Vec<(String, Texture)>>,
    }

    impl Checker<'_> {
        fn invalid(&self, field: &str, reason: impl Into<String>) -> SceneError {
            SceneError::Invalid {
                origin: self.origin.to_owned(),
                field: field.to_owned(),
                reason: reason.into(),
            }
        }

        fn finite(&self, field: &str, values: &[f32]) -> Result<(), SceneError> {
            match values.iter().find(|v| !v.is_finite()) {
                Some(v) => Err(self.invalid(field, format!("{v} is not a finite number"))),
                None => Ok(()),
            }
        }

        fn vec3(&self, field: &str, t: Rgb) -> Result<Vec3, SceneError> {
            self.finite(field, &[t.0, t.1, t.2])?;
            Ok(v3(t))
        }

        fn unit_rgb(&self, field: &str, t: Rgb) -> Result<Vec3, SceneError> {
            let v = self.vec3(field, t)?;
            if v.min_element() < 0.0 || v.max_element() > 1.0 {
                return Err(self.invalid(field, format!("{t:?} must lie in [0, 1]")));
            }
            Ok(v)
        }

        fn intensity(&self, field: &str, t: Rgb) -> Result<Vec3, SceneError> {
            let v = self.vec3(field, t)?;
            if v.min_element() < 0.0 {
                return Err(self.invalid(field, format!("{t:?} must not be negative")));
            }
            Ok(v)
        }

        fn mesh(&self, field: &str, result: Result<Mesh, MeshError>) -> Result<Mesh, SceneError> {
            result.map_err(|source| SceneError::Mesh {
                origin: self.origin.to_owned(),
                field: field.to_owned(),
                source,
            })
        }
    }

    impl Scene {
        pub fn validate(self, origin: &str, base: &Path) -> Result<SceneFile, SceneError> {
            let c = Checker {
                origin,
                base,
                textures: Default::default(),
            };
            let cc = self.clear_color;
            c.finite("clear_color", &[cc.0, cc.1, cc.2, cc.3])?;
            let clear_color = Vec4::new(cc.0, cc.1, cc.2, cc.3);
            if clear_color.min_element() < 0.0 || clear_color.max_element() > 1.0 {
                return Err(c.invalid("clear_color", format!("{cc:?} must lie in [0, 1]")));
            }
            let ambient = c.intensity("ambient", self.ambient)?;
            let camera = self.camera.validate(&c)?;
            let lights = self
                .lights
                .into_iter()
                .enumerate()
                .map(|(i, l)| l.validate(&c, &format!("lights[{i}]")))
                .collect::<Result<_, _>>()?;
            let entities = self
                .entities
                .into_iter()
                .enumerate()
                .map(|(i, e)| {
                    let field = match &e.name {
                        Some(name) => format!("entities[{i}] `{name}`"),
                        None => format!("entities[{i}]"),
                    };
                    e.validate(&c, &field)
                })
                .collect::<Result<_, _>>()?;
            Ok(SceneFile {
                clear_color,
                ambient,
                camera,
                lights,
                entities,
                textures: c
                    .textures
                    .into_inner()
                    .into_iter()
                    .map(|(_, t)| t)
                    .collect(),
            })
        }
    }

    impl CameraDesc {
        fn validate(self, c: &Checker) -> Result<Camera, SceneError> {
            let projection = match self.projection {
                ProjectionDesc::Perspective {
                    fov_y_degrees,
                    near,
                    far,
                } => Projection::Perspective {
                    fov_y_degrees,
                    near,
                    far,
                },
                ProjectionDesc::Orthographic { height, near, far } => {
                    Projection::Orthographic { height, near, far }
                }
            };
            let camera = Camera {
                projection,
                position: c.vec3("camera.position", self.position)?,
                target: c.vec3("camera.target", self.target)?,
                up: c.vec3("camera.up", self.up)?,
                transparency: self.transparency,
            };
            camera
                .validate()
                .map_err(|reason| c.invalid("camera", reason))?;
            Ok(camera)
        }
    }

    impl Checker<'_> {
        fn attenuation(&self, field: &str, t: Rgb) -> Result<Attenuation, SceneError> {
            let a = Attenuation {
                constant: t.0,
                linear: t.1,
                quadratic: t.2,
            };
            a.validate().map_err(|reason| self.invalid(field, reason))?;
            Ok(a)
        }

        /// Loads (once per path) the texture at `path`, relative to the scene's folder.
        fn texture(&self, field: &str, path: &str) -> Result<TextureHandle, SceneError> {
            let mut textures = self.textures.borrow_mut();
            if let Some(i) = textures.iter().position(|(p, _)| p == path) {
                return Ok(TextureHandle(i as u32));
            }
            let texture = Texture::load(&self.base.join(path))
                .map_err(|e| self.invalid(field, e.to_string()))?;
            textures.push((path.to_owned(), texture));
            Ok(TextureHandle(textures.len() as u32 - 1))
        }

        fn direction(&self, field: &str, t: Rgb) -> Result<Vec3, SceneError> {
            let direction = self.vec3(field, t)?;
            if direction.length_squared() <= f32::MIN_POSITIVE {
                return Err(self.invalid(field, "must not be zero"));
            }
            Ok(direction)
        }
    }

    impl LightDesc {
        fn validate(self, c: &Checker, field: &str) -> Result<Light, SceneError> {
            let f = |name: &str| format!("{field}.{name}");
            Ok(match self {
                LightDesc::Point {
                    position,
                    intensity,
                    attenuation,
                } => Light::Point(PointLight {
                    position: c.vec3(&f("position"), position)?,
                    intensity: c.intensity(&f("intensity"), intensity)?,
                    attenuation: c.attenuation(&f("attenuation"), attenuation)?,
                }),
                LightDesc::Directional {
                    direction,
                    intensity,
                } => Light::Directional(DirectionalLight {
                    direction: c.direction(&f("direction"), direction)?,
                    intensity: c.intensity(&f("intensity"), intensity)?,
                }),
                LightDesc::Spot {
                    position,
                    direction,
                    cutoff_degrees,
                    exponent,
                    intensity,
                    attenuation,
                } => {
                    c.finite(&f("cutoff_degrees"), &[cutoff_degrees])?;
                    if !(cutoff_degrees > 0.0 && cutoff_degrees <= 90.0) {
                        return Err(c.invalid(
                            &f("cutoff_degrees"),
                            format!("{cutoff_degrees} must lie in (0, 90]"),
                        ));
                    }
                    c.finite(&f("exponent"), &[exponent])?;
                    if exponent < 0.0 {
                        return Err(c.invalid(&f("exponent"), "must not be negative"));
                    }
                    Light::Spot(SpotLight {
                        position: c.vec3(&f("position"), position)?,
                        direction: c.direction(&f("direction"), direction)?,
                        cutoff_degrees,
                        exponent,
                        intensity: c.intensity(&f("intensity"), intensity)?,
                        attenuation: c.attenuation(&f("attenuation"), attenuation)?,
                    })
                }
            })
        }
    }

    impl EntityDesc {
        fn validate(self, c: &Checker, field: &str) -> Result<EntityDescription, SceneError> {
            let mesh_field = format!("{field}.mesh");
            let mesh = self.mesh.build(c, &mesh_field, self.name.as_deref())?;
            let t = self.transform;
            let scale = c.vec3(&format!("{field}.transform.scale"), t.scale)?;
            if scale.abs().min_element() <= f32::MIN_POSITIVE {
                return Err(c.invalid(
                    &format!("{field}.transform.scale"),
                    format!(
                        "{:?} has a zero component (the normal matrix would not exist)",
                        t.scale
                    ),
                ));
            }
            let transform = Transform {
                translation: c.vec3(&format!("{field}.transform.translation"), t.translation)?,
                rotation: Transform::from_euler_degrees(c.vec3(
                    &format!("{field}.transform.rotation_degrees"),
                    t.rotation_degrees,
                )?),
                scale,
            };
            let m = self.material;
            let shininess_field = format!("{field}.material.shininess");
            c.finite(&shininess_field, &[m.shininess])?;
            if m.shininess < 0.0 {
                return Err(c.invalid(&shininess_field, "must not be negative"));
            }
            let alpha_field = format!("{field}.material.alpha");
            c.finite(&alpha_field, &[m.alpha])?;
            if !(0.0..=1.0).contains(&m.alpha) {
                return Err(c.invalid(&alpha_field, format!("{} must lie in [0, 1]", m.alpha)));
            }
            let material = Material {
                ambient: c.unit_rgb(&format!("{field}.material.ambient"), m.ambient)?,
                diffuse: c.unit_rgb(&format!("{field}.material.diffuse"), m.diffuse)?,
                specular: c.unit_rgb(&format!("{field}.material.specular"), m.specular)?,
                shininess: m.shininess,
                shading: m.shading,
                alpha: m.alpha,
                alpha_mode: m.alpha_mode,
                two_sided: m.two_sided,
                lighting: match m.lighting {
                    LightingDesc::Phong => Lighting::Phong,
                    LightingDesc::BlinnPhong => Lighting::BlinnPhong,
                    LightingDesc::CookTorrance {
                        roughness,
                        metallic,
                    } => {
                        let rf = format!("{field}.material.lighting.roughness");
                        let mf = format!("{field}.material.lighting.metallic");
                        c.finite(&rf, &[roughness])?;
                        c.finite(&mf, &[metallic])?;
                        if !(0.01..=1.0).contains(&roughness) {
                            return Err(
                                c.invalid(&rf, format!("{roughness} must lie in [0.01, 1]"))
                            );
                        }
                        if !(0.0..=1.0).contains(&metallic) {
                            return Err(c.invalid(&mf, format!("{metallic} must lie in [0, 1]")));
                        }
                        Lighting::CookTorrance {
                            roughness,
                            metallic,
                        }
                    }
                },
                unlit: m.unlit,
                diffuse_texture: match m.diffuse_texture {
                    None => None,
                    Some(path) => {
                        let texture_field = format!("{field}.material.diffuse_texture");
                        if mesh.uvs().is_none() {
                            return Err(c.invalid(
                                &texture_field,
                                "the mesh has no texture coordinates (give Triangles `uvs`)",
                            ));
                        }
                        Some(c.texture(&texture_field, &path)?)
                    }
                },
            };
            Ok(EntityDescription {
                name: self.name,
                mesh,
                transform,
                material,
            })
        }
    }

    impl MeshDesc {
        fn build(self, c: &Checker, field: &str, name: Option<&str>) -> Result<Mesh, SceneError> {
            let built = match self {
                MeshDesc::Cube { size } => primitives::cube(size),
                MeshDesc::Sphere {
                    radius,
                    sectors,
                    stacks,
                } => primitives::sphere(radius, sectors, stacks),
                MeshDesc::Plane { size } => primitives::plane(size),
                MeshDesc::Quad { width, height } => primitives::quad(width, height),
                MeshDesc::Triangles {
                    positions,
                    normals,
                    indices,
                    uvs,
                    colors,
                } => {
                    let mesh_name = name.unwrap_or(field).to_owned();
                    let positions: Vec<Vec3> = positions.into_iter().map(v3).collect();
                    let indices = indices.unwrap_or_else(|| (0..positions.len() as u32).collect());
                    let mesh = match normals {
                        Some(n) => Mesh::new(
                            mesh_name,
                            positions,
                            n.into_iter().map(v3).collect(),
                            indices,
                        ),
                        None => Mesh::with_computed_normals(mesh_name, positions, indices),
                    };
                    let mesh = match (mesh, uvs) {
                        (Ok(m), Some(uvs)) => m.with_uvs(
                            uvs.into_iter()
                                .map(|(u, v)| glam::Vec2::new(u, v))
                                .collect(),
                        ),
                        (mesh, _) => mesh,
                    };
                    match (mesh, colors) {
                        (Ok(m), Some(colors)) => {
                            m.with_colors(colors.into_iter().map(v3).collect())
                        }
                        (mesh, _) => mesh,
                    }
                }
            };
            c.mesh(field, built)
        }
    }
}
