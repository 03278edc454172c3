//! [`GpuArray`]: a CPU array mirrored in a GPU storage buffer, written only where it
//! changed.

use bytemuck::Pod;
use std::ops::Range;

/// A typed array kept on the CPU and mirrored in a GPU buffer. Writes through
/// [`GpuArray::set`] and [`GpuArray::replace`] mark exactly the changed elements;
/// [`GpuArray::flush`] sends those (coalesced into contiguous runs) and nothing else.
/// The buffer grows to the next power of two when the array outgrows it, and is then
/// written whole.
pub(crate) struct GpuArray<T> {
    label: &'static str,
    usage: wgpu::BufferUsages,
    cpu: Vec<T>,
    buffer: Option<wgpu::Buffer>,
    capacity: usize,
    dirty: Vec<Range<u32>>,
}

/// What one [`GpuArray::flush`] did.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Flush {
    /// Bytes written. (A new buffer may have been made: bind groups compare the
    /// buffers they were made over with [`GpuArray::buffer`].)
    pub bytes: u64,
}

impl<T: Pod + PartialEq> GpuArray<T> {
    pub fn new(label: &'static str) -> Self {
        Self {
            label,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            cpu: Vec::new(),
            buffer: None,
            capacity: 0,
            dirty: Vec::new(),
        }
    }

    pub fn as_slice(&self) -> &[T] {
        &self.cpu
    }

    /// Sets element `index` (growing the array with `fill` as needed); marks it for
    /// upload only when its value changed.
    pub fn set(&mut self, index: u32, value: T, fill: T) {
        let i = index as usize;
        if i >= self.cpu.len() {
            // The filler elements are marked too, so the GPU never holds what the CPU
            // mirror does not.
            let old = self.cpu.len() as u32;
            self.cpu.resize(i + 1, fill);
            self.dirty.push(old..index);
        } else if self.cpu[i] == value {
            return;
        }
        self.cpu[i] = value;
        self.dirty.push(index..index + 1);
    }

    /// Writes `values` at `start` (growing the array with `fill` as needed), marking the
    /// span between the first and the last element that changed as one run: a block
    /// whose elements change together (a skeleton's joint matrices, where a rotation
    /// about one axis leaves a column equal) is then one upload, not one per run of
    /// changed elements.
    pub fn set_span(&mut self, start: u32, values: &[T], fill: T) {
        let s = start as usize;
        let end = s + values.len();
        if end > self.cpu.len() {
            let old = self.cpu.len();
            self.cpu.resize(end, fill);
            self.dirty.push(old as u32..end as u32);
        }
        let current = &self.cpu[s..end];
        let first = (0..values.len()).find(|&i| current[i] != values[i]);
        let last = (0..values.len()).rev().find(|&i| current[i] != values[i]);
        if let (Some(first), Some(last)) = (first, last) {
            self.cpu[s + first..=s + last].copy_from_slice(&values[first..=last]);
            self.dirty.push((s + first) as u32..(s + last + 1) as u32);
        }
    }

    /// Makes the array equal to `values`, marking only the span between the first and
    /// the last element that differ.
    pub fn replace(&mut self, values: &[T]) {
        let common = self.cpu.len().min(values.len());
        let first = (0..common).find(|&i| self.cpu[i] != values[i]);
        let last = (0..common).rev().find(|&i| self.cpu[i] != values[i]);
        if let (Some(first), Some(last)) = (first, last) {
            self.cpu[first..=last].copy_from_slice(&values[first..=last]);
            self.dirty.push(first as u32..last as u32 + 1);
        }
        if values.len() > common {
            self.cpu.extend_from_slice(&values[common..]);
            self.dirty.push(common as u32..values.len() as u32);
        } else {
            // Elements past the new end are never read again; no upload needed.
            self.cpu.truncate(values.len());
        }
    }

    /// Bytes held on the CPU (the mirror's capacity) and on the GPU (the buffer).
    pub fn memory(&self) -> (u64, u64) {
        let size = std::mem::size_of::<T>() as u64;
        (
            self.cpu.capacity() as u64 * size,
            self.buffer.as_ref().map_or(0, |b| b.size()),
        )
    }

    /// The GPU buffer (after the first [`GpuArray::flush`]).
    pub fn buffer(&self) -> Option<&wgpu::Buffer> {
        self.buffer.as_ref()
    }

    /// Sends the changed elements to the GPU.
    pub fn flush(&mut self, device: &wgpu::Device, queue: &wgpu::Queue) -> Flush {
        let size = std::mem::size_of::<T>();
        // A storage binding cannot be empty: keep room for at least one element.
        let needed = self.cpu.len().max(1);
        if self.buffer.is_none() || self.capacity < needed {
            self.capacity = needed.next_power_of_two();
            let buffer = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(self.label),
                size: (self.capacity * size) as u64,
                usage: self.usage,
                mapped_at_creation: false,
            });
            queue.write_buffer(&buffer, 0, bytemuck::cast_slice(&self.cpu));
            self.buffer = Some(buffer);
            self.dirty.clear();
            return Flush {
                bytes: std::mem::size_of_val(self.cpu.as_slice()) as u64,
            };
        }
        let Some(buffer) = &self.buffer else {
            return Flush::default();
        };
        self.dirty.sort_unstable_by_key(|r| r.start);
        let mut bytes = 0;
        let mut runs = self.dirty.drain(..).peekable();
        while let Some(mut run) = runs.next() {
            while let Some(next) = runs.peek()
                && next.start <= run.end
            {
                run.end = run.end.max(next.end);
                runs.next();
            }
            let end = (run.end as usize).min(self.cpu.len());
            let start = run.start as usize;
            if start < end {
                let data = bytemuck::cast_slice(&self.cpu[start..end]);
                queue.write_buffer(buffer, (start * size) as u64, data);
                bytes += data.len() as u64;
            }
        }
        Flush { bytes }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_span_marks_one_run_from_its_first_to_its_last_change() {
        let mut a: GpuArray<u32> = GpuArray::new("test");
        a.set_span(2, &[1, 2, 3, 4], 0);
        // Growing marks the new elements (the filler ones included) once.
        assert_eq!(a.as_slice(), &[0, 0, 1, 2, 3, 4]);
        assert_eq!(a.dirty, vec![0..6, 2..6]);
        a.dirty.clear();
        // Elements 3 and 5 change, 4 does not: one run 3..6, not two.
        a.set_span(2, &[1, 9, 3, 7], 0);
        assert_eq!(a.dirty, vec![3..6]);
        a.dirty.clear();
        a.set_span(2, &[1, 9, 3, 7], 0);
        assert!(a.dirty.is_empty(), "equal values mark nothing");
    }
}
