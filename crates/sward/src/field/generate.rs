//! Paper §4: procedural generation of the clumps, one workgroup per tile
//! (`shaders/generate.wgsl`), and its CPU port ([`cpu`]).
//!
//! Candidates lie on one grid of `cells` over the whole terrain (about
//! `density` cells per m², the same whatever the tiles), one per cell,
//! jittered inside it; each tile holds the cells whose lower edge lies in
//! it. A candidate survives with probability equal to the extent map at its
//! cell, so the density is `density * extent` clumps per m². Every random
//! number is a PCG hash of the seed and the candidate's global cell, so a
//! field holds the same clumps for a seed whatever the tile size.

use crate::field::clump::{pack2x16float, pack_orientation, Clump, NO_SLOT};
use crate::gpu::layout::{self, GroupLayout, Slot};
use crate::scene::{LayoutMaps, Terrain};
use crate::{gpu::readback, Error, GpuContext, Result};
use glam::{UVec2, Vec2, Vec3};
use wgpu::util::DeviceExt;

/// Uniforms of the generation pass. Mirrors `struct GenParams` in `shaders/clump_gen.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct GenParams {
    /// Terrain origin (x, z).
    pub world_min: [f32; 2],
    /// Terrain size (x, z).
    pub world_size: [f32; 2],
    /// Tiles along x and z.
    pub tiles: [u32; 2],
    /// Heightfield samples along x and z.
    pub height_res: [u32; 2],
    /// Layout map texels along x and z.
    pub layout_res: [u32; 2],
    /// Candidate cells along x and z over the whole terrain.
    pub cells: [u32; 2],
    /// Mean clump (width, height) in metres.
    pub clump_size: [f32; 2],
    /// Random seed.
    pub seed: u32,
    /// Largest lean (horizontal offset per metre of height).
    pub max_lean: f32,
    /// Grass texture layers.
    pub texture_count: u32,
    /// 0 = count clumps per tile, 1 = write them.
    pub mode: u32,
    /// First tile slot of this dispatch.
    pub slot_base: u32,
    /// 1: a ground mesh's map coordinates repeat (`LayoutMapping::UvRepeat`);
    /// 0: they clamp to the maps' edge.
    pub map_repeat: u32,
}

pub use crate::base::rng::{pcg, rand01};

/// The key of global cell `g` that its random numbers hash from (row-major
/// index, wrapping: on a terrain of more than 65,536 cells a side, cells
/// 2^32 indices apart, over ten kilometres at the default density, share
/// them). Mirrors the key in `candidate` of `shaders/generate.wgsl`.
pub fn cell_key(p: &GenParams, g: UVec2) -> u32 {
    g.y.wrapping_mul(p.cells[0]).wrapping_add(g.x)
}

/// The hash of global cell `g` (its random numbers are `pcg(hash + k)`).
pub fn cell_hash(p: &GenParams, g: UVec2) -> u32 {
    pcg(p.seed ^ pcg(cell_key(p, g)))
}

/// Whether a candidate whose first random hash is `h` survives the extent (the low byte of
/// the packed layout word): `rand01(h) < extent / 255`, in integers so the
/// CPU's count of a tile is exactly the GPU's. Mirrors `accepts` in
/// `shaders/clump_gen.wgsl`.
pub fn accepts(h: u32, layout_word: u32) -> bool {
    (h >> 8).wrapping_mul(255) < (layout_word & 0xff) << 24
}

/// CPU port of `shaders/generate.wgsl`.
pub mod cpu {
    use super::*;

    fn unorm8(v: u32, shift: u32) -> f32 {
        ((v >> shift) & 0xff) as f32 / 255.0
    }

    /// A candidate's attributes from [`attributes`].
    #[derive(Clone, Copy, Debug, PartialEq)]
    pub struct Attributes {
        /// Rotation about the up vector, radians.
        pub yaw: f32,
        /// `pack2x16float(width, height)`.
        pub size: u32,
        /// Lean per metre of height in the direction map's frame.
        pub lean: Vec2,
        /// Texture layer | wind phase << 8.
        pub info: u32,
    }

    /// The first global cell of `tile` (along x and z); mirrors `first_cell`.
    pub fn first_cell(p: &GenParams, tile: UVec2) -> UVec2 {
        let (cells, tiles) = (UVec2::from(p.cells), UVec2::from(p.tiles));
        (tile * cells + tiles - 1) / tiles
    }

    /// The packed layout texel under global cell `g` (integer lookup, as the kernel's).
    fn layout_at(p: &GenParams, layout: &[[u32; 2]], g: UVec2) -> [u32; 2] {
        let texel = g * UVec2::from(p.layout_res) / UVec2::from(p.cells);
        layout[(texel.y * p.layout_res[0] + texel.x) as usize]
    }

    /// Yaw, size, lean (in the direction map's frame) and info word of a
    /// candidate with hash `h` over packed layout texel `lay`. Mirrors
    /// `clump_attributes` in `shaders/clump_gen.wgsl`.
    pub fn attributes(p: &GenParams, h: u32, lay: [u32; 2]) -> Attributes {
        let extent = unorm8(lay[0], 0);
        let messiness = unorm8(lay[0], 8);
        let dir = Vec3::new(unorm8(lay[1], 0), unorm8(lay[1], 8), unorm8(lay[1], 16)) * 2.0 - 1.0;
        let r = |k: u32| rand01(pcg(h.wrapping_add(k)));
        let yaw = (r(3) - 0.5) * std::f32::consts::TAU * (0.25 + 0.75 * messiness);
        let w = p.clump_size[0] * (1.0 + (r(4) - 0.5) * (0.1 + 0.5 * messiness));
        let mut ht = p.clump_size[1] * (0.55 + 0.45 * extent) * (1.0 + (r(5) - 0.5) * (0.1 + 0.6 * messiness));
        // A mowed texel caps the height (scene::edits); the width shrinks by
        // the square root of the height's ratio.
        let mut w_cut = w;
        let mow = lay[0] >> 16;
        if mow != 0 {
            let cut = ht.min((mow - 1) as f32 * crate::shaders::constants::MOW_STEP);
            w_cut = w * (cut / ht.max(1e-6)).sqrt();
            ht = cut;
        }
        let mut lean = Vec2::new(dir.x, dir.z) / dir.y.max(0.25) + (Vec2::new(r(6), r(7)) - 0.5) * (0.8 * messiness);
        let len = lean.length();
        if len > p.max_lean {
            lean *= p.max_lean / len;
        }
        let layer = pcg(h.wrapping_add(8)) % p.texture_count;
        let phase = pcg(h.wrapping_add(9)) >> 24;
        Attributes {
            yaw,
            size: pack2x16float(Vec2::new(w_cut, ht)),
            lean,
            info: layer | (phase << 8),
        }
    }

    /// The candidate of global cell `g`, and whether it survives the extent test.
    pub fn candidate(p: &GenParams, terrain: &Terrain, layout: &[[u32; 2]], g: UVec2) -> (bool, Clump) {
        let cells = UVec2::from(p.cells);
        let lay = layout_at(p, layout, g);
        let messiness = unorm8(lay[0], 8);
        let h = cell_hash(p, g);
        let r = |k: u32| rand01(pcg(h.wrapping_add(k)));
        let accepted = accepts(pcg(h), lay[0]);

        let cell_size = Vec2::from(p.world_size) / cells.as_vec2();
        let jitter = (Vec2::new(r(1), r(2)) - 0.5) * (0.15 + 0.85 * messiness);
        let xz = Vec2::from(p.world_min) + (g.as_vec2() + 0.5 + jitter) * cell_size;
        let a = attributes(p, h, lay);
        let clump = Clump {
            position: [xz.x, terrain.height(xz), xz.y],
            orientation: pack_orientation(Vec3::Y, a.yaw),
            size: a.size,
            lean: pack2x16float(a.lean),
            info: a.info,
            slot: NO_SLOT,
        };
        (accepted, clump)
    }

    /// The clumps tile `tile` (index z * tiles.x + x) holds: its accepted
    /// candidates, counted without placing them (a streamed field sizes a
    /// tile's range from this before the GPU fills it).
    pub fn tile_clump_count(p: &GenParams, layout: &[[u32; 2]], tile: u32) -> u32 {
        let tile = UVec2::new(tile % p.tiles[0], tile / p.tiles[0]);
        let first = first_cell(p, tile);
        let span = first_cell(p, tile + 1) - first;
        let mut n = 0;
        for y in first.y..first.y + span.y {
            for x in first.x..first.x + span.x {
                let g = UVec2::new(x, y);
                n += accepts(pcg(cell_hash(p, g)), layout_at(p, layout, g)[0]) as u32;
            }
        }
        n
    }

    /// The most candidate cells one tile holds (the capacity of a
    /// streamed field's tile slot).
    pub fn max_tile_cells(p: &GenParams) -> u32 {
        let (cells, tiles) = (UVec2::from(p.cells), UVec2::from(p.tiles));
        // Tiles split the cells as evenly as integer steps allow.
        let span = ((cells + tiles - 1) / tiles).as_u64vec2();
        // Saturated: a slot that large fails the clump buffer's size check.
        (span.x * span.y).min(u32::MAX as u64) as u32
    }

    /// All clumps, tile slot by tile slot in `tile_order`; returns the clump
    /// count of each slot and the clumps.
    pub fn generate(p: &GenParams, terrain: &Terrain, maps: &LayoutMaps, tile_order: &[u32]) -> (Vec<u32>, Vec<Clump>) {
        let layout = maps.packed();
        let mut counts = Vec::with_capacity(tile_order.len());
        let mut clumps = Vec::new();
        for &t in tile_order {
            let tile = UVec2::new(t % p.tiles[0], t / p.tiles[0]);
            let first = first_cell(p, tile);
            let span = first_cell(p, tile + 1) - first;
            let before = clumps.len();
            for cell in 0..span.x * span.y {
                let g = first + UVec2::new(cell % span.x, cell / span.x);
                let (ok, c) = candidate(p, terrain, &layout, g);
                if ok {
                    clumps.push(c);
                }
            }
            counts.push((clumps.len() - before) as u32);
        }
        (counts, clumps)
    }
}

/// GPU resources of a generation pass: the heightfield's
/// (`shaders/generate.wgsl`) or a ground mesh's (`shaders/generate_mesh.wgsl`).
pub struct GeneratePass {
    pipeline: wgpu::ComputePipeline,
    layout: GroupLayout,
    label: &'static str,
}

/// Bindings of `generate.wgsl`: params, heights, layout maps, tile order,
/// tile offsets, tile clump counts, clumps; `generate_mesh.wgsl` reads its
/// triangles at 1 and adds the tiles' triangle ranges at 7.
fn slots(mesh: bool) -> Vec<Slot> {
    let mut s = vec![
        Slot::uniform::<GenParams>(),
        if mesh {
            Slot::storage::<crate::field::mesh::MeshTriangle>(true)
        } else {
            Slot::storage::<f32>(true)
        },
        Slot::storage::<[u32; 2]>(true),
        Slot::storage::<u32>(true),
        Slot::storage::<u32>(true),
        Slot::storage::<u32>(false),
        Slot::storage::<Clump>(false),
    ];
    if mesh {
        s.push(Slot::storage::<[u32; 2]>(true));
    }
    s
}

/// Largest dispatch along one dimension that every backend accepts.
const MAX_GROUPS: u32 = 65535;

impl GeneratePass {
    /// Compiles the heightfield's kernel.
    pub fn new(ctx: &GpuContext) -> Result<Self> {
        Self::build(ctx, &crate::shaders::GENERATE, "sward generate", &slots(false))
    }

    /// Compiles the ground mesh's kernel.
    pub fn for_mesh(ctx: &GpuContext) -> Result<Self> {
        Self::build(
            ctx,
            &crate::shaders::GENERATE_MESH,
            "sward generate (mesh)",
            &slots(true),
        )
    }

    fn build(ctx: &GpuContext, kernel: &crate::shaders::Kernel, label: &'static str, slots: &[Slot]) -> Result<Self> {
        ctx.checked("creating the generation pipeline", || {
            let device = &ctx.device;
            let layout = GroupLayout::new(device, label, wgpu::ShaderStages::COMPUTE, slots);
            let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(&format!("{label} pipeline layout")),
                bind_group_layouts: &[Some(&layout.layout)],
                immediate_size: 0,
            });
            let module = kernel.module(device);
            let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(&format!("{label} pipeline")),
                layout: Some(&pl),
                module: &module,
                entry_point: Some("main"),
                compilation_options: Default::default(),
                cache: None,
            });
            Self {
                pipeline,
                layout,
                label,
            }
        })
    }

    /// The kernel's pipeline (a streamed field records it itself).
    pub fn pipeline(&self) -> &wgpu::ComputePipeline {
        &self.pipeline
    }

    /// The kernel's bind group layout (bindings 0-6).
    pub fn layout(&self) -> &GroupLayout {
        &self.layout
    }

    /// Runs count and emit over a heightfield; returns the clump count of
    /// each tile slot and the clump buffer (`STORAGE | COPY_SRC`, at least
    /// one element long).
    pub fn run(
        &self,
        ctx: &GpuContext,
        params: GenParams,
        terrain: &Terrain,
        maps: &LayoutMaps,
        tile_order: &[u32],
    ) -> Result<(Vec<u32>, wgpu::Buffer)> {
        let heights = storage(ctx, "sward heightfield", bytemuck::cast_slice(&terrain.heights));
        self.run_over(ctx, params, &heights, None, maps, tile_order)
    }

    /// Runs count and emit over a ground mesh's plan (a pass from
    /// [`GeneratePass::for_mesh`]), returning what [`GeneratePass::run`] does.
    pub fn run_mesh(
        &self,
        ctx: &GpuContext,
        params: GenParams,
        plan: &crate::field::mesh::MeshPlan,
        maps: &LayoutMaps,
        tile_order: &[u32],
    ) -> Result<(Vec<u32>, wgpu::Buffer)> {
        let one = [crate::field::mesh::MeshTriangle::default()];
        let tris = if plan.triangles.is_empty() {
            &one[..]
        } else {
            &plan.triangles
        };
        ctx.check_buffer_size("ground mesh triangles", std::mem::size_of_val(tris) as u64)?;
        let triangles = storage(ctx, "sward ground mesh triangles", bytemuck::cast_slice(tris));
        let ranges = storage(ctx, "sward tile triangles", bytemuck::cast_slice(&plan.tile_triangles));
        self.run_over(ctx, params, &triangles, Some(&ranges), maps, tile_order)
    }

    fn run_over(
        &self,
        ctx: &GpuContext,
        params: GenParams,
        ground: &wgpu::Buffer,
        ranges: Option<&wgpu::Buffer>,
        maps: &LayoutMaps,
        tile_order: &[u32],
    ) -> Result<(Vec<u32>, wgpu::Buffer)> {
        let device = &ctx.device;
        let layout = storage(ctx, "sward layout maps", bytemuck::cast_slice(&maps.packed()));
        let order = storage(ctx, "sward tile order", bytemuck::cast_slice(tile_order));
        let slots = tile_order.len();
        let zeros = vec![0u32; slots];
        let counts_buf = storage(ctx, "sward tile clump counts", bytemuck::cast_slice(&zeros));

        let dummy = storage(ctx, "sward clumps (count pass)", &[0u8; std::mem::size_of::<Clump>()]);
        let offsets0 = storage(ctx, "sward tile offsets (count pass)", bytemuck::cast_slice(&zeros));
        let mut buffers = vec![ground, &layout, &order, &offsets0, &counts_buf, &dummy];
        buffers.extend(ranges);
        self.dispatch(ctx, params, 0, &buffers, slots)?;
        let counts: Vec<u32> = readback::read_pod(ctx, &counts_buf, slots)?;

        let mut offsets = Vec::with_capacity(slots);
        let mut total = 0u64;
        for &c in &counts {
            offsets.push(total as u32);
            total += c as u64;
        }
        let bytes = total.max(1) * std::mem::size_of::<Clump>() as u64;
        ctx.check_buffer_size("the clump buffer", bytes)?;
        let clumps = ctx.allocate("the clump buffer", bytes, || {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("sward clumps"),
                size: bytes,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        })?;
        let offsets_buf = storage(ctx, "sward tile offsets", bytemuck::cast_slice(&offsets));
        buffers[3] = &offsets_buf;
        buffers[5] = &clumps;
        self.dispatch(ctx, params, 1, &buffers, slots)?;
        Ok((counts, clumps))
    }

    fn dispatch(
        &self,
        ctx: &GpuContext,
        params: GenParams,
        mode: u32,
        buffers: &[&wgpu::Buffer],
        slots: usize,
    ) -> Result<()> {
        ctx.checked("generating clumps", || {
            let device = &ctx.device;
            let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some(self.label),
            });
            for base in (0..slots as u32).step_by(MAX_GROUPS as usize) {
                let p = GenParams {
                    mode,
                    slot_base: base,
                    ..params
                };
                let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("sward generate params"),
                    contents: bytemuck::bytes_of(&p),
                    usage: wgpu::BufferUsages::UNIFORM,
                });
                let mut resources = vec![uniform.as_entire_binding()];
                resources.extend(layout::buffers(buffers));
                let bind = self.layout.group(device, &resources);
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some(if mode == 0 {
                        "sward generate: count"
                    } else {
                        "sward generate: emit"
                    }),
                    timestamp_writes: None,
                });
                pass.set_pipeline(&self.pipeline);
                pass.set_bind_group(0, &bind, &[]);
                pass.dispatch_workgroups((slots as u32 - base).min(MAX_GROUPS), 1, 1);
            }
            ctx.queue.submit([enc.finish()]);
        })?;
        ctx.wait_idle()
    }
}

/// A read-only storage buffer of `bytes` (`STORAGE | COPY_SRC`).
fn storage(ctx: &GpuContext, label: &str, bytes: &[u8]) -> wgpu::Buffer {
    ctx.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: bytes,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
    })
}

/// Validates the generation inputs that could overflow the kernel's integer math.
pub fn check_params(p: &GenParams) -> Result<()> {
    for axis in 0..2 {
        let (c, r, t) = (p.cells[axis] as u64, p.layout_res[axis] as u64, p.tiles[axis] as u64);
        // first_cell computes t * c + t - 1.
        if c * r >= 1 << 32 || c * t + t >= 1 << 32 || c >= 1 << 31 {
            return Err(Error::invalid(
                "density",
                format!("{c} candidate cells along axis {axis} with a {r}-texel map and {t} tiles overflow the generator; lower the density, the map resolution or the tile count"),
            ));
        }
    }
    Ok(())
}
