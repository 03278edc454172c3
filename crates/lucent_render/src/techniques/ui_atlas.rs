//! The screen-space layer's glyph atlas (SPEC §10): an `R8Unorm` texture packed in
//! shelves, each glyph's coverage bitmap uploaded once while the atlas holds it.

use lucent_text::{GlyphKey, ScreenQuad, TextEngine};
use rustc_hash::FxHashMap as HashMap;

/// Side of the glyph atlas in texels.
pub(crate) const ATLAS: u32 = 2048;

/// The glyph atlas: a texture packed in shelves.
pub(crate) struct Atlas {
    pub texture: wgpu::Texture,
    pub group: wgpu::BindGroup,
    /// Where each glyph's bitmap is.
    pub slots: HashMap<GlyphKey, [u32; 2]>,
    /// The shelf being filled: its top, height and the next free column.
    shelf: (u32, u32, u32),
}

impl Atlas {
    /// A place for a `w × h` bitmap, or `None` when the atlas is full.
    pub fn allocate(&mut self, w: u32, h: u32) -> Option<[u32; 2]> {
        let (mut top, mut height, mut x) = self.shelf;
        if w > ATLAS || h > ATLAS {
            return None;
        }
        if x + w > ATLAS {
            top += height;
            height = 0;
            x = 0;
        }
        if top + h > ATLAS {
            return None;
        }
        self.shelf = (top, height.max(h), x + w);
        Some([x, top])
    }
}

/// Uploads the glyphs of `quads` the atlas lacks, counting them and their bytes into
/// `counts`; `false` when the atlas is full.
pub(crate) fn place_glyphs(
    engine: &mut TextEngine,
    atlas: &mut Atlas,
    quads: &[ScreenQuad],
    queue: &wgpu::Queue,
    (count, bytes): (&mut usize, &mut u64),
) -> bool {
    for key in quads.iter().filter_map(|q| q.glyph) {
        if atlas.slots.contains_key(&key) {
            continue;
        }
        // Quads are made only for glyphs with a bitmap.
        let Some(bitmap) = engine.bitmap(key) else {
            continue;
        };
        let Some([x, y]) = atlas.allocate(bitmap.width, bitmap.height) else {
            return false;
        };
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &atlas.texture,
                mip_level: 0,
                origin: wgpu::Origin3d { x, y, z: 0 },
                aspect: wgpu::TextureAspect::All,
            },
            &bitmap.coverage,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(bitmap.width),
                rows_per_image: Some(bitmap.height),
            },
            wgpu::Extent3d {
                width: bitmap.width,
                height: bitmap.height,
                depth_or_array_layers: 1,
            },
        );
        atlas.slots.insert(key, [x, y]);
        *count += 1;
        *bytes += bitmap.coverage.len() as u64;
    }
    true
}

pub(crate) fn atlas_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    crate::gpu::fullscreen::texture_layout(device, "ui atlas")
}

pub(crate) fn new_atlas(device: &wgpu::Device, layout: &wgpu::BindGroupLayout) -> Atlas {
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("glyph atlas"),
        size: wgpu::Extent3d {
            width: ATLAS,
            height: ATLAS,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::R8Unorm,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("ui atlas"),
        layout,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: wgpu::BindingResource::TextureView(&view),
        }],
    });
    Atlas {
        texture,
        group,
        slots: HashMap::default(),
        shelf: (0, 0, 0),
    }
}
