//! GPU copies of the scene's textures, each uploaded once on first use, and the sampler
//! both renderers agree on (bilinear, repeat, no mipmaps — see `lucent_scene::Texture`).

use lucent_scene::{Texture, TextureHandle};
use std::collections::HashMap;

/// Uploaded textures as bind groups of the `diffuse texture` layout (group 2).
pub(crate) struct GpuTextures {
    sampler: wgpu::Sampler,
    /// Bound for untextured draws (their pipelines never sample it).
    pub white: wgpu::BindGroup,
    uploaded: HashMap<TextureHandle, wgpu::BindGroup>,
}

/// RGBA8 texels to upload.
struct Texels<'a> {
    name: &'a str,
    width: u32,
    height: u32,
    rgba: &'a [u8],
}

fn upload(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    layout: &wgpu::BindGroupLayout,
    sampler: &wgpu::Sampler,
    texels: Texels,
) -> wgpu::BindGroup {
    let Texels {
        name,
        width,
        height,
        rgba,
    } = texels;
    let size = wgpu::Extent3d {
        width,
        height,
        depth_or_array_layers: 1,
    };
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some(name),
        size,
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        // Linear, like the colour target: texel bytes are used as they are.
        format: wgpu::TextureFormat::Rgba8Unorm,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    queue.write_texture(
        wgpu::TexelCopyTextureInfo {
            texture: &texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        rgba,
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(4 * width),
            rows_per_image: Some(height),
        },
        size,
    );
    let view = texture.create_view(&Default::default());
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(name),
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
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("diffuse"),
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::Repeat,
            address_mode_w: wgpu::AddressMode::Repeat,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let white = Texels {
            name: "white",
            width: 1,
            height: 1,
            rgba: &[255; 4],
        };
        let white = upload(device, queue, layout, &sampler, white);
        Self {
            sampler,
            white,
            uploaded: HashMap::new(),
        }
    }

    /// Uploads `texture` as `handle` unless it is already on the GPU; returns the bytes
    /// uploaded (0 when it was there).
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
        let texels = Texels {
            name: texture.name(),
            width: texture.width(),
            height: texture.height(),
            rgba: texture.rgba(),
        };
        let group = upload(device, queue, layout, &self.sampler, texels);
        self.uploaded.insert(handle, group);
        texture.rgba().len() as u64
    }

    /// The bind group for a draw: its texture, or white for untextured draws.
    pub fn group(&self, handle: Option<TextureHandle>) -> Option<&wgpu::BindGroup> {
        match handle {
            None => Some(&self.white),
            Some(h) => self.uploaded.get(&h),
        }
    }
}
