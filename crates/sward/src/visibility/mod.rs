//! GPU-driven visibility (paper §6 culls per tile with occlusion
//! queries). Each frame, after the occluders are drawn:
//!
//! 1. [`hiz`]: the hierarchical depth pyramid of terrain, static meshes and colliders;
//! 2. `cull_clumps.wgsl`: one workgroup per tile tests the tile against the
//!    frustum and the pyramid, then each clump of a visible tile against its
//!    deformation, the distance LOD ([`lod`]), the frustum (with its wind
//!    pose) and an edge-on view; survivors are compacted into the instance
//!    list of one indirect draw;
//! 3. `cull_refined.wgsl`: the used slots of the refined-mesh pool that can
//!    reach into the frustum, into the refined meshes' indirect draw.
//!
//! Nothing is read back within the frame; the counters are read after it.

pub mod cpu;
pub mod gpu_types;
pub mod hiz;
pub mod lod;

pub use lod::Lod;

use crate::base::camera::Frustum;
use crate::gpu::layout::{self, GroupLayout};
use crate::gpu::pipeline::compute_pipeline;
use crate::{Error, Field, GpuContext, Result, Simulation};
use gpu_types::{stage, CullCounters, CullParams, DrawArgs, TileRecord};
use hiz::{HiZ, HiZPipelines};

/// Which culling runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CullConfig {
    /// GPU-driven culling into indirect draws. Off: the paper's per-tile
    /// frustum culling on the CPU, one draw per run of visible tiles (the
    /// stages below, but for the LOD, then do nothing).
    pub gpu: bool,
    /// Tiles hidden behind terrain, static meshes or colliders are not drawn.
    pub occlusion: bool,
    /// Per-clump frustum test (tiles are always frustum-culled).
    pub clump_frustum: bool,
    /// Quads whose |cos(normal, view ray)| is below this are not drawn; 0 = off.
    pub edge_on: f32,
    /// Distance LOD; `None` draws every clump at full size.
    pub lod: Option<Lod>,
    /// Tiles handed to the cull kernel nearest first (sorted on the CPU each
    /// frame), so the quads are drawn roughly front to back. Off by default:
    /// on an H100 it gained nothing (alpha-to-coverage grass, 4M and 16M
    /// clumps; docs/PERFORMANCE.md).
    pub front_to_back: bool,
}

impl Default for CullConfig {
    fn default() -> Self {
        Self {
            gpu: true,
            occlusion: true,
            clump_frustum: true,
            edge_on: 0.05,
            lod: Some(Lod::default()),
            front_to_back: false,
        }
    }
}

impl CullConfig {
    /// The paper's culling: visible tiles from the CPU, every clump of them drawn.
    pub fn paper() -> Self {
        Self {
            gpu: false,
            occlusion: false,
            clump_frustum: false,
            edge_on: 0.0,
            lod: None,
            front_to_back: false,
        }
    }

    /// Checks the thresholds.
    pub fn validate(&self) -> Result<()> {
        if !(self.edge_on.is_finite() && (0.0..1.0).contains(&self.edge_on)) {
            return Err(Error::invalid(
                "edge-on threshold",
                format!("{} (need 0 <= cos < 1)", self.edge_on),
            ));
        }
        if let Some(l) = self.lod {
            l.validate()?;
        }
        Ok(())
    }

    /// [`stage`] bits of the cull kernel.
    pub fn stages(&self) -> u32 {
        let mut s = stage::TILE_FRUSTUM;
        if self.occlusion {
            s |= stage::OCCLUSION;
        }
        if self.clump_frustum {
            s |= stage::CLUMP_FRUSTUM;
        }
        if self.edge_on > 0.0 {
            s |= stage::EDGE_ON;
        }
        if self.lod.is_some() {
            s |= stage::LOD;
        }
        s
    }
}

/// What the GPU culling did in one frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CullStats {
    /// Tiles in the field.
    pub tiles: u32,
    /// The raw counters.
    pub counters: CullCounters,
}

impl CullStats {
    /// Fraction of the frustum-visible tiles hidden by occluders.
    pub fn occluded_fraction(&self) -> f64 {
        let c = &self.counters;
        let seen = c.tiles_visible + c.tiles_occluded;
        if seen == 0 {
            0.0
        } else {
            c.tiles_occluded as f64 / seen as f64
        }
    }
}

/// What each stage culled.
impl std::fmt::Display for CullStats {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let k = &self.counters;
        write!(
            f,
            "tiles {} outside the view, {} occluded ({:.0} % of those in it); clumps of visible tiles: {} deformed, {} LOD, {} outside the view, {} edge-on; refined meshes {}/{} drawn",
            k.tiles_frustum,
            k.tiles_occluded,
            self.occluded_fraction() * 100.0,
            k.clumps_deformed,
            k.clumps_distance,
            k.clumps_frustum,
            k.clumps_edge_on,
            k.refined_drawn,
            k.refined_tested
        )
    }
}

/// Metres added to the culling spheres: float slack.
const MARGIN: f32 = 0.05;

fn read_list(ctx: &GpuContext, list: &wgpu::Buffer, count: u32) -> Result<Vec<u32>> {
    if count == 0 {
        return Ok(Vec::new());
    }
    crate::gpu::readback::read_pod(ctx, list, count as usize)
}

/// Bytes of the refined meshes' indirect args: one wgpu
/// `DrawIndexedIndirectArgs` per level of detail.
pub const REFINED_ARGS_BYTES: u64 = 20 * crate::render::refined_lod::LEVELS as u64;

/// How the refined meshes' levels of detail are chosen in a frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RefinedLod {
    /// Pixels a segment may span ([`crate::LayerConfig::refined_segment_pixels`]; 0: always the full patch).
    pub segment_px: f32,
    /// The refined grid's rows and columns.
    pub rows: u32,
    /// Columns.
    pub cols: u32,
    /// Patch samples per cell side of the full level.
    pub samples: u32,
    /// The frame's height in pixels (0: the depth pyramid's).
    pub viewport_h: f32,
    /// Indexed indirect args of each level, with no instances.
    pub args: [[u32; 5]; crate::render::refined_lod::LEVELS as usize],
}

/// Buffers, pipelines and bind groups of the visibility passes.
pub struct VisibilityPass {
    tile_count: u32,
    tiles: wgpu::Buffer,
    params: wgpu::Buffer,
    /// The frame uniform and the clump buffer (shared handles), for rebinding.
    frame: wgpu::Buffer,
    clumps: wgpu::Buffer,
    trails: wgpu::Buffer,
    /// Instance list of the quads: clump indices.
    pub visible: wgpu::Buffer,
    /// Indirect args of the quad draw.
    pub quad_args: wgpu::Buffer,
    /// [`CullCounters`] of the last frame.
    pub counters: wgpu::Buffer,
    /// `tile_state` per tile of the last frame.
    pub tile_state: wgpu::Buffer,
    /// Order in which the kernel visits the tiles.
    tile_order: wgpu::Buffer,
    /// Centres of the tiles, for the order.
    centers: Vec<glam::Vec3>,
    /// Instance list of the refined meshes: pool slots.
    pub visible_slots: wgpu::Buffer,
    /// Indexed indirect args of the refined-mesh draws, one per level of
    /// detail ([`crate::render::refined_lod`]), 20 bytes apart.
    pub refined_args: wgpu::Buffer,
    /// The refined meshes' level selection of this frame.
    refined_lod: RefinedLod,
    hiz_pipes: HiZPipelines,
    /// Depth pyramid of the occluders.
    pub hiz: HiZ,
    cull_layout: GroupLayout,
    cull_pipeline: wgpu::ComputePipeline,
    cull_group: wgpu::BindGroup,
    refined_layout: GroupLayout,
    refined_pipeline: wgpu::ComputePipeline,
    refined_group: Option<wgpu::BindGroup>,
    capacity: u32,
    reverse_z: bool,
    /// The depth view the pyramid is built from (a depth-only view).
    depth: Option<wgpu::TextureView>,
}

fn storage_buffer(device: &wgpu::Device, label: &str, size: u64, extra: wgpu::BufferUsages) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: size.max(16),
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::COPY_SRC | extra,
        mapped_at_creation: false,
    })
}

/// The cull kernel's bind group: uniforms and inputs at 0-3, the pyramid at
/// 4, the outputs at 5-8, the tile order at 9 (see [`cull_layouts`]).
fn cull_group(
    device: &wgpu::Device,
    layout: &GroupLayout,
    inputs: [&wgpu::Buffer; 4],
    hiz: &wgpu::TextureView,
    outputs: [&wgpu::Buffer; 5],
    trails: &wgpu::Buffer,
) -> wgpu::BindGroup {
    let mut resources = layout::buffers(&inputs);
    resources.push(wgpu::BindingResource::TextureView(hiz));
    resources.extend(layout::buffers(&outputs));
    resources.push(trails.as_entire_binding());
    layout.group(device, &resources)
}

/// The tile records of `field`: its octree leaves in buffer order.
pub fn tile_records(field: &Field) -> Vec<TileRecord> {
    field.octree.leaves().map(tile_record).collect()
}

/// The record of one leaf; an empty leaf of a streamed field (a vacant
/// tile slot) is marked [`crate::shaders::constants::VACANT_TILE`].
fn tile_record(n: &crate::field::octree::OctreeNode) -> TileRecord {
    if n.tiles.is_empty() {
        return TileRecord {
            first: crate::shaders::constants::VACANT_TILE,
            ..Default::default()
        };
    }
    TileRecord {
        bounds_min: n.bounds.min.to_array(),
        first: n.clumps.start,
        bounds_max: n.bounds.max.to_array(),
        count: n.clumps.len() as u32,
    }
}

/// Bind group layouts of the clump cull kernel (uniforms and inputs at
/// 0-3, the pyramid at 4, outputs at 5-8, the tile order at 9) and of the
/// refined-mesh cull kernel.
fn cull_layouts(device: &wgpu::Device) -> (GroupLayout, GroupLayout) {
    use crate::render::FrameUniform;
    use crate::sim::gpu_types::SlotInfo;
    use layout::Slot;
    let cull = [
        Slot::uniform::<FrameUniform>(),
        Slot::uniform::<CullParams>(),
        Slot::storage::<TileRecord>(true),
        Slot::storage::<crate::Clump>(true),
        Slot::texture(
            wgpu::TextureSampleType::Float { filterable: false },
            wgpu::TextureViewDimension::D2,
        ),
        Slot::storage::<u32>(false),
        Slot::storage::<DrawArgs>(false),
        Slot::storage::<CullCounters>(false),
        Slot::storage::<u32>(false),
        Slot::storage::<u32>(true),
        Slot::storage::<crate::field::trail::Trail>(true),
    ];
    let refined = [
        Slot::uniform::<FrameUniform>(),
        Slot::uniform::<CullParams>(),
        Slot::storage::<crate::Clump>(true),
        Slot::storage::<SlotInfo>(true),
        Slot::storage::<u32>(false),
        Slot::storage::<[[u32; 5]; crate::render::refined_lod::LEVELS as usize]>(false),
        Slot::storage::<CullCounters>(false),
    ];
    let compute = wgpu::ShaderStages::COMPUTE;
    (
        GroupLayout::new(device, "sward cull", compute, &cull),
        GroupLayout::new(device, "sward refined cull", compute, &refined),
    )
}

/// The tile records, the tiles' states and their draw order (identity
/// until the first frame orders them).
fn tile_buffers(device: &wgpu::Device, records: &[TileRecord]) -> [wgpu::Buffer; 3] {
    use wgpu::util::DeviceExt;
    let tiles = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("sward cull tile records"),
        contents: if records.is_empty() {
            &[0u8; std::mem::size_of::<TileRecord>()]
        } else {
            bytemuck::cast_slice(records)
        },
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
    });
    let none = wgpu::BufferUsages::empty();
    let tile_state = storage_buffer(device, "sward tile states", records.len() as u64 * 4, none);
    let identity: Vec<u32> = (0..records.len().max(1) as u32).collect();
    let tile_order = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("sward tile order"),
        contents: bytemuck::cast_slice(&identity),
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
    });
    [tiles, tile_state, tile_order]
}

/// The clump and refined-mesh cull kernels.
fn cull_pipelines(
    device: &wgpu::Device,
    cull: &GroupLayout,
    refined: &GroupLayout,
) -> (wgpu::ComputePipeline, wgpu::ComputePipeline) {
    let make = |label, layout, kernel: &crate::shaders::Kernel| {
        compute_pipeline(device, label, layout, &kernel.module(device), &[])
    };
    (
        make("sward cull pipeline", cull, &crate::shaders::CULL_CLUMPS),
        make("sward refined cull pipeline", refined, &crate::shaders::CULL_REFINED),
    )
}

impl VisibilityPass {
    /// The passes for `field`, reading the frame uniform `frame`, for depth
    /// targets of `samples` per pixel in the standard or (`reverse_z`) the
    /// reverse-Z convention. Occlusion culling is off until a depth target
    /// is given ([`VisibilityPass::set_depth`]).
    pub fn new(ctx: &GpuContext, field: &Field, frame: &wgpu::Buffer, samples: u32, reverse_z: bool) -> Result<Self> {
        let list_bytes = field.clump_count as u64 * 4;
        ctx.check_buffer_size("the GPU-culled instance list", list_bytes)?;
        let records = tile_records(field);
        ctx.checked("creating the visibility passes", || {
            let device = &ctx.device;
            let (cull_layout, refined_layout) = cull_layouts(device);
            let hiz_pipes = HiZPipelines::new(device, samples, reverse_z);
            let hiz = HiZ::new(device, &hiz_pipes, None, 1, 1);
            let [tiles, tile_state, tile_order] = tile_buffers(device, &records);
            let indirect = wgpu::BufferUsages::INDIRECT;
            let none = wgpu::BufferUsages::empty();
            let params = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("sward cull params"),
                size: std::mem::size_of::<CullParams>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let visible = storage_buffer(device, "sward culled clump list", list_bytes, none);
            // wgpu's DrawIndexedIndirectArgs: the kernel's DrawArgs view of
            // it appends to the instance count, at the same offset.
            let quad_args = storage_buffer(device, "sward quad draw args", 20, indirect);
            let counters = storage_buffer(device, "sward cull counters", 48, none);
            let (cull_pipeline, refined_pipeline) = cull_pipelines(device, &cull_layout, &refined_layout);
            let cull_group = cull_group(
                device,
                &cull_layout,
                [frame, &params, &tiles, &field.clumps],
                &hiz.view,
                [&visible, &quad_args, &counters, &tile_state, &tile_order],
                &field.trails,
            );
            Self {
                tile_count: records.len() as u32,
                cull_pipeline,
                refined_pipeline,
                cull_group,
                cull_layout,
                refined_layout,
                refined_group: None,
                visible_slots: storage_buffer(device, "sward culled slot list", 16, none),
                refined_args: storage_buffer(device, "sward refined draw args", REFINED_ARGS_BYTES, indirect),
                refined_lod: RefinedLod::default(),
                tiles,
                params,
                frame: frame.clone(),
                clumps: field.clumps.clone(),
                trails: field.trails.clone(),
                visible,
                quad_args,
                counters,
                tile_state,
                tile_order,
                centers: records
                    .iter()
                    .map(|r| match r.first == crate::shaders::constants::VACANT_TILE {
                        // Vacant slots (a streamed field's) last in the draw order.
                        true => glam::Vec3::splat(f32::MAX),
                        false => (glam::Vec3::from(r.bounds_min) + glam::Vec3::from(r.bounds_max)) * 0.5,
                    })
                    .collect(),
                hiz_pipes,
                hiz,
                capacity: 0,
                reverse_z,
                depth: None,
            }
        })
    }

    /// Builds the depth pyramid from `depth` (a depth-only, single-layer
    /// view with the sample count the passes were made for), or turns
    /// occlusion culling off (`None`). Nothing happens when `depth` is the
    /// view already in use, so a host may call it every frame.
    pub fn set_depth(&mut self, device: &wgpu::Device, depth: Option<&wgpu::TextureView>) {
        if self.depth.as_ref() == depth {
            return;
        }
        let (width, height) = depth.map_or((1, 1), |d| (d.texture().width(), d.texture().height()));
        self.depth = depth.cloned();
        self.hiz = HiZ::new(device, &self.hiz_pipes, depth, width, height);
        self.cull_group = cull_group(
            device,
            &self.cull_layout,
            [&self.frame, &self.params, &self.tiles, &self.clumps],
            &self.hiz.view,
            [
                &self.visible,
                &self.quad_args,
                &self.counters,
                &self.tile_state,
                &self.tile_order,
            ],
            &self.trails,
        );
    }

    /// Prepares the refined-mesh culling over `sim`'s pool.
    pub fn attach_simulation(&mut self, device: &wgpu::Device, frame: &wgpu::Buffer, field: &Field, sim: &Simulation) {
        self.capacity = sim.config().pool_capacity;
        self.visible_slots = storage_buffer(
            device,
            "sward culled slot list",
            self.capacity as u64 * 4 * crate::render::refined_lod::LEVELS as u64,
            wgpu::BufferUsages::empty(),
        );
        let resources = layout::buffers(&[
            frame,
            &self.params,
            &field.clumps,
            &sim.pool.info,
            &self.visible_slots,
            &self.refined_args,
            &self.counters,
        ]);
        self.refined_group = Some(self.refined_layout.group(device, &resources));
    }

    /// Takes the refilled tile slots `changed` of a streamed field
    /// ([`Field::stream_to`]): their records, a fresh state (outside the
    /// view, so occlusion starts over) and their centres for the draw order.
    pub fn refresh_tiles(&mut self, queue: &wgpu::Queue, field: &Field, changed: &[u32]) {
        let size = std::mem::size_of::<TileRecord>() as u64;
        for &k in changed {
            let n = &field.octree.nodes[k as usize + 1];
            let r = tile_record(n);
            queue.write_buffer(&self.tiles, k as u64 * size, bytemuck::bytes_of(&r));
            queue.write_buffer(&self.tile_state, k as u64 * 4, bytemuck::bytes_of(&0u32));
            self.centers[k as usize] = if n.tiles.is_empty() {
                glam::Vec3::splat(f32::MAX)
            } else {
                n.bounds.center()
            };
        }
    }

    /// Tile indices by distance of their centres from `eye`, nearest first.
    pub fn order_from(&self, eye: glam::Vec3) -> Vec<u32> {
        // Squared distances are positive floats: their bits sort like them.
        let mut keys: Vec<u64> = self
            .centers
            .iter()
            .enumerate()
            .map(|(i, c)| ((c.distance_squared(eye).to_bits() as u64) << 32) | i as u64)
            .collect();
        keys.sort_unstable();
        keys.into_iter().map(|k| k as u32).collect()
    }

    /// The cull parameters of a frame seen through `view_proj`.
    pub fn params(&self, config: &CullConfig, view_proj: glam::Mat4) -> CullParams {
        let (w, h) = self.hiz.size();
        let mut stages = config.stages();
        if !self.hiz.seeded() {
            stages &= !stage::OCCLUSION;
        }
        CullParams {
            planes: Frustum::from_view_proj(view_proj).planes().map(|p| p.to_array()),
            hiz_size: [w, h],
            hiz_levels: self.hiz.levels(),
            tile_count: self.tile_count,
            stages,
            edge_cos: config.edge_on,
            margin: MARGIN,
            capacity: self.capacity,
            reverse_z: self.reverse_z as u32,
            refined_segment_px: self.refined_lod.segment_px,
            refined_grid: self.refined_lod.rows | self.refined_lod.cols << 8 | self.refined_lod.samples << 16,
            viewport_height: if self.refined_lod.viewport_h > 0.0 {
                self.refined_lod.viewport_h
            } else {
                h as f32
            },
        }
    }

    /// Resets the draw args and counters for a frame (and, `front_to_back`,
    /// orders the tiles nearest `eye` first); the cull parameters follow
    /// once the depth is known ([`VisibilityPass::params`]).
    pub fn prepare(
        &mut self,
        queue: &wgpu::Queue,
        quad_indices: u32,
        refined: RefinedLod,
        front_to_back: Option<glam::Vec3>,
    ) {
        self.refined_lod = refined;
        if let Some(eye) = front_to_back {
            queue.write_buffer(&self.tile_order, 0, bytemuck::cast_slice(&self.order_from(eye)));
        }
        // Index count, instances, first index, base vertex, first instance.
        let indexed = [quad_indices, 0, 0, 0, 0];
        queue.write_buffer(&self.quad_args, 0, bytemuck::cast_slice(&indexed));
        queue.write_buffer(&self.refined_args, 0, bytemuck::cast_slice(&refined.args));
        queue.write_buffer(&self.counters, 0, bytemuck::bytes_of(&CullCounters::default()));
    }

    /// Records the depth pyramid and the cull kernels (`refined` with a simulation).
    pub fn record(&self, enc: &mut wgpu::CommandEncoder, timer: &mut crate::gpu::GpuTimer, refined: bool) {
        if self.hiz.seeded() {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("sward hi-z pass"),
                timestamp_writes: timer.compute_pass("hi-z"),
            });
            self.hiz.record(&mut pass, &self.hiz_pipes);
        }
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("sward cull pass"),
            timestamp_writes: timer.compute_pass("cull"),
        });
        if self.tile_count > 0 {
            pass.set_pipeline(&self.cull_pipeline);
            pass.set_bind_group(0, &self.cull_group, &[]);
            let (x, y) = crate::sim::passes::dispatch_size(self.tile_count);
            pass.dispatch_workgroups(x, y, 1);
        }
        if let (true, Some(group)) = (refined, &self.refined_group) {
            pass.set_pipeline(&self.refined_pipeline);
            pass.set_bind_group(0, group, &[]);
            pass.dispatch_workgroups(self.capacity.div_ceil(256).max(1), 1, 1);
        }
    }

    /// The last frame's state per tile (`gpu_types::tile_state`).
    pub fn read_tile_states(&self, ctx: &GpuContext) -> Result<Vec<u32>> {
        crate::gpu::readback::read_pod(ctx, &self.tile_state, self.tile_count as usize)
    }

    /// The last frame's instance list of the quads, sorted.
    pub fn read_visible(&self, ctx: &GpuContext) -> Result<Vec<u32>> {
        let args: Vec<DrawArgs> = crate::gpu::readback::read_pod(ctx, &self.quad_args, 1)?;
        let mut v = read_list(ctx, &self.visible, args[0].instance_count)?;
        v.sort_unstable();
        Ok(v)
    }

    /// The last frame's instance lists of the refined meshes, one per
    /// level of detail, each sorted.
    pub fn read_visible_slots(&self, ctx: &GpuContext) -> Result<Vec<Vec<u32>>> {
        let args: Vec<[u32; 5]> =
            crate::gpu::readback::read_pod(ctx, &self.refined_args, crate::render::refined_lod::LEVELS as usize)?;
        let all = read_list(
            ctx,
            &self.visible_slots,
            self.capacity * crate::render::refined_lod::LEVELS,
        )?;
        Ok(args
            .iter()
            .enumerate()
            .map(|(l, a)| {
                let base = l * self.capacity as usize;
                let mut v = all[base..base + a[1] as usize].to_vec();
                v.sort_unstable();
                v
            })
            .collect())
    }

    /// The cull kernels' parameters ([`CullParams`]), written each frame.
    pub fn params_buffer(&self) -> &wgpu::Buffer {
        &self.params
    }

    /// The tile records.
    pub fn tile_count(&self) -> u32 {
        self.tile_count
    }

    /// Bytes of GPU memory held (lists, args, counters, pyramid).
    pub fn gpu_bytes(&self) -> u64 {
        let (w, h) = self.hiz.size();
        self.visible.size()
            + self.visible_slots.size()
            + self.tiles.size()
            + self.tile_state.size()
            + 96
            + (w as u64 * h as u64 * 4 * 4) / 3
    }
}
