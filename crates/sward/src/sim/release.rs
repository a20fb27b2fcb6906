//! Runtime edits (issue 18): a tile generated again in its slot loses its
//! clumps, so the refined meshes they held go back to the pool first
//! (`shaders/release_slots.wgsl`), recorded before the generation in the
//! same encoder. Without it those pool slots would stay owned by clumps
//! that no longer exist, and be drawn over the new ones.

use super::gpu_types::{PoolCounters, SlotInfo};
use super::pool::SlotPool;
use crate::gpu::layout::{self, GroupLayout, Slot};
use crate::{GpuContext, Result};

/// Mirrors `struct ReleaseParams` in `shaders/release_slots.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ReleaseParams {
    /// Clumps per tile slot of the field.
    pub tile_capacity: u32,
    /// Slots in the pool.
    pub pool_capacity: u32,
    /// Padding.
    pub _pad: [u32; 2],
}

/// The release kernel, its buffers and bind group.
pub struct ReleasePass {
    pipeline: wgpu::ComputePipeline,
    params: wgpu::Buffer,
    mask: wgpu::Buffer,
    group: wgpu::BindGroup,
    pool_capacity: u32,
    /// Tile slots released since the last record.
    pending: Vec<u32>,
}

impl ReleasePass {
    /// The pass over `pool` for a field of `tile_slots` slots.
    pub fn new(ctx: &GpuContext, pool: &SlotPool, tile_slots: u32) -> Result<Self> {
        let device = &ctx.device;
        let layout = GroupLayout::new(
            device,
            "sward release slots",
            wgpu::ShaderStages::COMPUTE,
            &[
                Slot::uniform::<ReleaseParams>(),
                Slot::storage::<u32>(true),
                Slot::storage::<SlotInfo>(false),
                Slot::storage::<u32>(false),
                Slot::storage::<PoolCounters>(false),
            ],
        );
        let pipeline = crate::gpu::pipeline::compute_pipeline(
            device,
            "sward release slots pipeline",
            &layout.layout,
            &crate::shaders::RELEASE_SLOTS.module(device),
            &[],
        );
        let buffer = |label, size, usage| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: usage | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let params = buffer(
            "sward release slots params",
            std::mem::size_of::<ReleaseParams>() as u64,
            wgpu::BufferUsages::UNIFORM,
        );
        let mask = buffer(
            "sward released tile slots",
            (tile_slots.div_ceil(32).max(1) * 4) as u64,
            wgpu::BufferUsages::STORAGE,
        );
        let mut resources = vec![params.as_entire_binding()];
        resources.extend(layout::buffers(&[&mask, &pool.info, &pool.free, &pool.counters]));
        let group = layout.group(device, &resources);
        Ok(Self {
            pipeline,
            params,
            mask,
            group,
            pool_capacity: pool.capacity,
            pending: Vec::new(),
        })
    }

    /// Queues the tile slots whose clumps are about to be generated again.
    pub fn queue(&mut self, slots: &[u32]) {
        self.pending.extend_from_slice(slots);
    }

    /// Writes the queued slots and records the release (nothing without any).
    pub fn record(&mut self, queue: &wgpu::Queue, encoder: &mut wgpu::CommandEncoder, tile_capacity: u32) {
        if self.pending.is_empty() {
            return;
        }
        let words = (self.mask.size() / 4) as usize;
        let mask = cpu::mask(&self.pending, words);
        self.pending.clear();
        let p = ReleaseParams {
            tile_capacity: tile_capacity.max(1),
            pool_capacity: self.pool_capacity,
            _pad: [0; 2],
        };
        queue.write_buffer(&self.params, 0, bytemuck::bytes_of(&p));
        queue.write_buffer(&self.mask, 0, bytemuck::cast_slice(&mask));
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("sward release slots"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.group, &[]);
        pass.dispatch_workgroups(self.pool_capacity.div_ceil(64).max(1), 1, 1);
    }
}

/// CPU port of `shaders/release_slots.wgsl`.
pub mod cpu {
    use super::*;
    use crate::field::clump::NO_SLOT;

    /// The bit mask of `slots` in `words` words.
    pub fn mask(slots: &[u32], words: usize) -> Vec<u32> {
        let mut m = vec![0u32; words.max(1)];
        for &s in slots {
            if let Some(w) = m.get_mut((s / 32) as usize) {
                *w |= 1 << (s % 32);
            }
        }
        m
    }

    /// Frees the pool slots whose clump lies in a tile slot set in `mask`:
    /// their owner becomes `NO_SLOT` and they are pushed on `free` at
    /// `counters.free_count` (in slot order; the kernel's order varies).
    pub fn release(
        p: &ReleaseParams,
        mask: &[u32],
        info: &mut [SlotInfo],
        free: &mut [u32],
        counters: &mut PoolCounters,
    ) {
        for slot in 0..p.pool_capacity.min(info.len() as u32) {
            let clump = info[slot as usize].clump;
            if clump == NO_SLOT {
                continue;
            }
            let tile = clump / p.tile_capacity;
            if mask
                .get((tile / 32) as usize)
                .is_some_and(|w| w & (1 << (tile % 32)) != 0)
            {
                info[slot as usize].clump = NO_SLOT;
                free[counters.free_count as usize] = slot;
                counters.free_count += 1;
            }
        }
    }
}
