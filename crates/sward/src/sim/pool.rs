//! The GPU slot pool of refined meshes (§5.2): slots are taken on a clump's
//! first contact and returned when it has recovered. A free stack of slot
//! indices with an atomic top; when it is empty further contacts are
//! counted as overflow and those clumps stay undeformed.

use crate::field::clump::NO_SLOT;
use crate::sim::gpu_types::{PoolCounters, SlotInfo};
use crate::{GpuContext, Result};
use wgpu::util::DeviceExt;

/// Buffers of the pool.
pub struct SlotPool {
    /// One [`SlotInfo`] per slot.
    pub info: wgpu::Buffer,
    /// Per slot `rows * cols` `vec4` current refined vertices, then as many
    /// at the last contact (`refined_index`, `contact_index` in
    /// `shaders/collision.wgsl`).
    pub vertices: wgpu::Buffer,
    /// Free stack of slot indices.
    pub free: wgpu::Buffer,
    /// [`PoolCounters`].
    pub counters: wgpu::Buffer,
    /// Slots in the pool.
    pub capacity: u32,
}

impl SlotPool {
    /// A pool of `capacity` slots of `verts` vertices each.
    pub fn new(ctx: &GpuContext, capacity: u32, verts: u32) -> Result<Self> {
        let bytes = capacity as u64 * verts as u64 * 16 * 2;
        ctx.check_buffer_size(
            "the refined-mesh pool (pool capacity x rows x columns x 32 bytes)",
            bytes,
        )?;
        let device = &ctx.device;
        let storage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST;
        let empty = |label| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: bytes.max(16),
                usage: storage,
                mapped_at_creation: false,
            })
        };
        let info: Vec<SlotInfo> = vec![
            SlotInfo {
                clump: NO_SLOT,
                ..Default::default()
            };
            capacity.max(1) as usize
        ];
        // Slot 0 on top of the stack, so low slots are used first and the
        // refined-mesh draw (up to the high-water mark) stays short.
        let free: Vec<u32> = (0..capacity.max(1)).rev().collect();
        let counters = PoolCounters {
            free_count: capacity as i32,
            ..Default::default()
        };
        let init = |label, contents: &[u8]| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage: storage,
            })
        };
        ctx.allocate("the refined-mesh pool", bytes, || Self {
            info: init("sward slot info", bytemuck::cast_slice(&info)),
            vertices: empty("sward refined vertices (current, at contact)"),
            free: init("sward free slots", bytemuck::cast_slice(&free)),
            counters: init("sward pool counters", bytemuck::bytes_of(&counters)),
            capacity,
        })
    }

    /// Bytes of GPU memory the pool holds.
    pub fn bytes(&self) -> u64 {
        self.info.size() + self.vertices.size() + self.free.size() + self.counters.size()
    }
}

/// One half of each slot's `2 * verts` vertices read from the vertex
/// buffer: 0 the current ones, 1 those at the last contact.
pub fn half_of(both: &[[f32; 4]], verts: usize, half: usize) -> Vec<[f32; 4]> {
    both.chunks_exact(2 * verts.max(1))
        .flat_map(|slot| slot[half * verts..(half + 1) * verts].iter().copied())
        .collect()
}
