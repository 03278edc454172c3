//! GPU copies of the scene's textures, each uploaded once on first use with its whole
//! mipmap chain, and one wgpu sampler per distinct `lucent_scene::Sampler` (whose
//! documentation is the rule both renderers follow).

use lucent_scene::{AddressMode, ColorSpace, Filter, Sampler, Texture, TextureHandle};
use std::collections::HashMap;

/// Uploaded textures as bind groups of the `diffuse texture` layout (group 2).
pub(crate) struct GpuTextures {
    /// One wgpu sampler per distinct `lucent_scene::Sampler`.
    samplers: HashMap<Sampler, wgpu::Sampler>,
    /// Bound for untextured draws (their pipelines never sample it).
    pub white: wgpu::BindGroup,
    uploaded: HashMap<TextureHandle, wgpu::BindGroup>,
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

fn upload(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    layout: &wgpu::BindGroupLayout,
    sampler: &wgpu::Sampler,
    texture: &Texture,
) -> wgpu::BindGroup {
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
    let view = texture_gpu.create_view(&wgpu::TextureViewDescriptor {
        mip_level_count: Some(if texture.sampler().mipmap_filter.is_some() {
            levels.len() as u32
        } else {
            1
        }),
        ..Default::default()
    });
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(texture.name()),
        layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(&view),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: wgpu::BindingResource::Sampler(sampler),
            },
        ],
    })
}

impl GpuTextures {
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue, layout: &wgpu::BindGroupLayout) -> Self {
        let white = Texture::new("white", 1, 1, vec![255; 4]).expect("1×1 RGBA8 is valid");
        let mut samplers = HashMap::new();
        let sampler = samplers
            .entry(white.sampler())
            .or_insert_with(|| make_sampler(device, white.sampler()));
        let white = upload(device, queue, layout, sampler, &white);
        Self {
            samplers,
            white,
            uploaded: HashMap::new(),
        }
    }

    /// Uploads `texture` (every mipmap level) as `handle` unless it is already on the
    /// GPU; returns the bytes uploaded (0 when it was there).
    pub fn ensure(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        layout: &wgpu::BindGroupLayout,
        handle: TextureHandle,
        texture: &Texture,
    ) -> u64 {
        if self.uploaded.contains_key(&handle) {
            return 0;
        }
        let sampler = self
            .samplers
            .entry(texture.sampler())
            .or_insert_with(|| make_sampler(device, texture.sampler()));
        let group = upload(device, queue, layout, sampler, texture);
        self.uploaded.insert(handle, group);
        texture.levels().iter().map(|l| l.rgba.len() as u64).sum()
    }

    /// The bind group for a draw: its texture, or white for untextured draws.
    pub fn group(&self, handle: Option<TextureHandle>) -> Option<&wgpu::BindGroup> {
        match handle {
            None => Some(&self.white),
            Some(h) => self.uploaded.get(&h),
        }
    }
}
