//! The serde mirror of the scene file: field names, defaults, and nothing else.
//! `validate` turns it into the public, checked `SceneFile`.

use super::*;

mod validate;
mod views;

pub type Rgb = (f32, f32, f32);
pub type Rgba = (f32, f32, f32, f32);

fn v3(t: Rgb) -> Vec3 {
    Vec3::new(t.0, t.1, t.2)
}

fn rgb(v: Vec3) -> Rgb {
    (v.x, v.y, v.z)
}

// Defaults come from the components themselves (`Camera::default`, `Projection::
// default`, `Material::default`): one source for the API and the file.

fn camera() -> Camera {
    Camera::default()
}

fn material() -> Material {
    Material::default()
}

/// `(fov_y_degrees, near, far)` of the default perspective projection.
fn perspective() -> (f32, f32, f32) {
    match Projection::default() {
        Projection::Perspective {
            fov_y_degrees,
            near,
            far,
        } => (fov_y_degrees, near, far),
        Projection::Orthographic { near, far, .. } => (45.0, near, far),
    }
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
    /// Cameras besides `camera` (SPEC §11).
    #[serde(default)]
    cameras: Vec<CameraDesc>,
    #[serde(default)]
    lights: Vec<LightDesc>,
    #[serde(default)]
    entities: Vec<EntityDesc>,
    /// The screen-space layer's elements (SPEC §10).
    #[serde(default)]
    ui: Vec<views::UiDesc>,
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
    #[serde(default = "default_target")]
    target: Rgb,
    #[serde(default = "default_up")]
    up: Rgb,
    #[serde(default = "default_transparency")]
    transparency: TransparencyMode,
    #[serde(default)]
    output: OutputEncoding,
    #[serde(default = "default_msaa")]
    msaa: u32,
    #[serde(default)]
    viewport: Option<views::ViewportDesc>,
    #[serde(default)]
    layers: Option<Vec<u32>>,
}

fn default_msaa() -> u32 {
    camera().msaa
}

fn default_eye() -> Rgb {
    rgb(camera().position)
}
fn default_target() -> Rgb {
    rgb(camera().target)
}
fn default_up() -> Rgb {
    rgb(camera().up)
}
fn default_transparency() -> TransparencyMode {
    camera().transparency
}

impl Default for CameraDesc {
    fn default() -> Self {
        Self {
            projection: ProjectionDesc::default(),
            position: default_eye(),
            target: default_target(),
            up: default_up(),
            transparency: default_transparency(),
            output: OutputEncoding::default(),
            msaa: default_msaa(),
            viewport: None,
            layers: None,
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
    perspective().0
}
fn default_near() -> f32 {
    perspective().1
}
fn default_far() -> f32 {
    perspective().2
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
        #[serde(default)]
        shadows: Option<ShadowDesc>,
    },
    Directional {
        direction: Rgb,
        intensity: Rgb,
        #[serde(default)]
        shadows: Option<ShadowDesc>,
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
        #[serde(default)]
        shadows: Option<ShadowDesc>,
    },
}

/// `shadows: Some((...))` of a light; every field has the default of
/// `ShadowSettings::default()`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShadowDesc {
    #[serde(default = "default_shadow_resolution")]
    pub resolution: u32,
    #[serde(default = "default_shadow_filter")]
    pub filter: ShadowFilterDesc,
    #[serde(default = "default_shadow_cascades")]
    pub cascades: u32,
    #[serde(default = "default_shadow_bias")]
    pub bias: ShadowBiasDesc,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub enum ShadowFilterDesc {
    Hard,
    Pcf(u32),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub enum ShadowBiasDesc {
    Auto,
    Manual { depth: f32, normal: f32 },
}

fn default_shadow_resolution() -> u32 {
    crate::ShadowSettings::default().resolution
}

fn default_shadow_cascades() -> u32 {
    crate::ShadowSettings::default().cascades
}

fn default_shadow_filter() -> ShadowFilterDesc {
    match crate::ShadowSettings::default().filter {
        crate::ShadowFilter::Hard => ShadowFilterDesc::Hard,
        crate::ShadowFilter::Pcf(k) => ShadowFilterDesc::Pcf(k),
    }
}

fn default_shadow_bias() -> ShadowBiasDesc {
    match crate::ShadowSettings::default().bias {
        crate::ShadowBias::Auto => ShadowBiasDesc::Auto,
        crate::ShadowBias::Manual { depth, normal } => ShadowBiasDesc::Manual { depth, normal },
    }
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
    #[serde(default)]
    mesh: Option<MeshDesc>,
    #[serde(default)]
    children: Vec<EntityDesc>,
    #[serde(default)]
    transform: TransformDesc,
    #[serde(default)]
    material: MaterialDesc,
    /// The placed model's pose (`Gltf` meshes only).
    #[serde(default)]
    pose: Option<PoseDesc>,
    #[serde(default = "yes")]
    casts_shadows: bool,
    #[serde(default = "yes")]
    receives_shadows: bool,
    #[serde(default)]
    layers: Option<Vec<u32>>,
}

fn yes() -> bool {
    true
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct PoseDesc {
    animation: Option<String>,
    time: f32,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub enum MeshDesc {
    Gltf(String),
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
        #[serde(default)]
        alphas: Option<Vec<f32>>,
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
    #[serde(default = "default_specular")]
    specular: Rgb,
    #[serde(default)]
    emissive: Rgb,
    #[serde(default = "default_shininess")]
    shininess: f32,
    #[serde(default = "default_shading")]
    shading: Shading,
    #[serde(default = "default_alpha")]
    alpha: f32,
    #[serde(default = "default_alpha_mode")]
    alpha_mode: AlphaMode,
    #[serde(default = "default_two_sided")]
    two_sided: bool,
    #[serde(default = "default_lighting")]
    lighting: LightingDesc,
    #[serde(default = "default_unlit")]
    unlit: bool,
    #[serde(default)]
    diffuse_texture: Option<String>,
    #[serde(default)]
    emissive_texture: Option<String>,
}

fn default_lighting() -> LightingDesc {
    match material().lighting {
        Lighting::Phong => LightingDesc::Phong,
        Lighting::BlinnPhong => LightingDesc::BlinnPhong,
        Lighting::CookTorrance {
            roughness,
            metallic,
        } => LightingDesc::CookTorrance {
            roughness,
            metallic,
        },
    }
}
fn gl_ambient() -> Rgb {
    rgb(material().ambient)
}
fn gl_diffuse() -> Rgb {
    rgb(material().diffuse)
}
fn default_specular() -> Rgb {
    rgb(material().specular)
}
fn default_shininess() -> f32 {
    material().shininess
}
fn default_shading() -> Shading {
    material().shading
}
fn default_alpha() -> f32 {
    material().alpha
}
fn default_alpha_mode() -> AlphaMode {
    material().alpha_mode
}
fn default_two_sided() -> bool {
    material().two_sided
}
fn default_unlit() -> bool {
    material().unlit
}

impl Default for MaterialDesc {
    fn default() -> Self {
        Self {
            ambient: gl_ambient(),
            diffuse: gl_diffuse(),
            specular: default_specular(),
            emissive: (0.0, 0.0, 0.0),
            shininess: default_shininess(),
            shading: default_shading(),
            alpha: default_alpha(),
            alpha_mode: default_alpha_mode(),
            two_sided: default_two_sided(),
            lighting: default_lighting(),
            unlit: default_unlit(),
            diffuse_texture: None,
            emissive_texture: None,
        }
    }
}
