//! A small ring of readback buffers, so that counters and timestamps come
//! back to the CPU without anyone waiting for the GPU.
//!
//! At the end of frame N its sources are copied into a slot
//! ([`ReadbackRing::record`]); at the start of frame N + 1, when frame N's
//! commands have been submitted, the slot is mapped
//! ([`ReadbackRing::map_submitted`]); whenever the GPU has finished it, a
//! non-blocking poll lets [`ReadbackRing::harvest`] take the bytes. When
//! every slot is still in flight (the GPU is several frames behind) the
//! oldest frame's readback is given up for the newest, and counted in
//! [`ReadbackRing::dropped`]: old statistics may be missing, nothing waits,
//! and the latest frames always come back.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

const FREE: u64 = 0;
const RECORDED: u64 = 1;
const MAPPING: u64 = 2;
const READY: u64 = 3;
const FAILED: u64 = 4;

/// A slot's state in the low byte, its generation above: a map callback
/// of a slot that was given up and reused finds another generation and
/// changes nothing.
struct State(Arc<AtomicU64>);

impl State {
    fn get(&self) -> (u64, u64) {
        let v = self.0.load(Ordering::Acquire);
        (v >> 8, v & 0xff)
    }

    fn set(&self, generation: u64, state: u64) {
        self.0.store(generation << 8 | state, Ordering::Release);
    }
}

struct Slot<T> {
    buffer: wgpu::Buffer,
    state: State,
    generation: u64,
    /// Order of recording, to find the oldest slot.
    sequence: u64,
    payload: Option<T>,
}

/// Readback slots of `size` bytes, each carrying a CPU payload `T` (what
/// the frame knew when it was recorded) alongside the GPU bytes.
pub struct ReadbackRing<T> {
    slots: Vec<Slot<T>>,
    size: u64,
    dropped: u64,
    sequence: u64,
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
                state: State(Arc::new(AtomicU64::new(FREE))),
                generation: 0,
                sequence: 0,
                payload: None,
            })
            .collect();
        Self {
            slots,
            size,
            dropped: 0,
            sequence: 0,
        }
    }

    /// Records copies of `sources` (buffer, source offset, slot offset,
    /// bytes) into a free slot with `payload`; when none is free, the
    /// oldest frame's readback is given up (its mapping aborted) for this one.
    pub fn record<'b>(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        sources: impl IntoIterator<Item = (&'b wgpu::Buffer, u64, u64, u64)>,
        payload: T,
    ) {
        let free = self.slots.iter().position(|s| s.state.get().1 == FREE);
        let i = match free {
            Some(i) => i,
            None => {
                let oldest = (0..self.slots.len())
                    .min_by_key(|&i| self.slots[i].sequence)
                    .unwrap_or(0);
                let slot = &mut self.slots[oldest];
                if matches!(slot.state.get().1, MAPPING | READY) {
                    // Aborts a pending mapping; its callback sees another generation.
                    slot.buffer.unmap();
                }
                slot.payload = None;
                self.dropped += 1;
                oldest
            }
        };
        self.sequence += 1;
        let slot = &mut self.slots[i];
        for (buffer, offset, at, bytes) in sources {
            debug_assert!(at + bytes <= self.size, "readback sources exceed the slot");
            encoder.copy_buffer_to_buffer(buffer, offset, &slot.buffer, at, bytes);
        }
        slot.generation += 1;
        slot.sequence = self.sequence;
        slot.payload = Some(payload);
        slot.state.set(slot.generation, RECORDED);
    }

    /// Starts mapping every recorded slot. Call it only when the command
    /// buffers that wrote them have been submitted (the next frame's start).
    pub fn map_submitted(&mut self) {
        for slot in &mut self.slots {
            if slot.state.get().1 != RECORDED {
                continue;
            }
            let generation = slot.generation;
            slot.state.set(generation, MAPPING);
            let state = slot.state.0.clone();
            slot.buffer.slice(..).map_async(wgpu::MapMode::Read, move |r| {
                let done = if r.is_ok() { READY } else { FAILED };
                let _ = state.compare_exchange(
                    generation << 8 | MAPPING,
                    generation << 8 | done,
                    Ordering::AcqRel,
                    Ordering::Acquire,
                );
            });
        }
    }

    /// The slots whose mapping has finished since the last call, as
    /// (payload, bytes), oldest first; their slots are free again. Never
    /// waits: call `device.poll(wgpu::PollType::Poll)` first to run the callbacks.
    pub fn harvest(&mut self) -> Vec<(T, Vec<u8>)> {
        let mut out = Vec::new();
        self.harvest_each(|p, bytes| out.push((p, bytes.to_vec())));
        out
    }

    /// [`ReadbackRing::harvest`] without copying: `f` gets each finished
    /// slot's payload and mapped bytes, oldest first (nothing allocated).
    pub fn harvest_each(&mut self, mut f: impl FnMut(T, &[u8])) {
        let mut after = None;
        // The slots in sequence order: a few, so each turn finds the next.
        while let Some(i) = (0..self.slots.len())
            .filter(|&i| after.is_none_or(|a| self.slots[i].sequence > a))
            .min_by_key(|&i| self.slots[i].sequence)
        {
            after = Some(self.slots[i].sequence);
            let slot = &mut self.slots[i];
            match slot.state.get() {
                (g, READY) if g == slot.generation => {
                    if let Ok(range) = slot.buffer.slice(..).get_mapped_range() {
                        if let (Some(p), false) = (slot.payload.take(), range.is_empty()) {
                            f(p, &range);
                        }
                    }
                    slot.payload = None;
                    slot.buffer.unmap();
                    slot.state.set(slot.generation, FREE);
                }
                (g, FAILED) if g == slot.generation => {
                    // A lost device or an unsubmitted frame: the readback is dropped.
                    slot.payload = None;
                    self.dropped += 1;
                    slot.state.set(slot.generation, FREE);
                }
                _ => {}
            }
        }
    }

    /// Slots recorded or mapping, not yet harvested.
    pub fn in_flight(&self) -> usize {
        self.slots.iter().filter(|s| s.state.get().1 != FREE).count()
    }

    /// Frames whose readback was given up (every slot busy) or failed.
    pub fn dropped(&self) -> u64 {
        self.dropped
    }
}
