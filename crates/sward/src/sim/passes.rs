//! Pipelines of the two GPU passes of the collision system: collision
//! (§5.2-5.4) and recovery (§5.5). Both run over chunks of at most 64
//! clumps taken from the coarse phase's ranges; a collision chunk carries
//! the colliders its octree leaf met, so a clump is tested against the few
//! colliders near it, not against every collider.

use crate::gpu::layout::{self, GroupLayout, Slot};
use std::ops::Range;

/// Clumps per workgroup.
pub const CHUNK: u32 = 64;

/// Words of a chunk's header in the work list.
pub const CHUNK_WORDS: usize = 4;

/// A pass's work list, as `shaders/chunks.wgsl` reads it: one header
/// (first clump, count <= 64, offset and length of its collider list in
/// `words`) per chunk, one workgroup each, then the collider lists.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct WorkList {
    /// Chunks (workgroups).
    pub chunks: u32,
    /// Headers, then lists.
    pub words: Vec<u32>,
}

impl WorkList {
    /// Splits clump ranges into chunks of at most 64 clumps; range k's
    /// chunks carry `lists(k)` (the recover pass's are empty). Refills this
    /// list, reusing its words' allocation: the chunk headers, then each
    /// range's list.
    pub fn fill<'a>(&mut self, ranges: &[Range<u32>], lists: impl Fn(usize) -> &'a [u32]) {
        self.chunks = ranges.iter().map(|r| r.len().div_ceil(CHUNK as usize) as u32).sum();
        self.words.clear();
        let mut at = self.chunks as usize * CHUNK_WORDS;
        for (k, r) in ranges.iter().enumerate() {
            let n_list = lists(k).len();
            let mut s = r.start;
            while s < r.end {
                let n = (r.end - s).min(CHUNK);
                self.words.extend_from_slice(&[s, n, at as u32, n_list as u32]);
                s += n;
            }
            at += n_list;
        }
        for k in 0..ranges.len() {
            self.words.extend_from_slice(lists(k));
        }
    }
}

/// Workgroup grid for `n` chunks (x at most 65535).
pub fn dispatch_size(n: u32) -> (u32, u32) {
    let x = n.clamp(1, 65535);
    (x, n.div_ceil(x).max(1))
}

/// The two compute pipelines and their shared bind group layout.
pub struct SimPipelines {
    /// Collision pass.
    pub collide: wgpu::ComputePipeline,
    /// Recover pass.
    pub recover: wgpu::ComputePipeline,
    /// Layout of both (bindings 0-12 of `collide.wgsl`).
    pub layout: GroupLayout,
}

/// Bindings 0-12 of `collide.wgsl` and `recover.wgsl`, in order: params,
/// clumps, collider records, cube maps, work list, slot info, refined
/// vertices (current and at contact), free stack, pool counters, lasting
/// trails (eight storage buffers, WebGPU's default limit a stage), the
/// distance volumes, the ground's heights (a texture: no storage buffer
/// is left), the fine distance volumes.
fn slots() -> [Slot; 13] {
    use super::gpu_types::{ColliderGpu, PoolCounters, SimParams, SlotInfo};
    [
        Slot::uniform::<SimParams>(),
        Slot::storage::<crate::Clump>(false),
        Slot::storage::<ColliderGpu>(true),
        Slot::texture(wgpu::TextureSampleType::Uint, wgpu::TextureViewDimension::D2Array),
        Slot::storage::<u32>(true),
        Slot::storage::<SlotInfo>(false),
        Slot::storage::<[f32; 4]>(false),
        Slot::storage::<u32>(false),
        Slot::storage::<PoolCounters>(false),
        Slot::storage::<crate::field::trail::Trail>(false),
        Slot::texture(
            wgpu::TextureSampleType::Float { filterable: false },
            wgpu::TextureViewDimension::D3,
        ),
        Slot::texture(
            wgpu::TextureSampleType::Float { filterable: false },
            wgpu::TextureViewDimension::D2,
        ),
        Slot::texture(
            wgpu::TextureSampleType::Float { filterable: false },
            wgpu::TextureViewDimension::D3,
        ),
    ]
}

impl SimPipelines {
    /// Compiles both kernels.
    pub fn new(device: &wgpu::Device) -> Self {
        let layout = GroupLayout::new(device, "sward collision", wgpu::ShaderStages::COMPUTE, &slots());
        let make = |label, kernel: &crate::shaders::Kernel| {
            crate::gpu::pipeline::compute_pipeline(device, label, &layout.layout, &kernel.module(device), &[])
        };
        Self {
            collide: make("sward collision pipeline", &crate::shaders::COLLIDE),
            recover: make("sward recover pipeline", &crate::shaders::RECOVER),
            layout,
        }
    }
}

/// One of the simulation's two passes (collision, recover): its name (the
/// label and the timer's), parameters, work list and bind group.
pub struct WorkPass {
    /// "collision" or "recover".
    pub name: &'static str,
    /// "sward {name} pass", made once (the frame path allocates nothing).
    pub label: String,
    /// [`super::gpu_types::SimParams`] of the pass.
    pub params: wgpu::Buffer,
    /// Its work list (chunks of clump indices).
    pub chunks: wgpu::Buffer,
    /// Bindings 0-9 of `collide.wgsl` / `recover.wgsl` (`None`: to be made).
    pub group: Option<wgpu::BindGroup>,
}

impl WorkPass {
    /// The pass's buffers, with room for 1024 chunks without lists.
    pub fn new(device: &wgpu::Device, name: &'static str) -> Self {
        let buffer = |what: &str, size, usage| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(&format!("sward {name} {what}")),
                size,
                usage: usage | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let psize = std::mem::size_of::<super::gpu_types::SimParams>() as u64;
        Self {
            name,
            label: format!("sward {name} pass"),
            params: buffer("params", psize, wgpu::BufferUsages::UNIFORM),
            chunks: buffer("chunks", 16 * 1024, wgpu::BufferUsages::STORAGE),
            group: None,
        }
    }

    /// Grows the work list to hold `bytes` (its bind group is made again).
    pub fn ensure_capacity(&mut self, ctx: &crate::GpuContext, bytes: u64) -> crate::Result<()> {
        if self.chunks.size() < bytes {
            ctx.check_buffer_size("the collision work list", bytes)?;
            self.chunks = ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(&format!("sward {} chunks", self.name)),
                size: bytes.next_power_of_two(),
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            self.group = None;
        }
        Ok(())
    }
}

/// The bind group of a simulation pass: `buffers` at bindings 0-2 and 4-9
/// (params, clumps, colliders, chunks, slot info, vertices, free stack,
/// counters, trails), then `textures`: the cube maps at 3, the distance
/// volumes at 10, the fine distance volumes at 12, the ground's heights at
/// 11 (see `slots`).
pub fn bind_group(
    device: &wgpu::Device,
    layout: &GroupLayout,
    name: &str,
    buffers: [&wgpu::Buffer; 9],
    [cube_maps, volumes, fine_volumes, ground]: [&wgpu::TextureView; 4],
) -> wgpu::BindGroup {
    let mut resources = layout::buffers(&buffers);
    resources.insert(3, wgpu::BindingResource::TextureView(cube_maps));
    resources.push(wgpu::BindingResource::TextureView(volumes));
    resources.push(wgpu::BindingResource::TextureView(ground));
    resources.push(wgpu::BindingResource::TextureView(fine_volumes));
    layout.group_labelled(device, &format!("sward {name} bind group"), &resources)
}
