//! GPU copies of the scene's textures, each uploaded once on first use with its whole
//! mipmap chain, one wgpu sampler per distinct `lucent_scene::Sampler` (whose
//! documentation is the rule both renderers follow), and one bind group per
//! [`TextureSet`] (the five texture slots of a material) in use.

use lucent_scene::{AddressMode, ColorSpace, Filter, Sampler, Texture, TextureHandle};
use std::collections::HashMap;

/// The textures one draw samples: its diffuse, emissive, normal, metallic-roughness and
/// occlusion textures (group 2). Draws with equal sets share a bind group.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TextureSet {
    /// The material's `diffuse_texture`.
    pub diffuse: Option<TextureHandle>,
    /// The material's `emissive_texture`.
    pub emissive: Option<TextureHandle>,
    /// The material's `maps.normal`.
    pub normal: Option<TextureHandle>,
    /// The material's `maps.metallic_roughness`.
    pub metallic_roughness: Option<TextureHandle>,
    /// The material's `maps.occlusion`.
    pub occlusion: Option<TextureHandle>,
}

impl TextureSet {
    /// The textures of `material`.
    pub fn of(material: &lucent_scene::Material) -> Self {
        Self {
            diffuse: material.diffuse_texture,
            emissive: material.emissive_texture,
            normal: material.maps.normal,
            metallic_roughness: material.maps.metallic_roughness,
            occlusion: material.maps.occlusion,
        }
    }

    /// The five slots in binding order (diffuse first).
    fn slots(&self) -> [Option<TextureHandle>; 5] {
        [
            self.diffuse,
            self.emissive,
            self.normal,
            self.metallic_roughness,
            self.occlusion,
        ]
    }

    /// The handles it names, diffuse first.
    pub fn handles(&self) -> impl Iterator<Item = TextureHandle> {
        self.slots().into_iter().flatten()
    }
}

/// Uploaded textures (each once, with its sampler) and one bind group of the `textures`
/// layout (group 2) per texture set in use.
pub(crate) struct GpuTextures {
    /// One wgpu sampler per distinct `lucent_scene::Sampler`.
    samplers: HashMap<Sampler, wgpu::Sampler>,
    /// Views of the uploaded textures and the sampler each is sampled with.
    views: HashMap<TextureHandle, (wgpu::TextureView, Sampler)>,
    /// Bytes of each uploaded texture (every level).
    bytes: HashMap<TextureHandle, u64>,
    /// Bound in place of a texture a set does not have (its pipelines never sample it).
    white: (wgpu::TextureView, Sampler),
    groups: HashMap<TextureSet, wgpu::BindGroup>,
}

fn address(mode: AddressMode) -> wgpu::AddressMode {
    match mode {
        AddressMode::Repeat => wgpu::AddressMode::Repeat,
        AddressMode::ClampToEdge => wgpu::AddressMode::ClampToEdge,
        AddressMode::MirroredRepeat => wgpu::AddressMode::MirrorRepeat,
    }
}

fn filter(filter: Filter) -> wgpu::FilterMode {
    match filter {
        Filter::Nearest => wgpu::FilterMode::Nearest,
        Filter::Linear => wgpu::FilterMode::Linear,
    }
}

fn make_sampler(device: &wgpu::Device, sampler: Sampler) -> wgpu::Sampler {
    device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("texture"),
        address_mode_u: address(sampler.address_u),
        address_mode_v: address(sampler.address_v),
        address_mode_w: wgpu::AddressMode::Repeat,
        mag_filter: filter(sampler.mag_filter),
        min_filter: filter(sampler.min_filter),
        mipmap_filter: match sampler.mipmap_filter {
            Some(Filter::Linear) => wgpu::MipmapFilterMode::Linear,
            // Without mipmaps the view holds level 0 alone, so this never matters.
            Some(Filter::Nearest) | None => wgpu::MipmapFilterMode::Nearest,
        },
        ..Default::default()
    })
}

/// Uploads every level of `texture`; returns the view its draws sample.
fn upload(device: &wgpu::Device, queue: &wgpu::Queue, texture: &Texture) -> wgpu::TextureView {
    let levels = texture.levels();
    let texture_gpu = device.create_texture(&wgpu::TextureDescriptor {
        label: Some(texture.name()),
        size: wgpu::Extent3d {
            width: texture.width(),
            height: texture.height(),
            depth_or_array_layers: 1,
        },
        mip_level_count: levels.len() as u32,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        // sRGB textures are decoded per texel before filtering, as SPEC §6 asks.
        format: match texture.color_space() {
            ColorSpace::Linear => wgpu::TextureFormat::Rgba8Unorm,
            ColorSpace::Srgb => wgpu::TextureFormat::Rgba8UnormSrgb,
        },
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    for (mip, level) in levels.iter().enumerate() {
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &texture_gpu,
                mip_level: mip as u32,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            &level.rgba,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(4 * level.width),
                rows_per_image: Some(level.height),
            },
            wgpu::Extent3d {
                width: level.width,
                height: level.height,
                depth_or_array_layers: 1,
            },
        );
    }
    // Without mipmaps only level 0 is visible, so minification samples it with the
    // minification filter (a level clamp would turn every sample into magnification).
    texture_gpu.create_view(&wgpu::TextureViewDescriptor {
        mip_level_count: Some(if texture.sampler().mipmap_filter.is_some() {
            levels.len() as u32
        } else {
            1
        }),
        ..Default::default()
    })
}

impl GpuTextures {
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue, layout: &wgpu::BindGroupLayout) -> Self {
        let white = Texture::new("white", 1, 1, vec![255; 4]).expect("1×1 RGBA8 is valid");
        let mut textures = Self {
            samplers: HashMap::new(),
            views: HashMap::new(),
            bytes: HashMap::new(),
            white: (upload(device, queue, &white), white.sampler()),
            groups: HashMap::new(),
        };
        textures.sampler(device, white.sampler());
        textures.ensure_group(device, layout, TextureSet::default());
        textures
    }

    fn sampler(&mut self, device: &wgpu::Device, sampler: Sampler) {
        self.samplers
            .entry(sampler)
            .or_insert_with(|| make_sampler(device, sampler));
    }

    /// Uploads `texture` (every mipmap level) as `handle` unless it is already on the
    /// GPU; returns the bytes uploaded (0 when it was there).
    pub fn ensure(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        handle: TextureHandle,
        texture: &Texture,
    ) -> u64 {
        if self.views.contains_key(&handle) {
            return 0;
        }
        self.sampler(device, texture.sampler());
        let view = upload(device, queue, texture);
        self.views.insert(handle, (view, texture.sampler()));
        let bytes = texture.levels().iter().map(|l| l.rgba.len() as u64).sum();
        self.bytes.insert(handle, bytes);
        bytes
    }

    /// The view of `handle`'s texture, once uploaded.
    pub fn view(&self, handle: TextureHandle) -> Option<&wgpu::TextureView> {
        self.views.get(&handle).map(|(view, _)| view)
    }

    /// Frees the textures for which `keep` is false, and the bind groups naming them.
    pub fn retain(&mut self, keep: impl Fn(TextureHandle) -> bool) {
        self.views.retain(|&h, _| keep(h));
        self.bytes.retain(|&h, _| keep(h));
        self.groups.retain(|set, _| set.handles().all(&keep));
    }

    /// Textures on the GPU and their bytes (every level).
    pub fn memory(&self) -> (usize, u64) {
        (self.views.len(), self.bytes.values().sum())
    }

    /// Makes the bind group of `set` once every texture it names is uploaded
    /// ([`GpuTextures::ensure`]); returns whether it exists.
    pub fn ensure_group(
        &mut self,
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        set: TextureSet,
    ) -> bool {
        if self.groups.contains_key(&set) {
            return true;
        }
        let lookup = |handle: Option<TextureHandle>| match handle {
            None => Some(&self.white),
            Some(h) => self.views.get(&h),
        };
        let mut bound = Vec::with_capacity(5);
        for handle in set.slots() {
            let Some((view, sampler)) = lookup(handle) else {
                return false;
            };
            let Some(sampler) = self.samplers.get(sampler) else {
                return false;
            };
            bound.push((view, sampler));
        }
        let entries: Vec<wgpu::BindGroupEntry> = bound
            .iter()
            .enumerate()
            .flat_map(|(i, (view, sampler))| {
                [
                    wgpu::BindGroupEntry {
                        binding: 2 * i as u32,
                        resource: wgpu::BindingResource::TextureView(view),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2 * i as u32 + 1,
                        resource: wgpu::BindingResource::Sampler(sampler),
                    },
                ]
            })
            .collect();
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("textures"),
            layout,
            entries: &entries,
        });
        self.groups.insert(set, group);
        true
    }

    /// The bind group for a draw sampling `set` (white where it has no texture).
    pub fn group(&self, set: TextureSet) -> Option<&wgpu::BindGroup> {
        self.groups.get(&set)
    }
}

/// The GPU copies of the scene's textures and their bind groups, as a resource of the
/// world being rendered.
#[derive(bevy_ecs::resource::Resource)]
pub(crate) struct TextureBindings(pub GpuTextures);
