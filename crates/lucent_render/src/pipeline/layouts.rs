//! The bind-group and pipeline layouts every lit pipeline shares.
//!
//! ```text
//! group 0  frame      frame uniform, lights, shadow maps, their comparison sampler,
//!                     the shadowed lights, the maps' views, the transmittance maps
//!                     and the nearest translucent caster's depth (the shadow pass: its
//!                     own group 0 of the map's frame uniform only)
//! group 1  instances  instance data, materials, draw list, poses
//! group 2  textures   diffuse, emissive, normal, metallic-roughness and occlusion
//!                     textures, each with its sampler
//! group 3  deform     a mesh's deformation data (deformed pipelines only)
//! group 4  peel       the opaque depth and the previous layer (depth peeling's depth draws)
//! ```

/// A read-only storage buffer entry.
fn storage(binding: u32, visibility: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only: true },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// A 2D float texture read by the fragment stage.
pub(crate) fn texture(binding: u32, filterable: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    }
}

/// A bind-group layout of `entries`.
pub(crate) fn layout(
    device: &wgpu::Device,
    label: &str,
    entries: &[wgpu::BindGroupLayoutEntry],
) -> wgpu::BindGroupLayout {
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(label),
        entries,
    })
}

/// A bind group of `layout` whose binding i is the whole of `buffers[i]` (the
/// instance, deformation and shadow-pass frame groups).
pub(crate) fn buffer_group(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::BindGroupLayout,
    buffers: &[&wgpu::Buffer],
) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry> = buffers
        .iter()
        .enumerate()
        .map(|(i, b)| wgpu::BindGroupEntry {
            binding: i as u32,
            resource: b.as_entire_binding(),
        })
        .collect();
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(label),
        layout,
        entries: &entries,
    })
}

/// The layouts of groups 0–4 (see the module docs).
pub(crate) struct BindGroupLayouts {
    pub frame: wgpu::BindGroupLayout,
    pub instance: wgpu::BindGroupLayout,
    pub texture: wgpu::BindGroupLayout,
    /// Group 3 of deformed pipelines: a mesh's deformation data.
    pub deform: wgpu::BindGroupLayout,
    /// Group 4 of depth peeling's depth draws: the opaque depth and the previous layer.
    pub peel: wgpu::BindGroupLayout,
    /// Group 0 of the shadow pass: the frame uniform of the map being rendered.
    pub shadow_frame: wgpu::BindGroupLayout,
}

impl BindGroupLayouts {
    pub fn new(device: &wgpu::Device) -> Self {
        use wgpu::ShaderStages as S;
        let uniform = wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: S::VERTEX_FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let sampler = |binding| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: S::FRAGMENT,
            ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
            count: None,
        };
        let shadow_maps = wgpu::BindGroupLayoutEntry {
            binding: 2,
            visibility: S::FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Depth,
                view_dimension: wgpu::TextureViewDimension::D2Array,
                multisampled: false,
            },
            count: None,
        };
        let transmittance = wgpu::BindGroupLayoutEntry {
            binding: 6,
            visibility: S::FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: false },
                view_dimension: wgpu::TextureViewDimension::D2Array,
                multisampled: false,
            },
            count: None,
        };
        let translucent_depth = wgpu::BindGroupLayoutEntry {
            binding: 7,
            ..shadow_maps
        };
        let shadow_sampler = wgpu::BindGroupLayoutEntry {
            binding: 3,
            visibility: S::FRAGMENT,
            ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison),
            count: None,
        };
        Self {
            frame: layout(
                device,
                "frame",
                &[
                    uniform,
                    storage(1, S::VERTEX_FRAGMENT),
                    shadow_maps,
                    shadow_sampler,
                    storage(4, S::FRAGMENT),
                    storage(5, S::FRAGMENT),
                    transmittance,
                    translucent_depth,
                    wgpu::BindGroupLayoutEntry {
                        binding: 8,
                        ..shadow_sampler
                    },
                ],
            ),
            shadow_frame: layout(device, "shadow frame", &[uniform]),
            // Instances and the draw list are read per vertex, materials also per fragment.
            instance: layout(
                device,
                "instances",
                &[
                    storage(0, S::VERTEX),
                    storage(1, S::VERTEX_FRAGMENT),
                    storage(2, S::VERTEX),
                    storage(3, S::VERTEX),
                ],
            ),
            texture: layout(
                device,
                "textures",
                &[
                    texture(0, true),
                    sampler(1),
                    texture(2, true),
                    sampler(3),
                    texture(4, true),
                    sampler(5),
                    texture(6, true),
                    sampler(7),
                    texture(8, true),
                    sampler(9),
                ],
            ),
            deform: layout(
                device,
                "deform",
                &[
                    storage(0, S::VERTEX),
                    storage(1, S::VERTEX),
                    storage(2, S::VERTEX),
                ],
            ),
            // Depth targets read as unfilterable floats: GLSL has no `textureLoad` of a
            // depth texture.
            peel: layout(device, "peel", &[texture(0, false), texture(1, false)]),
        }
    }
}

/// The pipeline layouts a key may use (see `descriptor::build_pipeline`).
pub(crate) struct PipelineLayouts {
    pub lit: wgpu::PipelineLayout,
    pub deformed: wgpu::PipelineLayout,
    pub peel: wgpu::PipelineLayout,
    pub peel_deformed: wgpu::PipelineLayout,
    /// The shadow pass: the map's frame, instances, textures (Mask casters).
    pub shadow: wgpu::PipelineLayout,
    pub shadow_deformed: wgpu::PipelineLayout,
}

impl PipelineLayouts {
    pub fn new(device: &wgpu::Device, groups: &BindGroupLayouts) -> Self {
        let make = |label: &str, deform: Option<&wgpu::BindGroupLayout>, peel| {
            let frame = if label.starts_with("shadow") {
                &groups.shadow_frame
            } else {
                &groups.frame
            };
            let mut layouts = vec![Some(frame), Some(&groups.instance), Some(&groups.texture)];
            if deform.is_some() || peel {
                layouts.push(deform);
            }
            if peel {
                layouts.push(Some(&groups.peel));
            }
            device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(label),
                bind_group_layouts: &layouts,
                immediate_size: 0,
            })
        };
        Self {
            lit: make("lit", None, false),
            deformed: make("lit/deformed", Some(&groups.deform), false),
            peel: make("lit/peel", None, true),
            peel_deformed: make("lit/peel/deformed", Some(&groups.deform), true),
            shadow: make("shadow", None, false),
            shadow_deformed: make("shadow/deformed", Some(&groups.deform), false),
        }
    }
}
