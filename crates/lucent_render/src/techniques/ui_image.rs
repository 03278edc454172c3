//! The images of the screen-space layer's rectangles (`lucent_scene::UiImage`, SPEC
//! §10): each image's texture uploaded once (through the shared texture store) and
//! bound as group 1 of the layer's pipeline for the run of quads that shows it; other
//! quads bind a white texel.

use crate::assets::textures::GpuTextures;
use crate::error::RenderError;
use lucent_scene::{TextureHandle, Textures};
use lucent_text::ScreenQuad;
use rustc_hash::FxHashMap as HashMap;

/// Group 1 of the layer per image, and the white texel of the quads without one.
#[derive(Default)]
pub(crate) struct Images {
    white: Option<wgpu::BindGroup>,
    groups: HashMap<TextureHandle, wgpu::BindGroup>,
}

/// A group over `view` in the layer's texture layout.
fn group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    view: &wgpu::TextureView,
) -> wgpu::BindGroup {
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("ui image"),
        layout,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: wgpu::BindingResource::TextureView(view),
        }],
    })
}

impl Images {
    /// Uploads the images `quads` show that the GPU lacks and makes their groups;
    /// returns the bytes uploaded. Groups of textures gone from the store are dropped.
    pub fn ensure(
        &mut self,
        (device, queue): (&wgpu::Device, &wgpu::Queue),
        layout: &wgpu::BindGroupLayout,
        gpu: &mut GpuTextures,
        store: Option<&Textures>,
        quads: &[ScreenQuad],
    ) -> Result<u64, RenderError> {
        if self.white.is_none() {
            let white = crate::gpu::texture::Attachment::new(
                device,
                "ui white",
                (1, 1),
                wgpu::TextureFormat::Rgba8Unorm,
                1,
                wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            );
            queue.write_texture(
                white.texture.as_image_copy(),
                &[255; 4],
                wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(4),
                    rows_per_image: Some(1),
                },
                wgpu::Extent3d {
                    width: 1,
                    height: 1,
                    depth_or_array_layers: 1,
                },
            );
            self.white = Some(group(device, layout, &white.view));
        }
        self.groups
            .retain(|&h, _| store.is_some_and(|s| s.get(h).is_some()));
        let mut bytes = 0;
        for handle in quads.iter().filter_map(|q| q.image) {
            if self.groups.contains_key(&handle) {
                continue;
            }
            let texture = store
                .and_then(|s| s.get(handle))
                .ok_or_else(|| crate::error::missing("an image's texture"))?;
            bytes += gpu.ensure(device, queue, handle, texture);
            let view = gpu
                .view(handle)
                .ok_or_else(|| crate::error::missing("an image's texture"))?;
            self.groups.insert(handle, group(device, layout, view));
        }
        Ok(bytes)
    }

    /// The group of `image`, or the white texel's.
    pub fn group(&self, image: Option<TextureHandle>) -> Option<&wgpu::BindGroup> {
        match image {
            Some(handle) => self.groups.get(&handle),
            None => self.white.as_ref(),
        }
    }
}

/// The quads' vertices (six per quad) as runs that bind the same image.
pub(crate) fn runs(quads: &[ScreenQuad]) -> Vec<(std::ops::Range<u32>, Option<TextureHandle>)> {
    let mut runs: Vec<(std::ops::Range<u32>, Option<TextureHandle>)> = Vec::new();
    for (i, quad) in quads.iter().enumerate() {
        let vertices = 6 * i as u32..6 * (i as u32 + 1);
        match runs.last_mut() {
            Some((range, image)) if *image == quad.image => range.end = vertices.end,
            _ => runs.push((vertices, quad.image)),
        }
    }
    runs
}
