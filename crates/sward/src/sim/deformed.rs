//! Deformed clumps per octree leaf (issue 18's grass queries), counted on
//! the GPU after each step (`shaders/count_deformed.wgsl`) and read back a
//! frame or more late through a ring of readback buffers, so a query on
//! the CPU never waits for the GPU.

use super::gpu_types::SlotInfo;
use super::pool::SlotPool;
use crate::field::Field;
use crate::gpu::layout::{self, GroupLayout, Slot};
use crate::gpu::ring::ReadbackRing;
use crate::GpuContext;
use wgpu::util::DeviceExt;

/// Mirrors `struct CountParams` in `shaders/count_deformed.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct CountParams {
    /// Slots in the pool.
    pub pool_capacity: u32,
    /// Octree leaves.
    pub leaves: u32,
    /// Padding.
    pub _pad: [u32; 2],
}

/// The count kernel, its buffers and the readback of its counts.
pub struct DeformedCounts {
    pipeline: wgpu::ComputePipeline,
    group: wgpu::BindGroup,
    counts: wgpu::Buffer,
    ring: ReadbackRing<u64>,
    params: CountParams,
    /// The newest counts that arrived, with the step they were counted after.
    latest: Option<(u64, Vec<u32>)>,
}

impl DeformedCounts {
    /// The pass over `pool` for the leaves of `field`'s octree.
    pub fn new(ctx: &GpuContext, pool: &SlotPool, field: &Field) -> Self {
        let device = &ctx.device;
        let first = leaf_first(field);
        let layout = GroupLayout::new(
            device,
            "sward count deformed",
            wgpu::ShaderStages::COMPUTE,
            &[
                Slot::uniform::<CountParams>(),
                Slot::storage::<SlotInfo>(true),
                Slot::storage::<u32>(true),
                Slot::storage::<u32>(false),
            ],
        );
        let pipeline = crate::gpu::pipeline::compute_pipeline(
            device,
            "sward count deformed pipeline",
            &layout.layout,
            &crate::shaders::COUNT_DEFORMED.module(device),
            &[],
        );
        let params = CountParams {
            pool_capacity: pool.capacity,
            leaves: first.len() as u32,
            _pad: [0; 2],
        };
        let init = |label, contents: &[u8], usage| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage,
            })
        };
        let uniform = init(
            "sward count deformed params",
            bytemuck::bytes_of(&params),
            wgpu::BufferUsages::UNIFORM,
        );
        let padded: Vec<u32> = if first.is_empty() { vec![0] } else { first };
        let first_buf = init(
            "sward leaf first clumps",
            bytemuck::cast_slice(&padded),
            wgpu::BufferUsages::STORAGE,
        );
        let bytes = (padded.len() * 4) as u64;
        let counts = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("sward deformed per leaf"),
            size: bytes,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut resources = vec![uniform.as_entire_binding()];
        resources.extend(layout::buffers(&[&pool.info, &first_buf, &counts]));
        let group = layout.group(device, &resources);
        Self {
            pipeline,
            group,
            ring: ReadbackRing::new(device, "sward deformed per leaf readback", bytes, 4),
            counts,
            params,
            latest: None,
        }
    }

    /// Records the count after step `step`'s passes, and its readback.
    pub fn record(&mut self, encoder: &mut wgpu::CommandEncoder, step: u64) {
        encoder.clear_buffer(&self.counts, 0, None);
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("sward count deformed"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &self.group, &[]);
            pass.dispatch_workgroups(self.params.pool_capacity.div_ceil(64).max(1), 1, 1);
        }
        let bytes = self.counts.size();
        self.ring.record(encoder, [(&self.counts, 0, 0, bytes)], step);
    }

    /// Starts mapping the submitted readbacks and keeps the newest arrived
    /// (never waits; call after the frame's submit, e.g. at the next prepare).
    pub fn collect(&mut self, device: &wgpu::Device) {
        self.ring.map_submitted();
        let _ = device.poll(wgpu::PollType::Poll);
        let (n, latest) = (self.params.leaves as usize, &mut self.latest);
        self.ring.harvest_each(|step, bytes| {
            if latest.as_ref().is_none_or(|(s, _)| step >= *s) {
                // The last counts' list is refilled, not made again.
                let mut counts = latest.take().map(|(_, c)| c).unwrap_or_default();
                counts.clear();
                counts.extend(bytes[..n * 4].chunks_exact(4).map(bytemuck::pod_read_unaligned::<u32>));
                *latest = Some((step, counts));
            }
        });
    }

    /// The newest per-leaf counts (in the octree's leaf order) and the step.
    pub fn latest(&self) -> Option<(u64, &[u32])> {
        self.latest.as_ref().map(|(s, c)| (*s, c.as_slice()))
    }
}

/// The first clump of each octree leaf, in leaf order: ascending, an empty
/// leaf sharing its start with the next (a streamed field's leaf `k` is
/// tile slot `k`, at `k * capacity`, filled or not).
pub fn leaf_first(field: &Field) -> Vec<u32> {
    match field.stream() {
        Some(s) => (0..s.slots()).map(|k| k * s.capacity()).collect(),
        None => field.octree.leaves().map(|n| n.clumps.start).collect(),
    }
}

/// CPU port of `shaders/count_deformed.wgsl`.
pub mod cpu {
    use super::SlotInfo;
    use crate::field::clump::NO_SLOT;

    /// Deformed clumps per leaf: each held slot's clump counted in the last
    /// leaf whose first clump is at or before it.
    pub fn count(info: &[SlotInfo], leaf_first: &[u32]) -> Vec<u32> {
        let mut counts = vec![0; leaf_first.len()];
        for s in info {
            if s.clump == NO_SLOT || leaf_first.first().is_none_or(|&f| s.clump < f) {
                continue;
            }
            let k = leaf_first.partition_point(|&f| f <= s.clump) - 1;
            counts[k] += 1;
        }
        counts
    }
}
