//! A small ring of readback buffers, so that counters and timestamps come
//! back to the CPU without anyone waiting for the GPU.
//!
//! At the end of frame N its sources are copied into a free slot
//! ([`ReadbackRing::record`]); at the start of frame N + 1, when frame N's
//! commands have been submitted, the slot is mapped
//! ([`ReadbackRing::map_submitted`]); whenever the GPU has finished it, a
//! non-blocking poll lets [`ReadbackRing::harvest`] take the bytes. When
//! every slot is still in flight (the GPU is several frames behind) the
//! frame's copy is skipped and counted in [`ReadbackRing::dropped`]:
//! statistics may be missing, nothing waits.

use std::sync::atomic::{AtomicU8, Ordering};
use std::sync::Arc;

const FREE: u8 = 0;
const RECORDED: u8 = 1;
const MAPPING: u8 = 2;
const READY: u8 = 3;
const FAILED: u8 = 4;

struct Slot<T> {
    buffer: wgpu::Buffer,
    state: Arc<AtomicU8>,
    payload: Option<T>,
}

/// Readback slots of `size` bytes, each carrying a CPU payload `T` (what
/// the frame knew when it was recorded) alongside the GPU bytes.
pub struct ReadbackRing<T> {
    slots: Vec<Slot<T>>,
    size: u64,
    dropped: u64,
}

impl<T> ReadbackRing<T> {
    /// `slots` buffers of `size` bytes (rounded up to 4) labelled `label`.
    pub fn new(device: &wgpu::Device, label: &str, size: u64, slots: usize) -> Self {
        let size = size.max(4).next_multiple_of(wgpu::COPY_BUFFER_ALIGNMENT);
        let slots = (0..slots.max(1))
            .map(|_| Slot {
                buffer: device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(label),
                    size,
                    usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                }),
                state: Arc::new(AtomicU8::new(FREE)),
                payload: None,
            })
            .collect();
        Self { slots, size, dropped: 0 }
    }

    /// Bytes per slot.
    pub fn slot_size(&self) -> u64 {
        self.size
    }

    /// Records copies of `sources` (buffer, source offset, slot offset,
    /// bytes) into a free slot with `payload`. False (and nothing recorded)
    /// when every slot is in flight.
    pub fn record(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        sources: &[(&wgpu::Buffer, u64, u64, u64)],
        payload: T,
    ) -> bool {
        let Some(slot) = self.slots.iter_mut().find(|s| s.state.load(Ordering::Acquire) == FREE) else {
            self.dropped += 1;
            return false;
        };
        for &(buffer, offset, at, bytes) in sources {
            debug_assert!(at + bytes <= self.size, "readback sources exceed the slot");
            encoder.copy_buffer_to_buffer(buffer, offset, &slot.buffer, at, bytes);
        }
        slot.payload = Some(payload);
        slot.state.store(RECORDED, Ordering::Release);
        true
    }

    /// Starts mapping every recorded slot. Call it only when the command
    /// buffers that wrote them have been submitted (the next frame's start).
    pub fn map_submitted(&mut self) {
        for slot in &mut self.slots {
            if slot.state.load(Ordering::Acquire) != RECORDED {
                continue;
            }
            slot.state.store(MAPPING, Ordering::Release);
            let state = slot.state.clone();
            slot.buffer.slice(..).map_async(wgpu::MapMode::Read, move |r| {
                state.store(if r.is_ok() { READY } else { FAILED }, Ordering::Release);
            });
        }
    }

    /// The slots whose mapping has finished since the last call, as
    /// (payload, bytes); their slots are free again. Never waits: call
    /// `device.poll(wgpu::PollType::Poll)` first to run the callbacks.
    pub fn harvest(&mut self) -> Vec<(T, Vec<u8>)> {
        let mut out = Vec::new();
        for slot in &mut self.slots {
            match slot.state.load(Ordering::Acquire) {
                READY => {
                    let bytes = slot
                        .buffer
                        .slice(..)
                        .get_mapped_range()
                        .map(|r| r.to_vec())
                        .unwrap_or_default();
                    slot.buffer.unmap();
                    if let (Some(p), false) = (slot.payload.take(), bytes.is_empty()) {
                        out.push((p, bytes));
                    }
                    slot.state.store(FREE, Ordering::Release);
                }
                FAILED => {
                    // A lost device or an unsubmitted frame: the readback is dropped.
                    slot.payload = None;
                    self.dropped += 1;
                    slot.state.store(FREE, Ordering::Release);
                }
                _ => {}
            }
        }
        out
    }

    /// Slots recorded or mapping, not yet harvested.
    pub fn in_flight(&self) -> usize {
        self.slots
            .iter()
            .filter(|s| s.state.load(Ordering::Acquire) != FREE)
            .count()
    }

    /// Frames whose readback was skipped (every slot busy) or failed.
    pub fn dropped(&self) -> u64 {
        self.dropped
    }
}
