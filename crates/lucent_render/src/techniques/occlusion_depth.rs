//! Occlusion culling's depth: the GPU reduction to 4 × 4 blocks and its readback
//! ([`Reduction`]), the min pyramid built on it ([`DepthPyramid`]) and the box test
//! ([`BoxTest`]).

use crate::error::{RenderError, missing};
use crate::gpu::readback::padded_row;
use crate::gpu::texture::Attachment;
use crate::view::frame::FrameView;
use crate::view::target::RenderTarget;
use lucent_scene::Aabb;

/// Pixels per side of a block of the reduction.
pub(super) const BLOCK: u32 = 4;

/// The reduction pass's pipeline, its target and readback buffer, for one depth
/// target (remade when the target is).
#[derive(bevy_ecs::resource::Resource, Default)]
pub(crate) struct Reduction {
    pipeline: Option<(wgpu::RenderPipeline, wgpu::BindGroupLayout)>,
    /// (depth target id, the reduced target, the bind group over the depth target).
    made_for: Option<(u64, Attachment, wgpu::BindGroup)>,
    pub readback: Option<wgpu::Buffer>,
    /// The last readback's reduced texels (width, height, row by row), for the test
    /// that follows it.
    pub blocks: Option<(u32, u32, Vec<f32>)>,
}

impl Reduction {
    /// The reduced size of a `width × height` target.
    pub fn size(width: u32, height: u32) -> (u32, u32) {
        (width.div_ceil(BLOCK), height.div_ceil(BLOCK))
    }

    /// Makes the pipeline, the reduced target and the readback buffer for `target` (once
    /// per target).
    pub fn ensure(&mut self, device: &wgpu::Device, target: &RenderTarget) {
        let (_, layout) = self.pipeline.get_or_insert_with(|| {
            let layout = crate::gpu::fullscreen::texture_layout(device, "occlusion depth");
            let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("occlusion.wgsl"),
                source: wgpu::ShaderSource::Wgsl(crate::gpu::shaders::OCCLUSION_WGSL.into()),
            });
            let pipeline = crate::gpu::fullscreen::fullscreen_pipeline(
                device,
                &module,
                &[&layout],
                "fs_block_min",
                wgpu::TextureFormat::R32Uint.into(),
            );
            (pipeline, layout)
        });
        if self
            .made_for
            .as_ref()
            .is_some_and(|(id, ..)| *id == target.id)
        {
            return;
        }
        let size = Self::size(target.width, target.height);
        let usage = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC;
        let reduced = Attachment::new(
            device,
            "occlusion blocks",
            size,
            wgpu::TextureFormat::R32Uint,
            1,
            usage,
        );
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("occlusion depth"),
            layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(&target.depth_view),
            }],
        });
        self.readback = Some(device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("occlusion readback"),
            size: padded_row(size.0) as u64 * size.1 as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        }));
        self.made_for = Some((target.id, reduced, group));
    }

    /// Records the reduction into `pass` (begun on [`Reduction::attachment`]).
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>) -> Result<(), RenderError> {
        let (pipeline, _) = self
            .pipeline
            .as_ref()
            .ok_or_else(|| missing("occlusion pipeline"))?;
        let (_, _, group) = self
            .made_for
            .as_ref()
            .ok_or_else(|| missing("occlusion target"))?;
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, group, &[]);
        pass.draw(0..3, 0..1);
        Ok(())
    }

    /// The reduced target's view.
    pub fn attachment(&self) -> Result<&wgpu::TextureView, RenderError> {
        let (_, reduced, _) = self
            .made_for
            .as_ref()
            .ok_or_else(|| missing("occlusion target"))?;
        Ok(&reduced.view)
    }

    /// Records the copy of the reduced target into the readback buffer.
    pub fn copy(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        size: (u32, u32),
    ) -> Result<(), RenderError> {
        let (_, reduced, _) = self
            .made_for
            .as_ref()
            .ok_or_else(|| missing("occlusion target"))?;
        let buffer = self
            .readback
            .as_ref()
            .ok_or_else(|| missing("occlusion readback"))?;
        encoder.copy_texture_to_buffer(
            reduced.texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded_row(size.0)),
                    rows_per_image: Some(size.1),
                },
            },
            wgpu::Extent3d {
                width: size.0,
                height: size.1,
                depth_or_array_layers: 1,
            },
        );
        Ok(())
    }
}

/// Mip levels of the farthest (smallest reversed-Z) depth: level 0 the 4 × 4 blocks,
/// each next level the minimum of 2 × 2 texels of the one before.
pub(crate) struct DepthPyramid {
    levels: Vec<(u32, u32, Vec<f32>)>,
}

impl DepthPyramid {
    /// The `width × height` reduced texels in `bytes` (rows padded to [`padded_row`]),
    /// as floats (the depth's bits, as the shader wrote them).
    pub fn texels(bytes: &[u8], width: u32, height: u32) -> Vec<f32> {
        let row = padded_row(width) as usize;
        let mut base = Vec::with_capacity((width * height) as usize);
        for y in 0..height as usize {
            let line = &bytes[y * row..y * row + 4 * width as usize];
            base.extend(
                line.chunks_exact(4)
                    .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])),
            );
        }
        base
    }

    /// The pyramid over `width × height` reduced texels.
    pub fn new(width: u32, height: u32, base: Vec<f32>) -> Self {
        let mut levels = vec![(width, height, base)];
        while let Some((w, h, texels)) = levels.last()
            && (*w > 1 || *h > 1)
        {
            let (nw, nh) = (w.div_ceil(2), h.div_ceil(2));
            let at = |x: u32, y: u32| texels[(y.min(h - 1) * w + x.min(w - 1)) as usize];
            let mut next = Vec::with_capacity((nw * nh) as usize);
            for y in 0..nh {
                for x in 0..nw {
                    let (x2, y2) = (2 * x, 2 * y);
                    let m = at(x2, y2)
                        .min(at(x2 + 1, y2))
                        .min(at(x2, y2 + 1))
                        .min(at(x2 + 1, y2 + 1));
                    next.push(m);
                }
            }
            levels.push((nw, nh, next));
        }
        Self { levels }
    }

    /// The farthest depth over the pixels `x0..=x1` × `y0..=y1`: from the finest level
    /// at which they span at most 2 × 2 texels.
    pub fn farthest(&self, (x0, x1): (u32, u32), (y0, y1): (u32, u32)) -> f32 {
        let (bx0, bx1, by0, by1) = (x0 / BLOCK, x1 / BLOCK, y0 / BLOCK, y1 / BLOCK);
        let mut level = 0;
        while level + 1 < self.levels.len()
            && ((bx1 >> level) - (bx0 >> level) > 1 || (by1 >> level) - (by0 >> level) > 1)
        {
            level += 1;
        }
        let (w, h, texels) = &self.levels[level];
        let mut farthest = f32::INFINITY;
        for y in (by0 >> level)..=(by1 >> level).min(h - 1) {
            for x in (bx0 >> level)..=(bx1 >> level).min(w - 1) {
                farthest = farthest.min(texels[(y * w + x) as usize]);
            }
        }
        farthest
    }
}

/// Boxes against a pyramid under one camera.
pub(super) struct BoxTest<'a> {
    view: &'a FrameView,
    size: (u32, u32),
    pyramid: &'a DepthPyramid,
}

impl<'a> BoxTest<'a> {
    pub fn new(view: &'a FrameView, width: u32, height: u32, pyramid: &'a DepthPyramid) -> Self {
        Self {
            view,
            size: (width, height),
            pyramid,
        }
    }

    /// Whether every fragment of what lies in `bounds` would fail the depth test
    /// against the pyramid's depth: its nearest corner (camera-relative, as the GPU
    /// draws) lies behind the farthest depth under its screen rectangle, grown by a
    /// pixel. A box reaching the near plane (or behind the eye) is never hidden.
    pub fn hidden(&self, bounds: &Aabb) -> bool {
        let rel = crate::queue::cull::relative_bounds(bounds, self.view.camera.position);
        let m = self.view.camera.view_projection_relative;
        let (w, h) = (self.size.0 as f32, self.size.1 as f32);
        let (mut lo, mut hi) = (
            glam::Vec2::splat(f32::INFINITY),
            glam::Vec2::splat(f32::NEG_INFINITY),
        );
        let mut nearest = f32::NEG_INFINITY;
        // The corners as the low corner's image plus the edges' (the map is linear).
        let base = m * rel.min.extend(1.0);
        let size = rel.max - rel.min;
        let edges = [m.x_axis * size.x, m.y_axis * size.y, m.z_axis * size.z];
        for i in 0..8 {
            let mut clip = base;
            for (k, edge) in edges.iter().enumerate() {
                if i & (1 << k) != 0 {
                    clip += *edge;
                }
            }
            if clip.w.is_nan() || clip.w <= 1e-6 {
                return false;
            }
            let ndc = clip.truncate() / clip.w;
            if !ndc.is_finite() {
                return false;
            }
            nearest = nearest.max(ndc.z);
            let pixel = glam::Vec2::new((ndc.x * 0.5 + 0.5) * w, (0.5 - ndc.y * 0.5) * h);
            lo = lo.min(pixel);
            hi = hi.max(pixel);
        }
        if nearest >= 1.0 {
            return false;
        }
        // Whole pixels touched, grown by one for the rasteriser's rounding.
        let x0 = (lo.x.floor() - 1.0).max(0.0);
        let y0 = (lo.y.floor() - 1.0).max(0.0);
        let x1 = (hi.x.ceil() + 1.0).min(w - 1.0);
        let y1 = (hi.y.ceil() + 1.0).min(h - 1.0);
        if x0 > x1 || y0 > y1 {
            return true; // Nothing of it on the target.
        }
        let farthest = self
            .pyramid
            .farthest((x0 as u32, x1 as u32), (y0 as u32, y1 as u32));
        // Reversed-Z: larger is nearer. Strictly behind, with room for f32 rounding.
        nearest * (1.0 + 1e-5) + 1e-7 < farthest
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pyramid over `w × h` blocks whose texel (x, y) holds `f(x, y)`.
    fn pyramid(w: u32, h: u32, f: impl Fn(u32, u32) -> f32) -> (DepthPyramid, Vec<f32>) {
        let base: Vec<f32> = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .map(|(x, y)| f(x, y))
            .collect();
        (DepthPyramid::new(w, h, base.clone()), base)
    }

    #[test]
    fn the_farthest_depth_never_exceeds_that_of_the_blocks_under_a_rectangle() {
        let (w, h) = (13, 7);
        // Pseudo-random depths in [0, 1).
        let (p, base) = pyramid(w, h, |x, y| {
            ((x * 7919 + y * 104729) % 1000) as f32 / 1000.0
        });
        let everywhere = base.iter().copied().fold(f32::INFINITY, f32::min);
        for (x0, x1, y0, y1) in [
            (0, 0, 0, 0),
            (3, 9, 2, 2),
            (0, 51, 0, 27),
            (17, 30, 5, 22),
            (50, 51, 26, 27),
        ] {
            // The blocks the pixels lie in, exactly.
            let exact = (y0 / BLOCK..=y1 / BLOCK)
                .flat_map(|by| (x0 / BLOCK..=x1 / BLOCK).map(move |bx| (bx, by)))
                .map(|(bx, by)| base[(by * w + bx) as usize])
                .fold(f32::INFINITY, f32::min);
            let got = p.farthest((x0, x1), (y0, y1));
            assert!(got <= exact, "({x0}..{x1}, {y0}..{y1}): {got} > {exact}");
            assert!(got >= everywhere);
            if x0 / BLOCK == x1 / BLOCK && y0 / BLOCK == y1 / BLOCK {
                assert_eq!(got, exact, "one block is read as it is");
            }
        }
        // The top level is the minimum of everything.
        assert_eq!(
            p.farthest((0, w * BLOCK - 1), (0, h * BLOCK - 1)),
            everywhere
        );
    }

    #[test]
    fn texels_come_back_from_padded_rows() {
        let (w, h) = (3u32, 2u32);
        let row = padded_row(w) as usize;
        let mut bytes = vec![0xffu8; row * h as usize];
        for y in 0..h as usize {
            for x in 0..w as usize {
                let v = (y * 10 + x) as f32 / 100.0;
                bytes[y * row + 4 * x..y * row + 4 * x + 4].copy_from_slice(&v.to_le_bytes());
            }
        }
        let texels = DepthPyramid::texels(&bytes, w, h);
        assert_eq!(texels, vec![0.0, 0.01, 0.02, 0.1, 0.11, 0.12]);
    }
}
