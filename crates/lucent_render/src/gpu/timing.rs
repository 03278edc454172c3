//! GPU pass timings from timestamp queries, read back without stalling a frame.
//!
//! Each pass writes a timestamp at its start and end. At submit the frame's timestamps
//! are resolved and copied into one of two small readback buffers, which is then
//! mapped asynchronously. Once the renderer has waited for that frame anyway (frames in
//! flight), [`GpuTimer::harvest`] reads the mapped buffer: `FrameStats::gpu_us` then
//! holds the timings of frame `gpu_frame`, usually the one before the current frame.
//! Adapters without `TIMESTAMP_QUERY` have no timer and no `gpu_us`.

use crate::stats::Timings;
use bevy_ecs::resource::Resource;
use std::sync::Arc;
use std::sync::atomic::{AtomicU8, Ordering};

/// Passes a frame can time (two timestamps each).
const MAX_PASSES: u32 = 48;
const PENDING: u8 = 0;
const MAPPED: u8 = 1;
const FAILED: u8 = 2;

/// A readback buffer and the frame whose timestamps it holds.
struct Slot {
    buffer: wgpu::Buffer,
    /// `(frame, pass names)` while in use.
    frame: Option<(u64, Vec<&'static str>)>,
    /// Whether `map_async` was called for the current use.
    requested: bool,
    state: Arc<AtomicU8>,
}

/// The timestamp query set and its readback ring.
#[derive(Resource)]
pub(crate) struct GpuTimer {
    pub query_set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    slots: [Slot; 2],
    period_ns: f32,
    /// Passes timed in the frame being recorded (cleared when a frame fails).
    pub passes: Vec<&'static str>,
}

impl GpuTimer {
    /// A timer, or `None` when the device has no timestamp queries.
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue) -> Option<Self> {
        if !device.features().contains(wgpu::Features::TIMESTAMP_QUERY) {
            return None;
        }
        let bytes = (2 * MAX_PASSES * 8) as u64;
        let slot = || Slot {
            buffer: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("timestamps readback"),
                size: bytes,
                usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                mapped_at_creation: false,
            }),
            frame: None,
            requested: false,
            state: Arc::new(AtomicU8::new(PENDING)),
        };
        Some(Self {
            query_set: device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("pass timestamps"),
                ty: wgpu::QueryType::Timestamp,
                count: 2 * MAX_PASSES,
            }),
            resolve: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("timestamps"),
                size: bytes,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            }),
            slots: [slot(), slot()],
            period_ns: queue.get_timestamp_period(),
            passes: Vec::new(),
        })
    }

    /// The timestamp writes of the next pass, or `None` when no slot is free this frame
    /// (that frame then goes untimed).
    /// Passes this frame can still time.
    pub fn free_passes(&self) -> u32 {
        MAX_PASSES.saturating_sub(self.passes.len() as u32)
    }

    pub fn pass_writes(
        &mut self,
        name: &'static str,
    ) -> Option<wgpu::RenderPassTimestampWrites<'_>> {
        if self.passes.len() as u32 >= MAX_PASSES || self.free_slot().is_none() {
            return None;
        }
        let index = 2 * self.passes.len() as u32;
        self.passes.push(name);
        Some(wgpu::RenderPassTimestampWrites {
            query_set: &self.query_set,
            beginning_of_pass_write_index: Some(index),
            end_of_pass_write_index: Some(index + 1),
        })
    }

    fn free_slot(&self) -> Option<usize> {
        self.slots.iter().position(|s| s.frame.is_none())
    }

    /// Resolves this frame's timestamps into a free readback buffer.
    pub fn resolve(&mut self, encoder: &mut wgpu::CommandEncoder, frame: u64) {
        let Some(i) = self.free_slot() else {
            self.passes.clear();
            return;
        };
        if self.passes.is_empty() {
            return;
        }
        let count = 2 * self.passes.len() as u32;
        encoder.resolve_query_set(&self.query_set, 0..count, &self.resolve, 0);
        encoder.copy_buffer_to_buffer(&self.resolve, 0, &self.slots[i].buffer, 0, count as u64 * 8);
        self.slots[i].frame = Some((frame, std::mem::take(&mut self.passes)));
    }

    /// After submit: asks for the buffers just filled to be mapped once the GPU is done.
    pub fn request_maps(&mut self) {
        for slot in &mut self.slots {
            if slot.frame.is_some() && !slot.requested {
                slot.requested = true;
                slot.state = Arc::new(AtomicU8::new(PENDING));
                let flag = slot.state.clone();
                slot.buffer
                    .slice(..)
                    .map_async(wgpu::MapMode::Read, move |result| {
                        flag.store(
                            if result.is_ok() { MAPPED } else { FAILED },
                            Ordering::Release,
                        );
                    });
            }
        }
    }

    /// The newest finished frame's pass timings (µs), if a mapped buffer holds one;
    /// frees every finished buffer.
    pub fn harvest(&mut self) -> Option<(u64, Timings)> {
        let mut newest: Option<(u64, Timings)> = None;
        for slot in &mut self.slots {
            let state = slot.state.load(Ordering::Acquire);
            if slot.frame.is_none() || !slot.requested || state == PENDING {
                continue;
            }
            let (frame, passes) = slot.frame.take().unwrap_or_default();
            if state == MAPPED {
                let times: Vec<u64> = {
                    let view = slot.buffer.slice(..).get_mapped_range();
                    match view {
                        Ok(view) => bytemuck::cast_slice::<u8, u64>(&view).to_vec(),
                        Err(_) => Vec::new(),
                    }
                };
                slot.buffer.unmap();
                let mut timings = Timings::default();
                for (i, name) in passes.iter().enumerate() {
                    if let (Some(&start), Some(&end)) = (times.get(2 * i), times.get(2 * i + 1)) {
                        let ns = end.saturating_sub(start) as f64 * self.period_ns as f64;
                        timings.add(name, ns / 1e3);
                    }
                }
                if newest.as_ref().is_none_or(|(f, _)| frame > *f) {
                    newest = Some((frame, timings));
                }
            }
            slot.requested = false;
        }
        newest
    }
}
