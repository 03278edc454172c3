//! The pose buffer: every deformed instance's joint matrices and morph weights, in one
//! storage buffer of `vec4<f32>` (WGSL `poses`), a range per instance.
//!
//! A range holds `4·J` vec4s of joint matrices (columns of `J_i`, see
//! `lucent_scene::deform`) followed by `⌈K/4⌉` vec4s of morph weights. Ranges are
//! recycled by length, so characters that share a mesh reuse each other's freed ranges.
//! Only the ranges whose values changed are uploaded (`GpuArray`).

use crate::gpu::array::GpuArray;
use glam::Mat4;
use std::collections::HashMap;

/// One instance's range in the pose buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct PoseRange {
    pub offset: u32,
    pub len: u32,
    /// Joints (4 vec4s each) at the start of the range.
    pub joints: u32,
    /// Morph weights after the joints.
    pub targets: u32,
}

impl PoseRange {
    /// The instance's `material.yzw`: joint base, morph-weight base, target count.
    pub fn shader_fields(self) -> [u32; 3] {
        [self.offset, self.offset + 4 * self.joints, self.targets]
    }
}

pub(crate) struct PoseStore {
    pub gpu: GpuArray<[f32; 4]>,
    free: HashMap<u32, Vec<u32>>,
    end: u32,
    /// Reused by every write (no allocation per posed instance).
    scratch: Vec<[f32; 4]>,
}

impl Default for PoseStore {
    fn default() -> Self {
        Self {
            gpu: GpuArray::new("poses"),
            free: HashMap::new(),
            end: 0,
            scratch: Vec::new(),
        }
    }
}

impl PoseStore {
    /// Writes `matrices` and `weights` into `old` when it has their size, else into a
    /// new range (freeing `old`); returns the range used.
    pub fn write(
        &mut self,
        old: Option<PoseRange>,
        matrices: &[Mat4],
        weights: &[f32],
    ) -> PoseRange {
        let joints = matrices.len() as u32;
        let targets = weights.len() as u32;
        let len = 4 * joints + targets.div_ceil(4);
        let range = match old {
            Some(r) if r.len == len => PoseRange {
                joints,
                targets,
                ..r
            },
            _ => {
                if let Some(r) = old {
                    self.release(r);
                }
                let offset = match self.free.get_mut(&len).and_then(Vec::pop) {
                    Some(offset) => offset,
                    None => {
                        self.end += len;
                        self.end - len
                    }
                };
                PoseRange {
                    offset,
                    len,
                    joints,
                    targets,
                }
            }
        };
        let mut values = std::mem::take(&mut self.scratch);
        values.clear();
        for m in matrices {
            values.extend(m.to_cols_array_2d());
        }
        for chunk in weights.chunks(4) {
            let mut v = [0.0; 4];
            v[..chunk.len()].copy_from_slice(chunk);
            values.push(v);
        }
        // One span per instance: its matrices change together.
        self.gpu.set_span(range.offset, &values, [0.0; 4]);
        self.scratch = values;
        range
    }

    pub fn release(&mut self, range: PoseRange) {
        if range.len > 0 {
            self.free.entry(range.len).or_default().push(range.offset);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_are_reused_by_length_and_rewritten_in_place() {
        let mut store = PoseStore::default();
        let two = [Mat4::IDENTITY, Mat4::from_translation(glam::Vec3::X)];
        let a = store.write(None, &two, &[0.5]);
        assert_eq!((a.offset, a.len), (0, 9));
        assert_eq!(a.shader_fields(), [0, 8, 1]);
        let b = store.write(None, &two, &[]);
        assert_eq!((b.offset, b.len), (9, 8));
        // Same size: the range stays.
        assert_eq!(store.write(Some(a), &two, &[0.25]), a);
        assert_eq!(store.gpu.as_slice()[8], [0.25, 0.0, 0.0, 0.0]);
        assert_eq!(store.gpu.as_slice()[7], [1.0, 0.0, 0.0, 1.0]);
        // Freed, then taken by the next instance of that length.
        store.release(a);
        let c = store.write(None, &two, &[1.0]);
        assert_eq!(c.offset, 0);
    }
}
