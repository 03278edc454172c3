//! CPU mirrors of the WGSL structs in `shaders/lit.wgsl`, laid out to match byte for byte.

use bytemuck::{Pod, Zeroable};
use glam::{Mat3, Mat4, Vec3};
use lucent_scene::{
    AlphaMode, Attenuation, DirectionalLight, GlobalTransform, Material, PointLight, SpotLight,
    View,
};

#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub(crate) struct FrameUniform {
    pub view_proj: [[f32; 4]; 4],
    pub camera_position: [f32; 4],
    pub camera_forward: [f32; 4],
    pub ambient: [f32; 4],
    /// Point, directional and spot lights, stored in that order in the light buffer;
    /// shadow slots in use.
    pub light_count: [u32; 4],
}

impl FrameUniform {
    pub fn new(view: &View, ambient: Vec3, light_count: [u32; 4]) -> Self {
        Self {
            // Camera-relative: the shaders transform `world − camera position`.
            view_proj: view.view_projection_relative.to_cols_array_2d(),
            camera_position: view
                .position
                .extend(if view.orthographic { 0.0 } else { 1.0 })
                .to_array(),
            camera_forward: view.forward.extend(0.0).to_array(),
            ambient: ambient.extend(0.0).to_array(),
            light_count,
        }
    }
}

impl FrameUniform {
    /// The uniform of a shadow pass: the map's camera-relative `clip` in place of the
    /// camera's, the eye of `view` (positions stay camera-relative), no lights.
    pub fn shadow_pass(clip: &Mat4, view: &View) -> Self {
        Self {
            view_proj: clip.to_cols_array_2d(),
            ..Self::new(view, Vec3::ZERO, [0; 4])
        }
    }
}

/// `position − eye` in f64, rounded once: light positions are camera-relative on the GPU.
fn relative(position: Vec3, eye: Vec3) -> [f32; 4] {
    (position.as_dvec3() - eye.as_dvec3())
        .as_vec3()
        .extend(1.0)
        .to_array()
}

/// One light of any kind; which kind follows from its place in the buffer. Positions are
/// relative to the camera (see `shaders/lit.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub(crate) struct LightUniform {
    pub position: [f32; 4],
    /// Unit direction the light travels along (directional, spot).
    pub direction: [f32; 4],
    pub intensity: [f32; 4],
    /// k_c, k_l, k_q, range (0: none).
    pub attenuation: [f32; 4],
    /// Spot lights: cos(cutoff), exponent, cos(inner cutoff), 1 for glTF's smooth cone.
    pub spot: [f32; 4],
    /// x: the light's shadow slot, −1 without shadows (SPEC §9).
    pub shadow: [f32; 4],
}

/// No shadow slot.
const NO_SHADOW: [f32; 4] = [-1.0, 0.0, 0.0, 0.0];

/// One shadowed light (WGSL `ShadowLight`, lit_shadow.wgsl), by shadow slot.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub(crate) struct ShadowLightData {
    /// First layer, layers, filter radius (texels), kind (0 cascades, 1 perspective,
    /// 2 cube).
    pub layers: [f32; 4],
    /// The cascades' far view depths.
    pub splits: [f32; 4],
    /// Normal offset (texels, manual), depth offset (texels, manual), the maps'
    /// resolution, its share of a layer's side.
    pub bias: [f32; 4],
    /// The light's index in the light buffer, 1 for the automatic bias.
    pub light: [u32; 4],
}

/// One shadow map's view (WGSL `ShadowView`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub(crate) struct ShadowViewData {
    /// Camera-relative position to the map's clip space.
    pub clip: [[f32; 4]; 4],
    /// Unit axis; texel size (orthographic) or at unit distance (perspective).
    pub axis: [f32; 4],
    /// The light's camera-relative position; 1 for a perspective map.
    pub origin: [f32; 4],
}

fn attenuation(a: &Attenuation) -> [f32; 4] {
    [a.constant, a.linear, a.quadratic, a.range.unwrap_or(0.0)]
}

impl LightUniform {
    pub fn point(light: &PointLight, eye: Vec3) -> Self {
        Self {
            position: relative(light.position, eye),
            direction: [0.0; 4],
            intensity: light.intensity.extend(0.0).to_array(),
            attenuation: attenuation(&light.attenuation),
            spot: [0.0; 4],
            shadow: NO_SHADOW,
        }
    }

    pub fn directional(light: &DirectionalLight) -> Self {
        Self {
            position: [0.0; 4],
            direction: light.direction.normalize_or_zero().extend(0.0).to_array(),
            intensity: light.intensity.extend(0.0).to_array(),
            attenuation: attenuation(&Attenuation::NONE),
            spot: [0.0; 4],
            shadow: NO_SHADOW,
        }
    }

    pub fn spot(light: &SpotLight, eye: Vec3) -> Self {
        Self {
            position: relative(light.position, eye),
            direction: light.direction.normalize_or_zero().extend(0.0).to_array(),
            intensity: light.intensity.extend(0.0).to_array(),
            attenuation: attenuation(&light.attenuation),
            spot: [
                light.cutoff_degrees.to_radians().cos(),
                light.exponent,
                light
                    .inner_cutoff_degrees
                    .map_or(1.0, |inner| inner.to_radians().cos()),
                if light.inner_cutoff_degrees.is_some() {
                    1.0
                } else {
                    0.0
                },
            ],
            shadow: NO_SHADOW,
        }
    }
}

/// One drawable entity's placement and its material's slot: element of the instance
/// storage buffer (WGSL `Instance`), 128 bytes.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub(crate) struct InstanceData {
    pub model: [[f32; 4]; 4],
    /// WGSL `mat3x3<f32>`: three columns, each padded to 16 bytes.
    pub normal_matrix: [[f32; 4]; 3],
    /// x: slot in the material buffer; y: first vec4 of the joint matrices in the pose
    /// buffer; z: first vec4 of the morph weights; w: morph target count.
    pub material: [u32; 4],
}

impl InstanceData {
    pub fn new(transform: &GlobalTransform, material_slot: u32, pose: [u32; 3]) -> Self {
        let model: Mat4 = transform.matrix();
        let normal: Mat3 = transform.normal_matrix();
        Self {
            model: model.to_cols_array_2d(),
            normal_matrix: [
                normal.x_axis.extend(0.0).to_array(),
                normal.y_axis.extend(0.0).to_array(),
                normal.z_axis.extend(0.0).to_array(),
            ],
            material: [material_slot, pose[0], pose[1], pose[2]],
        }
    }
}

/// A material's coefficients: element of the material storage buffer (WGSL
/// `MaterialData`), 256 bytes. Entities with equal materials share one slot.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub(crate) struct MaterialData {
    pub ambient: [f32; 4],
    /// rgb: ρ_d; w: the alpha written to the target (1 for opaque materials).
    pub diffuse: [f32; 4],
    /// rgb: ρ_sp; w: shininess.
    pub specular: [f32; 4],
    /// Cook-Torrance roughness, metallic.
    pub pbr: [f32; 4],
    /// rgb: ρ_e; w: the alpha cutoff of `Mask` materials.
    pub emissive: [f32; 4],
    /// Normal scale, occlusion strength, 1 with a normal map, 1 with a
    /// metallic-roughness map.
    pub maps: [f32; 4],
    /// Per texture slot, the two rows of its UV transform; row 0's w is the set.
    pub uv: [[f32; 4]; 10],
}

impl MaterialData {
    pub fn new(material: &Material) -> Self {
        Self {
            ambient: material.ambient.extend(0.0).to_array(),
            // Alpha travels in diffuse.w; opaque materials ignore theirs (SPEC §4).
            diffuse: material
                .diffuse
                .extend(match material.alpha_mode {
                    AlphaMode::Opaque => 1.0,
                    _ => material.alpha,
                })
                .to_array(),
            specular: material.specular.extend(material.shininess).to_array(),
            pbr: {
                let (roughness, metallic) = material.lighting.parameters();
                [roughness, metallic, 0.0, 0.0]
            },
            emissive: material
                .emissive
                .extend(match material.alpha_mode {
                    AlphaMode::Mask(cutoff) => cutoff,
                    _ => 0.0,
                })
                .to_array(),
            maps: {
                let maps = &material.maps;
                let flag = |b: bool| if b { 1.0 } else { 0.0 };
                [
                    maps.normal_scale,
                    maps.occlusion_strength,
                    flag(maps.normal.is_some()),
                    flag(maps.metallic_roughness.is_some()),
                ]
            },
            uv: {
                let mut rows = [[0.0; 4]; 10];
                for (k, t) in material.maps.uv.iter().enumerate() {
                    let [r0, r1] = t.rows();
                    rows[2 * k] = r0.extend(t.set as f32).to_array();
                    rows[2 * k + 1] = r1.extend(0.0).to_array();
                }
                rows
            },
        }
    }

    /// The exact bits, for sharing equal materials (`-0.0` and `0.0` stay distinct,
    /// which only costs a slot).
    pub fn bits(&self) -> [u32; 64] {
        bytemuck::cast(*self)
    }
}

/// One vertex of a deformable mesh (WGSL `DeformVertex`, group 3), 64 bytes.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct DeformVertex {
    pub position: [f32; 4],
    pub normal: [f32; 4],
    /// Joint indices (0 where the weight is 0).
    pub joints: [u32; 4],
    pub weights: [f32; 4],
}

/// Vertex of the indexed stream used by Gouraud and Phong. Meshes without texture
/// coordinates get `(0, 0)`, without colours white, without alphas 1.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct SmoothVertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    pub uv: [f32; 2],
    /// rgb: vertex colour; a: vertex alpha.
    pub tint: [f32; 4],
}

/// The second vertex buffer of `MAPS` pipelines drawing the indexed stream: texture
/// coordinate set 1 and the tangent (zeros where the mesh has none).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct SmoothExtraVertex {
    pub uv1: [f32; 2],
    pub tangent: [f32; 4],
}

/// The second vertex buffer of `MAPS` pipelines drawing the flat stream: texture
/// coordinate set 1 of each de-indexed vertex.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct FlatExtraVertex {
    pub uv1: [f32; 2],
}

/// Vertex of the de-indexed flat stream: its own position and texture coordinate, its
/// triangle's corners in index order, and the colour and alpha of the first corner.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct FlatVertex {
    pub position: [f32; 3],
    pub corners: [[f32; 3]; 3],
    pub uv: [f32; 2],
    pub tint0: [f32; 4],
}
