//! Lasting trails of evicted tiles (issue 30): a streamed field's tile that
//! leaves the pool while its trails can still show takes them with it, and
//! gets them back when it streams in again, in whatever slot.
//!
//! A tile generated again holds the same clumps in the same order
//! ([`super::stream`]), so a trail is filed by its clump's index within the
//! tile. On eviction the slot's trail words are copied on the GPU into a
//! staging buffer (submitted before the slot is cleared or refilled) and
//! read back without waiting; only the clumps with a trail are kept, as
//! (index, trail) pairs: 12 bytes a trailed clump on the CPU, nothing for
//! the rest. A tile that comes back before its read-back has landed waits
//! for it (rare: it must leave the prefetch disc and re-enter the radius
//! within a frame or two).

use super::trail::Trail;
use crate::{Error, GpuContext, Result};
use std::collections::HashMap;
use std::sync::atomic::{AtomicU8, Ordering};
use std::sync::Arc;

/// One evicted tile's trails.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ArchivedTrails {
    /// Simulation clock (s) of the tile's last contact.
    pub last_contact: f64,
    /// (clump index within the tile, trail) of each trailed clump, ascending.
    pub trails: Vec<(u32, Trail)>,
}

impl ArchivedTrails {
    /// The tile's trail words, `capacity` of them (zero where none).
    pub fn expand(&self, capacity: u32) -> Vec<Trail> {
        let mut out = vec![Trail::NONE; capacity as usize];
        for &(i, t) in &self.trails {
            if let Some(w) = out.get_mut(i as usize) {
                *w = t;
            }
        }
        out
    }
}

/// Read-back states of a staging buffer.
const MAPPING: u8 = 0;
const MAPPED: u8 = 1;
const FAILED: u8 = 2;

/// Evicted tiles copied to a staging buffer, on their way to the CPU.
struct PendingRead {
    buffer: wgpu::Buffer,
    /// (tile, last contact) of each slot-sized range of `buffer`, in order.
    tiles: Vec<(u32, f64)>,
    state: Arc<AtomicU8>,
}

/// The trails of the tiles evicted from a streamed field's pool.
#[derive(Default)]
pub struct TrailArchive {
    stored: HashMap<u32, ArchivedTrails>,
    pending: Vec<PendingRead>,
}

impl TrailArchive {
    /// Copies the trails of `slots` ((slot, tile, last contact) each) out of
    /// `trails`, `capacity` words a slot, and starts reading them back.
    /// Submits the copy at once, so a later `write_buffer` to those slots
    /// (their clearing or refill) cannot overtake it.
    pub fn evict(&mut self, ctx: &GpuContext, trails: &wgpu::Buffer, capacity: u32, slots: &[(u32, u32, f64)]) {
        if slots.is_empty() {
            return;
        }
        let bytes = capacity as u64 * std::mem::size_of::<Trail>() as u64;
        let buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("sward evicted trails staging"),
            size: bytes * slots.len() as u64,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut enc = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("sward evicted trails copy"),
        });
        for (i, &(slot, _, _)) in slots.iter().enumerate() {
            enc.copy_buffer_to_buffer(trails, slot as u64 * bytes, &buffer, i as u64 * bytes, bytes);
        }
        ctx.queue.submit([enc.finish()]);
        let state = Arc::new(AtomicU8::new(MAPPING));
        let done = state.clone();
        buffer.slice(..).map_async(wgpu::MapMode::Read, move |r| {
            done.store(if r.is_ok() { MAPPED } else { FAILED }, Ordering::Release);
        });
        for &(_, tile, _) in slots {
            // A tile evicted again replaces what an older read-back holds.
            self.stored.remove(&tile);
        }
        self.pending.push(PendingRead {
            buffer,
            tiles: slots.iter().map(|&(_, t, c)| (t, c)).collect(),
            state,
        });
    }

    /// Files the read-backs that have landed (polls the device, never waits).
    pub fn collect(&mut self, ctx: &GpuContext, capacity: u32) -> Result<()> {
        if self.pending.is_empty() {
            return Ok(());
        }
        let _ = ctx.device.poll(wgpu::PollType::Poll);
        self.file_landed(capacity)
    }

    fn file_landed(&mut self, capacity: u32) -> Result<()> {
        let mut i = 0;
        while i < self.pending.len() {
            match self.pending[i].state.load(Ordering::Acquire) {
                MAPPING => i += 1,
                state => {
                    let p = self.pending.remove(i);
                    if state == FAILED {
                        return Err(Error::Gpu {
                            during: "reading back the trails of evicted tiles".into(),
                            message: "the staging buffer could not be mapped".into(),
                        });
                    }
                    self.file(&p, capacity)?;
                }
            }
        }
        Ok(())
    }

    fn file(&mut self, p: &PendingRead, capacity: u32) -> Result<()> {
        {
            let view = p.buffer.slice(..).get_mapped_range().map_err(|e| Error::Gpu {
                during: "reading back the trails of evicted tiles".into(),
                message: e.to_string(),
            })?;
            let words: &[Trail] = bytemuck::cast_slice(&view);
            for (chunk, &(tile, last_contact)) in words.chunks_exact(capacity as usize).zip(&p.tiles) {
                let trails: Vec<(u32, Trail)> = chunk
                    .iter()
                    .enumerate()
                    .filter(|(_, t)| t.since != 0)
                    .map(|(i, &t)| (i as u32, t))
                    .collect();
                if !trails.is_empty() {
                    self.stored.insert(tile, ArchivedTrails { last_contact, trails });
                }
            }
        }
        p.buffer.unmap();
        Ok(())
    }

    /// Takes `tile`'s trails out of the archive (it streams in again),
    /// waiting for its read-back if that has not landed yet.
    pub fn take(&mut self, ctx: &GpuContext, capacity: u32, tile: u32) -> Result<Option<ArchivedTrails>> {
        if self.pending.iter().any(|p| p.tiles.iter().any(|&(t, _)| t == tile)) {
            ctx.wait_idle()?;
            self.file_landed(capacity)?;
        }
        Ok(self.stored.remove(&tile))
    }

    /// Drops the tiles whose every trail has recovered by `clock` (s), with
    /// trails recovering over `duration` s.
    pub fn forget_recovered(&mut self, clock: f64, duration: f32) {
        self.stored
            .retain(|_, a| a.last_contact + duration as f64 * 1.05 + 0.1 >= clock);
    }

    /// Tiles whose trails are filed here.
    pub fn tiles(&self) -> usize {
        self.stored.len()
    }

    /// The archived trails of `tile`, if filed (read-backs landed so far).
    pub fn get(&self, tile: u32) -> Option<&ArchivedTrails> {
        self.stored.get(&tile)
    }

    /// Bytes of CPU memory the filed trails take (12 a trailed clump).
    pub fn bytes(&self) -> u64 {
        self.stored
            .values()
            .map(|a| (a.trails.len() * std::mem::size_of::<(u32, Trail)>()) as u64)
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn expand_puts_each_trail_at_its_clump() {
        let a = ArchivedTrails {
            last_contact: 3.0,
            trails: vec![(1, Trail { dir: 7, since: 9 }), (4, Trail { dir: 2, since: 5 })],
        };
        let w = a.expand(6);
        assert_eq!(w.len(), 6);
        assert_eq!(w[1], Trail { dir: 7, since: 9 });
        assert_eq!(w[4], Trail { dir: 2, since: 5 });
        assert_eq!(w.iter().filter(|t| t.since != 0).count(), 2);
    }

    #[test]
    fn recovered_tiles_are_forgotten() {
        let mut a = TrailArchive::default();
        a.stored.insert(
            1,
            ArchivedTrails {
                last_contact: 10.0,
                trails: vec![(0, Trail { dir: 1, since: 1 })],
            },
        );
        a.forget_recovered(100.0, 3600.0);
        assert_eq!(a.tiles(), 1);
        a.forget_recovered(10.0 + 3600.0 * 1.06, 3600.0);
        assert_eq!(a.tiles(), 0);
    }
}
