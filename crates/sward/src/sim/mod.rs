//! Simulation (§5): wind, the coarse phase, the colliders' distance
//! volumes (the default model) and distance cube maps (the paper's), the
//! collision and recover passes and the slot pool of refined meshes.

pub mod coarse;
pub mod cpu;
pub mod cubemap;
pub mod deformed;
pub mod gpu_types;
pub mod ground;
pub mod passes;
pub mod pool;
pub mod release;
pub mod shapes;
pub mod volume;

use crate::base::collider::{ColliderMesh, RigidTransform};
use crate::gpu::{readback, GpuTimer, PassTime};
use crate::{Error, Field, GpuContext, Result};
use coarse::{BoundingSphere, CoarsePhase, CoarseResult, NodeState, SimView};
use glam::{Mat4, Vec3};
use gpu_types::{ColliderGpu, PoolCounters, SimParams};
use wgpu::util::DeviceExt;

/// How deformed clumps recover (§5.5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum RecoverMode {
    /// Eq. (8) blends from the pose at the last contact: the trajectory
    /// depends on the time since contact only, not on the frame rate.
    #[default]
    FrameRateIndependent,
    /// Eq. (8) as published, applied to last frame's vertices each frame:
    /// faster recovery at higher frame rates.
    Paper,
}

/// What the collision pass tests blades against.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ColliderModel {
    /// The collider's signed distance volume ([`volume`]): a vertex inside
    /// moves out along the distance's gradient onto the surface. Sees every
    /// surface of a concave shape (issue 31).
    #[default]
    DistanceVolume,
    /// The collider's distance cube map, eq. (1)-(3) (the paper), kept for
    /// comparison: six views along the cube's axes, pushed out along the
    /// stored normal by the depth along a face's axis, eq. (4)-(5).
    DistanceCubeMap,
    /// Its bounding sphere only: the analytic-sphere approach of most engines
    /// (and Jahrmann & Wimmer 2017), kept as a baseline.
    BoundingSphere,
}

pub use crate::base::collider::{MAX_COLLIDERS, MAX_COLLIDER_SHAPES};

/// Parameters of the collision system.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimConfig {
    /// Refined mesh rows along the clump's height (>= 2).
    pub rows: u32,
    /// Refined mesh columns along its width (>= 2); rows * cols <= 64.
    pub cols: u32,
    /// Spring sweeps per frame (§5.4; the paper uses 2).
    pub spring_iterations: u32,
    /// Spring stiffness k in [0, 1], eq. (6).
    pub stiffness: f32,
    /// Seconds from the last contact until a clump is a quad again.
    pub recover_duration: f32,
    /// Recovery formula.
    pub recover_mode: RecoverMode,
    /// Refined meshes that can exist at once.
    pub pool_capacity: u32,
    /// Texels per cube-map face side.
    pub cube_resolution: u32,
    /// Voxels per side of a small shape's distance volume (a multiple of 4).
    pub volume_resolution: u32,
    /// At most this many voxels per side for a larger shape's volume, so
    /// its voxels are about [`volume::VOXEL_TARGET`] wide (a multiple of 4,
    /// `volume_resolution..=128`; [`volume::shape_resolution`]).
    pub fine_volume_resolution: u32,
    /// Shapes that can hold such a finer volume at once (at most
    /// `max_shapes` are used; the rest get `volume_resolution`³ voxels).
    /// Each slot costs `fine_volume_resolution`³ × 4 bytes (3.5 MB at 96).
    pub max_fine_shapes: u32,
    /// Colliders that can exist at once (1..=[`MAX_COLLIDERS`]).
    pub max_colliders: u32,
    /// Distinct collider meshes that can exist at once: each takes one
    /// distance cube map (6 texture layers), shared by every rigid collider
    /// of that mesh (1..=[`MAX_COLLIDER_SHAPES`], and at most the device's
    /// texture layers / 6).
    pub max_shapes: u32,
    /// Shape the blades are pushed out of.
    pub collider_model: ColliderModel,
    /// The coarse phase of §5.1. Off (a baseline): the collision and the
    /// recover pass run over every clump every step.
    pub coarse_phase: bool,
    /// Lasting trails ([`crate::field::trail`]): the pool holds only clumps
    /// in contact; one that leaves contact, or gets no slot, keeps its pose
    /// as a bent card that recovers over `recover_duration` without a slot,
    /// so trails outlast the pool and may take hours. Off: the paper's
    /// refined meshes recover in their slots (eq. (8), `recover_mode`).
    pub lasting_trails: bool,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            rows: 5,
            cols: 3,
            spring_iterations: 2,
            stiffness: 0.5,
            recover_duration: 10.0,
            recover_mode: RecoverMode::FrameRateIndependent,
            pool_capacity: 32768,
            cube_resolution: 64,
            volume_resolution: 32,
            fine_volume_resolution: 96,
            max_fine_shapes: 4,
            max_colliders: 1024,
            // 6 * 32 + 1 layers fit WebGPU's default limit of 256.
            max_shapes: 32,
            collider_model: ColliderModel::DistanceVolume,
            coarse_phase: true,
            lasting_trails: true,
        }
    }
}

impl SimConfig {
    /// Seconds from the last contact to full recovery: a frame to a day.
    pub const RECOVER_DURATION: std::ops::RangeInclusive<f32> = 0.001..=86_400.0;
    /// Spring sweeps per step.
    pub const MAX_SPRING_ITERATIONS: u32 = 64;

    /// Checks every parameter's range.
    pub fn validate(&self) -> Result<()> {
        let fail = |name, reason: String| Err(Error::invalid(name, reason));
        // rows * cols in u64: 65536 x 65536 must not wrap to 0 and pass.
        if self.rows < 2 || self.cols < 2 || self.rows as u64 * self.cols as u64 > 64 {
            return fail(
                "refined mesh",
                format!(
                    "{} x {}: rows and columns >= 2, at most 64 vertices",
                    self.rows, self.cols
                ),
            );
        }
        if self.spring_iterations > Self::MAX_SPRING_ITERATIONS {
            return fail(
                "spring iterations",
                format!("{} (0..={})", self.spring_iterations, Self::MAX_SPRING_ITERATIONS),
            );
        }
        if !(0.0..=1.0).contains(&self.stiffness) {
            return fail("stiffness", format!("{} (0..=1)", self.stiffness));
        }
        crate::error::check_range("recover duration", self.recover_duration, Self::RECOVER_DURATION, "s")?;
        if self.pool_capacity == 0 || self.pool_capacity > (1 << 24) {
            return fail("pool capacity", format!("{} (1..=16777216)", self.pool_capacity));
        }
        if !(8..=128).contains(&self.volume_resolution) || !self.volume_resolution.is_multiple_of(4) {
            return fail(
                "distance volume resolution",
                format!("{} (a multiple of 4 in 8..=128)", self.volume_resolution),
            );
        }
        let fine = self.fine_volume_resolution;
        if !(self.volume_resolution..=128).contains(&fine) || !fine.is_multiple_of(4) {
            return fail(
                "fine distance volume resolution",
                format!(
                    "{fine} (a multiple of 4 from the volume resolution, {}, to 128)",
                    self.volume_resolution
                ),
            );
        }
        if !(4..=1024).contains(&self.cube_resolution) {
            return fail("cube map resolution", format!("{} (4..=1024)", self.cube_resolution));
        }
        if self.max_colliders == 0 || self.max_colliders > MAX_COLLIDERS {
            return fail("max colliders", format!("{} (1..={MAX_COLLIDERS})", self.max_colliders));
        }
        if self.max_shapes == 0 || self.max_shapes > MAX_COLLIDER_SHAPES {
            return fail(
                "max collider shapes",
                format!("{} (1..={MAX_COLLIDER_SHAPES})", self.max_shapes),
            );
        }
        Ok(())
    }
}

/// Handle of a collider.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ColliderId(pub u32);

struct Collider {
    /// Slot of its mesh in the shape table (and of the mesh's cube map).
    shape: u32,
    transform: RigidTransform,
}

/// What one simulation step did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SimStats {
    /// Tiles possibly colliding (red in the debug overlay).
    pub colliding_tiles: u32,
    /// Tiles recovering (green).
    pub recovering_tiles: u32,
    /// Tiles a collider overlaps that were not simulated: far outside the view
    /// (see [`Simulation::set_view`]).
    pub skipped_tiles: u32,
    /// Clumps the collision pass tested.
    pub clumps_tested: u32,
    /// Clumps the recover pass visited.
    pub clumps_recovering: u32,
    /// Clumps in contact this step.
    pub contacts: u32,
    /// Clumps with a refined mesh (pool occupancy).
    pub deformed: u32,
    /// Pool capacity.
    pub pool_capacity: u32,
    /// Contacts that found the pool full, this step.
    pub pool_overflow: u32,
    /// Cube maps rendered this step.
    pub cube_maps_rendered: u32,
    /// CPU milliseconds of the coarse phase (§5.1) this step.
    pub coarse_ms: f64,
    /// GPU milliseconds per pass.
    pub passes: Vec<PassTime>,
}

/// Tiles and clumps the step worked on, contacts and the pool.
impl std::fmt::Display for SimStats {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "tiles {} colliding / {} recovering / {} skipped out of view, {} clumps tested, {} in contact, {} deformed (pool {}/{}, overflow {})",
            self.colliding_tiles,
            self.recovering_tiles,
            self.skipped_tiles,
            self.clumps_tested,
            self.contacts,
            self.deformed,
            self.deformed,
            self.pool_capacity,
            self.pool_overflow
        )
    }
}

/// The pool's contents, read back.
#[derive(Clone, Debug)]
pub struct PoolSnapshot {
    /// Slot records.
    pub info: Vec<gpu_types::SlotInfo>,
    /// Current vertices, `rows * cols` per slot.
    pub vertices: Vec<[f32; 4]>,
    /// Vertices at the last contact.
    pub contact: Vec<[f32; 4]>,
    /// The free stack: its first `counters.free_count` entries are the free slots.
    pub free: Vec<u32>,
    /// Counters.
    pub counters: PoolCounters,
}

/// The responsive part of the grass layer, bound to one field.
pub struct Simulation {
    config: SimConfig,
    /// Colliders by id; a removed one leaves `None` (its id is reused by
    /// the next [`Simulation::add_collider`]).
    colliders: Vec<Option<Collider>>,
    /// Their distinct meshes and cube maps.
    shapes: shapes::ShapeTable,
    coarse: CoarsePhase,
    last: CoarseResult,
    last_recover: Vec<std::ops::Range<u32>>,
    /// The step's lists, kept so the frame path allocates nothing.
    scratch: StepScratch,
    last_params: SimParams,
    pipelines: passes::SimPipelines,
    cube_pass: cubemap::CubeMapPass,
    cube_maps: wgpu::Texture,
    cube_view: wgpu::TextureView,
    volume_pass: volume::VolumePass,
    volumes: wgpu::Texture,
    volume_view: wgpu::TextureView,
    /// The finer volumes of larger shapes (`SimConfig::max_fine_shapes`).
    fine_volumes: wgpu::Texture,
    fine_volume_view: wgpu::TextureView,
    /// The heightfield the collision keeps vertices above ([`ground`]),
    /// and where it lies (`None`: the plane through each clump's root).
    ground_view: wgpu::TextureView,
    ground: Option<GroundPlacement>,
    /// The pool of refined meshes.
    pub pool: pool::SlotPool,
    collider_buf: wgpu::Buffer,
    /// The collision pass's parameters, work list and bind group.
    collide: passes::WorkPass,
    /// The recover pass's.
    recover: passes::WorkPass,
    /// Indirect draw arguments of the refined meshes (instance count = high-water mark).
    pub draw_args: wgpu::Buffer,
    timer: GpuTimer,
    frame: u32,
    time: f64,
    /// Seconds simulated: the sum of every step's `dt`. The coarse phase's
    /// recovering window is measured on it, the clock the clumps' recover
    /// time counts down on, so both agree whatever `time` the caller passes.
    clock: f64,
    view: Option<SimView>,
    /// The step [`Simulation::prepare_step`] made ready for [`Simulation::record_step`].
    planned: Option<PlannedStep>,
    /// An editable field's release of the refined meshes of regenerated tiles.
    release: Option<release::ReleasePass>,
    /// Deformed clumps per octree leaf, read back for grass queries.
    deformed: deformed::DeformedCounts,
}

/// Where the collision's heightfield lies (`SimParams::ground_*`).
#[derive(Clone, Copy, Debug)]
struct GroundPlacement {
    min: [f32; 2],
    size: [f32; 2],
    res: [u32; 2],
}

/// A prepared step: chunk counts of the two passes and its CPU statistics.
struct PlannedStep {
    chunks: WorkChunks,
    stats: SimStats,
}

/// Work chunks of the collision and the recover pass.
struct WorkChunks {
    collide: u32,
    recover: u32,
}

/// Checks a step's time and time step.
pub fn check_step(time: f32, dt: f32) -> Result<()> {
    if !(dt.is_finite() && dt > 0.0 && dt < 10.0) {
        return Err(Error::invalid("time step", format!("{dt} s (must be in (0, 10))")));
    }
    if !time.is_finite() {
        return Err(Error::invalid("time", format!("{time} is not finite")));
    }
    Ok(())
}

impl SimStats {
    /// Fills the GPU half of the statistics from the pool counters the
    /// step left (contacts, occupancy, overflow).
    pub fn apply_counters(&mut self, c: &PoolCounters) {
        self.contacts = c.contacts;
        self.deformed = (self.pool_capacity as i64 - c.free_count as i64).max(0) as u32;
        self.pool_overflow = c.overflow;
    }
}

/// The lists a step is prepared in, kept between steps.
#[derive(Default)]
struct StepScratch {
    records: Vec<ColliderGpu>,
    ids: Vec<u32>,
    spheres: Vec<BoundingSphere>,
    collide: passes::WorkList,
    recover: passes::WorkList,
}

impl Simulation {
    /// Creates the collision system for `field`. The field's clumps carry
    /// the simulation state (slot, recover time): use one simulation per field.
    pub fn new(ctx: &GpuContext, field: &Field, config: SimConfig) -> Result<Self> {
        config.validate()?;
        let pool = pool::SlotPool::new(ctx, config.pool_capacity, config.rows * config.cols)?;
        let release = match field.stream() {
            Some(s) => Some(release::ReleasePass::new(ctx, &pool, s.slots())?),
            None => None,
        };
        let layers = crate::gpu::array_layers(6 * config.max_shapes);
        let max_layers = ctx.device.limits().max_texture_array_layers;
        if layers > max_layers {
            return Err(Error::TooLarge {
                what: format!("distance cube maps of {} collider shapes", config.max_shapes),
                requested: format!("{layers} texture layers"),
                limit: format!("{max_layers} layers (lower SimConfig::max_shapes)"),
            });
        }
        let max_depth = ctx.device.limits().max_texture_dimension_3d;
        for (shapes, res, what) in [
            (
                config.max_shapes,
                config.volume_resolution,
                "max_shapes or volume_resolution",
            ),
            (
                config.max_fine_shapes.min(config.max_shapes),
                config.fine_volume_resolution,
                "max_fine_shapes or fine_volume_resolution",
            ),
        ] {
            let depth = res * shapes;
            if depth > max_depth {
                return Err(Error::TooLarge {
                    what: format!("distance volumes of {shapes} collider shapes at {res}³ voxels"),
                    requested: format!("a 3D texture {depth} voxels deep"),
                    limit: format!("{max_depth} (lower SimConfig::{what})"),
                });
            }
        }
        let (_, ground_view) = ground::texture(ctx, None)?;
        ctx.checked("creating the collision system", || {
            let device = &ctx.device;
            let res = config.cube_resolution;
            let (cube_maps, cube_view) = cubemap::array_texture(device, res, layers);
            let (volumes, volume_view) = volume::volume_texture(
                device,
                "sward distance volumes",
                config.volume_resolution,
                config.max_shapes,
            );
            let (fine_volumes, fine_volume_view) = volume::volume_texture(
                device,
                "sward fine distance volumes",
                config.fine_volume_resolution,
                config.max_fine_shapes.min(config.max_shapes).max(1),
            );
            let buffer = |label, size: u64, usage| {
                device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(label),
                    size,
                    usage: usage | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                })
            };
            let storage = wgpu::BufferUsages::STORAGE;
            Self {
                collider_buf: buffer(
                    "sward colliders",
                    std::mem::size_of::<ColliderGpu>() as u64 * config.max_colliders as u64,
                    storage,
                ),
                collide: passes::WorkPass::new(device, "collision"),
                recover: passes::WorkPass::new(device, "recover"),
                draw_args: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("sward refined draw args"),
                    // wgpu's DrawIndexedIndirectArgs; the index count and
                    // first index are the draw's, the instances the pool's
                    // high-water mark (copied in `record`).
                    contents: bytemuck::cast_slice(&[0u32; 5]),
                    usage: wgpu::BufferUsages::INDIRECT | wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::COPY_SRC,
                }),
                pipelines: passes::SimPipelines::new(device),
                cube_pass: cubemap::CubeMapPass::new(device, res),
                cube_maps,
                cube_view,
                volume_pass: volume::VolumePass::new(device),
                volumes,
                volume_view,
                fine_volumes,
                fine_volume_view,
                ground_view,
                ground: None,
                coarse: CoarsePhase::new(&field.octree),
                last: CoarseResult::default(),
                last_recover: Vec::new(),
                scratch: StepScratch::default(),
                last_params: SimParams::default(),
                colliders: Vec::new(),
                shapes: shapes::ShapeTable::default(),
                timer: GpuTimer::new(ctx, 4),
                config,
                frame: 0,
                time: 0.0,
                clock: 0.0,
                view: None,
                planned: None,
                release,
                deformed: deformed::DeformedCounts::new(ctx, &pool, field),
                pool,
            }
        })
    }

    /// Tile slots whose clumps an edit is about to generate again: their
    /// refined meshes go back to the pool ([`Simulation::record_release`])
    /// and their octree leaves forget their contacts.
    pub fn release_tiles(&mut self, field: &Field, slots: &[u32]) {
        if let Some(r) = &mut self.release {
            r.queue(slots);
        }
        self.refresh_tiles(field, slots);
    }

    /// Takes the per-leaf counts of deformed clumps that have arrived
    /// (never waits; the layer calls it with its other readbacks).
    pub fn collect_deformed(&mut self, device: &wgpu::Device) {
        self.deformed.collect(device);
    }

    /// Deformed clumps per octree leaf (leaf order) of the newest step whose
    /// count has arrived, with that step's number.
    pub fn deformed_per_leaf(&self) -> Option<(u64, &[u32])> {
        self.deformed.latest()
    }

    /// Records the release of [`Simulation::release_tiles`]; call it before
    /// the field's generation of those tiles, in the same encoder.
    pub fn record_release(&mut self, queue: &wgpu::Queue, encoder: &mut wgpu::CommandEncoder, field: &Field) {
        if let (Some(r), Some(s)) = (&mut self.release, field.stream()) {
            r.record(queue, encoder, s.capacity());
        }
    }

    /// The configuration.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// Adds a collider at the identity transform (in the slot of a removed
    /// one, if any). A mesh equal to a live collider's (same vertices and
    /// triangles) shares its distance cube map: scale and pose come from the
    /// transform, so a crowd of one mesh costs one map.
    pub fn add_collider(&mut self, ctx: &GpuContext, mesh: ColliderMesh) -> Result<ColliderId> {
        let free = self.colliders.iter().position(Option::is_none);
        if free.is_none() && self.colliders.len() as u32 >= self.config.max_colliders {
            return Err(Error::invalid(
                "collider",
                format!(
                    "at most {} colliders (SimConfig::max_colliders)",
                    self.config.max_colliders
                ),
            ));
        }
        let shape = self.acquire_shape(ctx, mesh, true)?;
        let collider = Some(Collider {
            shape,
            transform: RigidTransform::default(),
        });
        let index = match free {
            Some(i) => {
                self.colliders[i] = collider;
                i
            }
            None => {
                self.colliders.push(collider);
                self.colliders.len() - 1
            }
        };
        Ok(ColliderId(index as u32))
    }

    /// Removes a collider: from the next step it touches no clump (the
    /// clumps it deformed recover in their recover time). Its id may be
    /// given to a collider added later.
    pub fn remove_collider(&mut self, id: ColliderId) -> Result<()> {
        let shape = self.collider(id)?.shape;
        self.shapes.release(shape);
        self.colliders[id.0 as usize] = None;
        while self.colliders.last().is_some_and(Option::is_none) {
            self.colliders.pop();
        }
        Ok(())
    }

    /// Colliders alive now.
    pub fn collider_count(&self) -> usize {
        self.colliders.iter().flatten().count()
    }

    /// Distinct collider meshes (distance cube maps) in use now.
    pub fn shape_count(&self) -> usize {
        self.shapes.count()
    }

    /// A shape slot for `mesh` (shared with an equal mesh when `shared`).
    fn acquire_shape(&mut self, ctx: &GpuContext, mesh: ColliderMesh, shared: bool) -> Result<u32> {
        let limit = self.config.max_shapes;
        let plan = shapes::VolumePlan {
            coarse: self.config.volume_resolution,
            fine: self.config.fine_volume_resolution,
            fine_slots: self.fine_slots(),
        };
        self.shapes.acquire(&ctx.device, mesh, (shared, limit), plan).ok_or_else(|| {
            Error::invalid(
                "collider",
                format!(
                    "at most {limit} distinct collider meshes (SimConfig::max_shapes); colliders of one mesh share its cube map"
                ),
            )
        })
    }

    /// Slots of the fine volume texture: `max_fine_shapes`, at most one a shape.
    fn fine_slots(&self) -> u32 {
        self.config.max_fine_shapes.min(self.config.max_shapes)
    }

    fn collider(&self, id: ColliderId) -> Result<&Collider> {
        self.colliders
            .get(id.0 as usize)
            .and_then(Option::as_ref)
            .ok_or_else(|| Error::invalid("collider", format!("no collider {}", id.0)))
    }

    fn collider_mut(&mut self, id: ColliderId) -> Result<&mut Collider> {
        self.colliders
            .get_mut(id.0 as usize)
            .and_then(Option::as_mut)
            .ok_or_else(|| Error::invalid("collider", format!("no collider {}", id.0)))
    }

    /// Sets a collider's transform for the next step. NaN, infinite or
    /// non-rigid transforms are rejected and the old one is kept.
    pub fn set_transform(&mut self, id: ColliderId, t: RigidTransform) -> Result<()> {
        t.validate()?;
        self.collider_mut(id)?.transform = t;
        Ok(())
    }

    /// Replaces an animated collider's vertices (same triangles); its cube
    /// map is rendered again at the next step. From the first call the
    /// collider has a shape (and cube map) of its own.
    pub fn set_vertices(&mut self, ctx: &GpuContext, id: ColliderId, positions: Vec<Vec3>) -> Result<()> {
        let old = self.collider(id)?.shape;
        let current = &self.shapes.get(old).mesh;
        if positions.len() != current.positions.len() {
            return Err(Error::InvalidMesh {
                mesh: format!("collider {}", id.0),
                reason: format!("{} vertices replace {}", positions.len(), current.positions.len()),
            });
        }
        let mesh = ColliderMesh::new(&format!("collider {}", id.0), positions, current.indices.clone())?;
        // The new shape is taken before the old is let go, so a full table
        // fails with the collider unchanged.
        let shape = self.acquire_shape(ctx, mesh, false)?;
        self.shapes.release(old);
        self.collider_mut(id)?.shape = shape;
        Ok(())
    }

    /// GPU records of the colliders at their current transforms, by id (a
    /// removed collider's record has a sphere no clump can meet).
    pub fn collider_records(&self) -> Vec<ColliderGpu> {
        let mut out = Vec::new();
        self.fill_collider_records(&mut out);
        out
    }

    /// [`Simulation::collider_records`] into `out` (cleared first).
    fn fill_collider_records(&self, out: &mut Vec<ColliderGpu>) {
        out.clear();
        out.extend(self.colliders.iter().map(|c| {
            let Some(c) = c else {
                return ColliderGpu::REMOVED;
            };
            let m = c.transform.matrix();
            let shape = self.shapes.get(c.shape);
            let (cube_c, half) = shape.cube;
            ColliderGpu {
                world_from_object: m.to_cols_array_2d(),
                object_from_world: m.inverse().to_cols_array_2d(),
                sphere: self.world_sphere(c).to_array(),
                cube: cube_c.extend(half).to_array(),
                map: c.shape,
                fine_volume: shape.volume.fine_slot.map_or(0, |f| f + 1),
                volume_resolution: shape.volume.resolution,
                ..Default::default()
            }
        }));
    }

    /// Colliders: meshes, transforms and GPU buffers, for drawing.
    pub fn collider_meshes(&self) -> impl Iterator<Item = (&ColliderMesh, Mat4, &wgpu::Buffer, &wgpu::Buffer)> + Clone {
        self.colliders.iter().flatten().map(|c| {
            let s = self.shapes.get(c.shape);
            (&s.mesh, c.transform.matrix(), &s.vertices, &s.indices)
        })
    }

    /// Colliders' world bounding spheres (centre, radius).
    pub fn collider_spheres(&self) -> impl Iterator<Item = glam::Vec4> + '_ {
        self.colliders.iter().flatten().map(|c| self.world_sphere(c))
    }

    /// A collider's shape's bounding sphere placed by its transform.
    fn world_sphere(&self, c: &Collider) -> glam::Vec4 {
        let (centre, r) = self.shapes.get(c.shape).sphere;
        c.transform
            .matrix()
            .transform_point3(centre)
            .extend(r * c.transform.scale)
    }

    /// Leaf states of the last step (node index, state), for the debug overlay.
    pub fn leaf_states(&self) -> impl Iterator<Item = (u32, NodeState)> + '_ {
        self.coarse
            .leaves()
            .iter()
            .copied()
            .zip(self.coarse.states.iter().copied())
    }

    /// Takes the refilled tile slots `changed` of a streamed field
    /// ([`Field::stream_to`]): their contacts are forgotten (a slot is
    /// refilled only once its old tile is idle), but for a tile that
    /// brought its lasting trails back, whose last contact is restored.
    pub fn refresh_tiles(&mut self, field: &Field, changed: &[u32]) {
        self.coarse.refresh(&field.octree, changed);
        for &k in changed {
            if let Some(t) = field.restored_contact(k) {
                self.coarse.set_last_contact(k, t);
            }
        }
    }

    /// What leaf `k` (tile slot `k` of a streamed field) holds after the
    /// last step: clumps colliding or recovering with refined meshes keep
    /// their slot; lasting trails that can still show may leave with it.
    pub fn slot_use(&self, k: u32) -> crate::field::SlotUse {
        use crate::field::SlotUse;
        let working = self
            .coarse
            .states
            .get(k as usize)
            .is_some_and(|s| *s != NodeState::NonColliding);
        let since = self.coarse.since_contact(k);
        if working {
            SlotUse::Busy
        } else if self.config.lasting_trails && since <= self.config.recover_duration as f64 * 1.05 + 0.1 {
            SlotUse::Trailed(self.clock - since)
        } else {
            SlotUse::Idle
        }
    }

    /// The distance cube maps (6 layers per collider shape).
    pub fn cube_maps(&self) -> &wgpu::Texture {
        &self.cube_maps
    }

    /// The GPU collider records buffer.
    pub fn collider_buffer(&self) -> &wgpu::Buffer {
        &self.collider_buf
    }

    /// The simulation clock: the sum of the steps' `dt` (s).
    pub fn clock(&self) -> f64 {
        self.clock
    }

    /// The recover-pass parameters (rows, cols for drawing).
    pub fn params_buffer(&self) -> &wgpu::Buffer {
        &self.recover.params
    }

    /// Bytes of GPU memory held (pool, cube maps, collider buffers).
    pub fn gpu_bytes(&self) -> u64 {
        let r = self.config.cube_resolution as u64;
        let v = self.config.volume_resolution as u64;
        let f = self.config.fine_volume_resolution as u64;
        self.pool.bytes()
            + r * r * 16 * 6 * self.config.max_shapes as u64
            + v * v * v * 4 * self.config.max_shapes as u64
            + f * f * f * 4 * self.fine_slots().max(1) as u64
            + self.collider_buf.size()
            + self.collide.chunks.size()
            + self.recover.chunks.size()
    }

    fn sim_params(&self, wind: crate::base::wind::WindUniform, dt: f32, chunk_count: u32) -> SimParams {
        SimParams {
            wind,
            rows: self.config.rows,
            cols: self.config.cols,
            spring_iterations: self.config.spring_iterations,
            frame: self.frame,
            stiffness: self.config.stiffness,
            dt,
            recover_duration: self.config.recover_duration,
            recover_mode: (self.config.recover_mode == RecoverMode::Paper) as u32,
            collider_count: self.colliders.len() as u32,
            cube_resolution: self.config.cube_resolution,
            capacity: self.config.pool_capacity,
            chunk_count,
            collider_model: match self.config.collider_model {
                ColliderModel::DistanceCubeMap => 0,
                ColliderModel::BoundingSphere => 1,
                ColliderModel::DistanceVolume => 2,
            },
            clock: self.clock as f32,
            lasting_trails: self.config.lasting_trails as u32,
            volume_resolution: self.config.volume_resolution,
            ground_min: self.ground.map_or([0.0; 2], |g| g.min),
            ground_size: self.ground.map_or([0.0; 2], |g| g.size),
            ground_res: self.ground.map_or([0; 2], |g| g.res),
            ground: self.ground.is_some() as u32,
            _pad_ground: 0,
        }
    }

    /// Keeps the refined meshes' free vertices above `terrain` (the
    /// heightfield the field's clumps stand on) instead of above the plane
    /// through each clump's root: that plane leaves blades inside a
    /// collider that rests on ground bending away from the root. A
    /// heightfield larger than the device's 2D textures is resampled to
    /// fit ([`ground::fitted`]); a ground mesh's field keeps the plane.
    pub fn set_ground(&mut self, ctx: &GpuContext, terrain: &crate::Terrain) -> Result<()> {
        let t = ground::fitted(terrain, ctx.device.limits().max_texture_dimension_2d)?;
        let (_, view) = ground::texture(ctx, Some(&t))?;
        self.ground = Some(GroundPlacement {
            min: t.origin.to_array(),
            size: t.size.to_array(),
            res: [t.resolution.0, t.resolution.1],
        });
        self.ground_view = view;
        self.collide.group = None;
        self.recover.group = None;
        Ok(())
    }

    /// The bind groups of both passes (made again when a work list grew).
    fn ensure_bind_groups(&mut self, ctx: &GpuContext, field: &Field) {
        for pass in [&mut self.collide, &mut self.recover] {
            if pass.group.is_some() {
                continue;
            }
            let buffers = [
                &pass.params,
                &field.clumps,
                &self.collider_buf,
                &pass.chunks,
                &self.pool.info,
                &self.pool.vertices,
                &self.pool.free,
                &self.pool.counters,
                &field.trails,
            ];
            pass.group = Some(passes::bind_group(
                &ctx.device,
                &self.pipelines.layout,
                pass.name,
                buffers,
                [
                    &self.cube_view,
                    &self.volume_view,
                    &self.fine_volume_view,
                    &self.ground_view,
                ],
            ));
        }
    }

    /// Simulates the frame at `time` seconds, `dt` seconds after the last
    /// one, and waits for the GPU: [`Simulation::prepare_step`], then
    /// [`Simulation::record_step`] into an encoder of its own, submitted,
    /// then the pool counters and pass times read back. For tests and
    /// tools; a frame loop uses the two halves (see [`crate::GrassLayer`]),
    /// which never wait.
    pub fn step(
        &mut self,
        ctx: &GpuContext,
        field: &Field,
        wind: &crate::Wind,
        time: f32,
        dt: f32,
    ) -> Result<SimStats> {
        self.prepare_step(ctx, field, wind, time, dt)?;
        let mut timer = std::mem::replace(&mut self.timer, GpuTimer::inert());
        timer.begin_frame();
        let mut enc = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("sward simulation step"),
        });
        let mut stats = self.record_step(ctx, field, &mut enc, &mut timer);
        timer.resolve(&mut enc);
        ctx.queue.submit([enc.finish()]);
        let counters: Vec<PoolCounters> = readback::read_pod(ctx, &self.pool.counters, 1)?;
        stats.apply_counters(&counters[0]);
        stats.passes = timer.read(ctx)?;
        self.timer = timer;
        Ok(stats)
    }

    /// The CPU half of a step at `time` seconds, `dt` after the last one:
    /// validates both, runs the coarse phase (§5.1) and writes this step's
    /// parameters, work lists and collider records to the queue. Recovery
    /// runs on one clock, the sum of the steps' `dt`, in the coarse phase
    /// and in the clumps alike: a caller whose `time` stops or jumps
    /// (pause, time scale, dropped frames) cannot leave clumps deformed for
    /// ever. On error nothing is written and the step is not counted.
    pub fn prepare_step(
        &mut self,
        ctx: &GpuContext,
        field: &Field,
        wind: &crate::Wind,
        time: f32,
        dt: f32,
    ) -> Result<()> {
        check_step(time, dt)?;
        self.frame += 1;
        self.time = time as f64;
        self.clock += dt as f64;
        let mut sc = std::mem::take(&mut self.scratch);
        self.fill_collider_records(&mut sc.records);
        // Removed colliders (negative radius) take no part in the coarse
        // phase: `ids` maps its collider indices back to collider ids.
        sc.ids.clear();
        sc.spheres.clear();
        for (i, r) in sc.records.iter().enumerate().filter(|(_, r)| r.sphere[3] >= 0.0) {
            sc.ids.push(i as u32);
            sc.spheres.push(BoundingSphere {
                center: Vec3::from_slice(&r.sphere[..3]),
                radius: r.sphere[3],
            });
        }
        let (ids, spheres) = (&sc.ids, &sc.spheres);
        // With lasting trails a leaf recovers for the one step after its
        // last contact, which turns its refined meshes into trails.
        let window = if self.config.lasting_trails {
            0.0
        } else {
            self.config.recover_duration as f64 * 1.05 + 0.1
        };
        let coarse_start = std::time::Instant::now();
        let mut last = std::mem::take(&mut self.last);
        if self.config.coarse_phase {
            self.coarse
                .update_into(spheres, self.clock, window, self.view.as_ref(), &mut last);
            last.collider_ids.iter_mut().for_each(|i| *i = ids[*i as usize]);
        } else {
            if field.stream().is_some() {
                // The leaf states still say which tiles a streamed field
                // must keep (`slot_use`); the work is every clump.
                self.coarse.update_into(spheres, self.clock, window, None, &mut last);
            }
            // Every filled leaf (a streamed field's slots are not contiguous).
            last.clear();
            for leaf in field.octree.leaves().filter(|n| !n.tiles.is_empty()) {
                last.colliding_tiles += leaf.tiles.len() as u32;
                last.push_colliding(leaf.clumps.clone(), ids);
            }
        }
        self.last = last;
        let coarse_ms = coarse_start.elapsed().as_secs_f64() * 1e3;
        sc.collide.fill(&self.last.colliding, |k| self.last.colliders_of(k));
        let recover_ranges = &mut self.last_recover;
        recover_ranges.clear();
        recover_ranges.extend_from_slice(&self.last.colliding);
        for r in &self.last.recovering {
            coarse::push_merged(recover_ranges, r.clone());
        }
        recover_ranges.sort_unstable_by_key(|r| r.start);
        sc.recover.fill(recover_ranges, |_| &[]);

        for (pass, work) in [(&mut self.collide, &sc.collide), (&mut self.recover, &sc.recover)] {
            pass.ensure_capacity(ctx, (work.words.len().max(4) * 4) as u64)?;
        }
        let windu = wind.uniform(self.time as f32);
        self.last_params = self.sim_params(windu, dt, 0);
        self.write_step(&ctx.queue, windu, dt, [&sc.collide, &sc.recover], &sc.records);
        let clumps_recovering = self.last_recover.iter().map(|r| r.len() as u32).sum();
        let chunks = WorkChunks {
            collide: sc.collide.chunks,
            recover: sc.recover.chunks,
        };
        self.scratch = sc;
        self.planned = Some(PlannedStep {
            chunks,
            stats: SimStats {
                colliding_tiles: self.last.colliding_tiles,
                recovering_tiles: self.last.recovering_tiles,
                skipped_tiles: self.last.skipped_tiles,
                clumps_tested: self.last.colliding.iter().map(|r| r.len() as u32).sum(),
                clumps_recovering,
                pool_capacity: self.config.pool_capacity,
                coarse_ms,
                ..Default::default()
            },
        });
        Ok(())
    }

    /// Writes a step's parameters, work lists (collision, recover) and
    /// collider records, and resets the per-step pool counters.
    fn write_step(
        &self,
        q: &wgpu::Queue,
        wind: crate::base::wind::WindUniform,
        dt: f32,
        work: [&passes::WorkList; 2],
        records: &[ColliderGpu],
    ) {
        for (list, pass) in work.iter().zip([&self.collide, &self.recover]) {
            let p = self.sim_params(wind, dt, list.chunks);
            q.write_buffer(&pass.params, 0, bytemuck::bytes_of(&p));
            if !list.words.is_empty() {
                q.write_buffer(&pass.chunks, 0, bytemuck::cast_slice(&list.words));
            }
        }
        if !records.is_empty() {
            q.write_buffer(&self.collider_buf, 0, bytemuck::cast_slice(records));
        }
        // Reset the per-step counters (overflow, contacts), keep the rest.
        q.write_buffer(&self.pool.counters, 4, bytemuck::bytes_of(&0u32));
        q.write_buffer(&self.pool.counters, 12, bytemuck::bytes_of(&0u32));
    }

    /// The GPU half of the prepared step, into the caller's encoder: cube
    /// maps of new or reshaped colliders, the collision and the recover
    /// pass, timed on `timer`. Returns the step's CPU statistics; the GPU
    /// counters ([`PoolCounters`], see [`SimStats::apply_counters`]) are in
    /// `pool.counters` once the GPU has run it. Records nothing when no
    /// step was prepared since the last call.
    pub fn record_step(
        &mut self,
        ctx: &GpuContext,
        field: &Field,
        enc: &mut wgpu::CommandEncoder,
        timer: &mut GpuTimer,
    ) -> SimStats {
        let Some(plan) = self.planned.take() else {
            return SimStats::default();
        };
        let dirty = self.shapes.dirty_mut().count();
        let span = if dirty > 0 { timer.span("cube maps") } else { None };
        let mut rendered = 0;
        let volumes = dirty > 0 && self.config.collider_model == ColliderModel::DistanceVolume;
        if volumes {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("sward distance volume bake pass"),
                timestamp_writes: timer.compute_pass("distance volumes"),
            });
            // A buffer each (baking is rare: a new or reshaped mesh), copied
            // into the shapes' slots after the pass.
            let baked: Vec<(u32, shapes::ShapeVolume, wgpu::Buffer)> = self
                .shapes
                .dirty_mut()
                .map(|(slot, shape)| {
                    let mesh = (&shape.mesh, &shape.vertices, &shape.indices);
                    let res = shape.volume.resolution;
                    let output = self.volume_pass.bake(&ctx.device, &mut pass, mesh, res);
                    (slot, shape.volume, output)
                })
                .collect();
            drop(pass);
            for (slot, v, output) in &baked {
                let (texture, z) = match v.fine_slot {
                    Some(f) => (&self.fine_volumes, f * self.config.fine_volume_resolution),
                    None => (&self.volumes, slot * self.config.volume_resolution),
                };
                self.volume_pass.copy(enc, output, texture, z, v.resolution);
            }
        }
        for (slot, shape) in self.shapes.dirty_mut() {
            let stamps = span
                .as_ref()
                .map(|(set, q)| (set, *q, rendered == 0, rendered + 1 == dirty));
            self.cube_pass.record(
                &ctx.device,
                enc,
                &self.cube_maps,
                slot,
                &shape.mesh,
                &shape.vertices,
                &shape.indices,
                stamps,
            );
            shape.dirty = false;
            rendered += 1;
        }
        self.ensure_bind_groups(ctx, field);
        let work = [
            (&self.collide, &self.pipelines.collide, plan.chunks.collide),
            (&self.recover, &self.pipelines.recover, plan.chunks.recover),
        ];
        for (pass, pipeline, n) in work {
            let (Some(group), true) = (&pass.group, n > 0) else {
                continue;
            };
            let mut cpass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some(&pass.label),
                timestamp_writes: timer.compute_pass(pass.name),
            });
            cpass.set_pipeline(pipeline);
            cpass.set_bind_group(0, group, &[]);
            let (x, y) = passes::dispatch_size(n);
            cpass.dispatch_workgroups(x, y, 1);
        }
        // Instance count of the refined-mesh draw = high-water mark of the pool.
        enc.copy_buffer_to_buffer(&self.pool.counters, 8, &self.draw_args, 4, 4);
        self.deformed.record(enc, self.frame as u64);
        SimStats {
            cube_maps_rendered: rendered as u32,
            ..plan.stats
        }
    }

    /// Simulation culling: from now on, collisions are computed only
    /// in leaves near `view`'s camera or its loosened frustum; recovery
    /// runs everywhere. `None` (the default) simulates every overlapped leaf.
    pub fn set_view(&mut self, view: Option<SimView>) {
        self.view = view;
    }

    /// The work of the last step: the collision pass's clump ranges, the
    /// recover pass's ranges, and the parameters both ran with (chunk count
    /// zeroed). The CPU reference replays a step from these.
    pub fn last_work(&self) -> (&[std::ops::Range<u32>], &[std::ops::Range<u32>], SimParams) {
        (&self.last.colliding, &self.last_recover, self.last_params)
    }

    /// Reads the pool: slot records, current vertices and contact vertices (tests, tools).
    pub fn read_pool(&self, ctx: &GpuContext) -> Result<PoolSnapshot> {
        let cap = self.config.pool_capacity as usize;
        let n = cap * (self.config.rows * self.config.cols) as usize;
        let counters: Vec<PoolCounters> = readback::read_pod(ctx, &self.pool.counters, 1)?;
        let both: Vec<[f32; 4]> = readback::read_pod(ctx, &self.pool.vertices, 2 * n)?;
        Ok(PoolSnapshot {
            info: readback::read_pod(ctx, &self.pool.info, cap)?,
            vertices: pool::half_of(&both, n / cap.max(1), 0),
            contact: pool::half_of(&both, n / cap.max(1), 1),
            free: readback::read_pod(ctx, &self.pool.free, cap)?,
            counters: counters[0],
        })
    }

    /// Reads one collider's distance volume (tests, tools).
    pub fn read_volume(&self, ctx: &GpuContext, id: ColliderId) -> Result<volume::cpu::DistanceVolume> {
        let slot = self.collider(id)?.shape;
        let shape = self.shapes.get(slot);
        let (center, half) = shape.cube;
        let res = shape.volume.resolution;
        let (texture, stride, index) = match shape.volume.fine_slot {
            Some(f) => (&self.fine_volumes, self.config.fine_volume_resolution, f),
            None => (&self.volumes, self.config.volume_resolution, slot),
        };
        // From depth 0 to the slot's end: wgpu 30's GL backend reads a 3D
        // texture's slices from depth 0 only (a copy from a later origin
        // reads nothing), so the slot is the last `stride` slices read.
        let all = wgpu::TextureAspect::All;
        let bytes = readback::read_texture_region(ctx, texture, 0, all, 4, 0..(index + 1) * stride)?;
        let texels: &[f32] = bytemuck::cast_slice(&bytes);
        // The volume is the slot's corner of `res`³ voxels.
        let first = (stride * stride * stride * index) as usize;
        let at = |x: u32, y: u32, z: u32| texels[first + ((z * stride + y) * stride + x) as usize];
        let voxels = (0..res)
            .flat_map(|z| (0..res).flat_map(move |y| (0..res).map(move |x| (x, y, z))))
            .map(|(x, y, z)| at(x, y, z))
            .collect();
        Ok(volume::cpu::DistanceVolume {
            center,
            half,
            resolution: res,
            voxels,
        })
    }

    /// Reads one collider's cube map faces (tests, tools).
    pub fn read_cube_map(&self, ctx: &GpuContext, id: ColliderId) -> Result<cubemap::cpu::CubeMap> {
        let slot = self.collider(id)?.shape;
        let shape = self.shapes.get(slot);
        let res = self.config.cube_resolution;
        let all = wgpu::TextureAspect::All;
        let bytes = readback::read_texture_region(ctx, &self.cube_maps, 0, all, 16, slot * 6..slot * 6 + 6)?;
        let texels: Vec<[f32; 4]> = bytemuck::pod_collect_to_vec(&bytes);
        let faces = texels.chunks_exact((res * res) as usize).map(<[_]>::to_vec).collect();
        let (center, half) = shape.cube;
        Ok(cubemap::cpu::CubeMap {
            center,
            half,
            resolution: res,
            faces,
        })
    }
}

/// Vertex and index buffers of a mesh (for the cube maps and for drawing).
pub fn upload_mesh_buffers(device: &wgpu::Device, mesh: &ColliderMesh) -> (wgpu::Buffer, wgpu::Buffer) {
    upload_vertex_buffers(device, &mesh.vertices(), &mesh.indices)
}

/// Vertex and index buffers of any triangle mesh in the collider vertex layout.
pub fn upload_vertex_buffers(
    device: &wgpu::Device,
    vertices: &[crate::base::collider::ColliderVertex],
    indices: &[u32],
) -> (wgpu::Buffer, wgpu::Buffer) {
    let v = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("sward collider vertices"),
        contents: bytemuck::cast_slice(vertices),
        // Storage: the distance volume bake reads the triangles.
        usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::STORAGE,
    });
    let i = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("sward collider indices"),
        contents: bytemuck::cast_slice(indices),
        usage: wgpu::BufferUsages::INDEX | wgpu::BufferUsages::STORAGE,
    });
    (v, i)
}
