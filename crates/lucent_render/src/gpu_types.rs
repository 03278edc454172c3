//! CPU mirrors of the WGSL structs in `shaders/lit.wgsl`, laid out to match byte for byte.

use bytemuck::{Pod, Zeroable};
use glam::{Mat3, Mat4, Vec3};
use lucent_scene::{DirectionalLight, Material, PointLight, Transform, View};

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct FrameUniform {
    pub view_proj: [[f32; 4]; 4],
    pub camera_position: [f32; 4],
    pub camera_forward: [f32; 4],
    pub ambient: [f32; 4],
    pub light_count: [u32; 4],
}

impl FrameUniform {
    pub fn new(view: &View, ambient: Vec3, light_count: u32) -> Self {
        Self {
            view_proj: view.view_projection.to_cols_array_2d(),
            camera_position: view
                .position
                .extend(if view.orthographic { 0.0 } else { 1.0 })
                .to_array(),
            camera_forward: view.forward.extend(0.0).to_array(),
            ambient: ambient.extend(0.0).to_array(),
            light_count: [light_count, 0, 0, 0],
        }
    }
}

pub(crate) const LIGHT_POINT: u32 = 0;
pub(crate) const LIGHT_DIRECTIONAL: u32 = 1;

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct LightUniform {
    pub position: [f32; 4],
    pub direction: [f32; 4],
    pub intensity: [f32; 4],
    pub attenuation: [f32; 4],
    pub kind: [u32; 4],
}

impl LightUniform {
    pub fn point(light: &PointLight) -> Self {
        Self {
            position: light.position.extend(1.0).to_array(),
            direction: [0.0; 4],
            intensity: light.intensity.extend(0.0).to_array(),
            attenuation: [1.0, 0.0, 0.0, 0.0],
            kind: [LIGHT_POINT, 0, 0, 0],
        }
    }

    pub fn directional(light: &DirectionalLight) -> Self {
        Self {
            position: [0.0; 4],
            direction: light.direction.normalize_or_zero().extend(0.0).to_array(),
            intensity: light.intensity.extend(0.0).to_array(),
            attenuation: [1.0, 0.0, 0.0, 0.0],
            kind: [LIGHT_DIRECTIONAL, 0, 0, 0],
        }
    }
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct ObjectUniform {
    pub model: [[f32; 4]; 4],
    /// WGSL `mat3x3<f32>`: three columns, each padded to 16 bytes.
    pub normal_matrix: [[f32; 4]; 3],
    pub ambient: [f32; 4],
    pub diffuse: [f32; 4],
    pub specular: [f32; 4],
}

impl ObjectUniform {
    pub fn new(transform: &Transform, material: &Material) -> Self {
        let model: Mat4 = transform.matrix();
        let normal: Mat3 = transform.normal_matrix();
        Self {
            model: model.to_cols_array_2d(),
            normal_matrix: [
                normal.x_axis.extend(0.0).to_array(),
                normal.y_axis.extend(0.0).to_array(),
                normal.z_axis.extend(0.0).to_array(),
            ],
            ambient: material.ambient.extend(0.0).to_array(),
            // Alpha travels in diffuse.w; opaque materials ignore theirs (SPEC §4).
            diffuse: material
                .diffuse
                .extend(if material.is_blended() {
                    material.alpha
                } else {
                    1.0
                })
                .to_array(),
            specular: material.specular.extend(material.shininess).to_array(),
        }
    }
}

/// Vertex of the indexed stream used by Gouraud and Phong.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct SmoothVertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
}

/// Vertex of the de-indexed flat stream: its own position and its triangle's corners.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct FlatVertex {
    pub position: [f32; 3],
    pub corners: [[f32; 3]; 3],
}
