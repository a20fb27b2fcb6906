//! The grass field: clump generation (§4), tiles and the tile octree (§3).

pub mod clump;
mod editing;
pub use editing::tiles_reading;
pub mod generate;
pub mod mesh;
pub mod octree;
pub mod stream;
pub mod tiles;
pub mod trail;
pub mod trail_archive;

pub use clump::Clump;

use crate::{Error, GpuContext, Result, Scene};
use generate::{GenParams, GeneratePass};
use glam::Vec2;
use octree::{Aabb, Octree};
use tiles::{ClumpReach, TileGrid};

/// How the field is generated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldConfig {
    /// Clumps per m² where the extent map is 1.
    pub density: f32,
    /// Edge of a tile in metres (rounded so tiles fill the terrain).
    pub tile_size: f32,
    /// Mean clump width and height in metres.
    pub clump_size: Vec2,
    /// Largest lean: horizontal offset of the top per metre of height.
    pub max_lean: f32,
    /// Random seed.
    pub seed: u32,
    /// Stream the tiles around the camera instead of generating the whole
    /// terrain ([`stream`]); `None`: the whole field up front.
    pub stream: Option<stream::StreamConfig>,
    /// Generate a whole heightfield field into one tile slot per tile, so
    /// runtime edits ([`Field::apply_edit`]) can grow or shrink any tile.
    /// Costs the clump memory of every candidate cell (the densest tile's
    /// cells in every slot). A streamed field is always editable.
    pub editable: bool,
}

impl Default for FieldConfig {
    fn default() -> Self {
        Self {
            density: 24.0,
            tile_size: 4.0,
            clump_size: Vec2::new(0.6, 0.45),
            max_lean: 0.6,
            seed: 1,
            stream: None,
            editable: false,
        }
    }
}

impl FieldConfig {
    /// Clumps per m² at full extent: up to a dense lawn.
    pub const DENSITY: std::ops::RangeInclusive<f32> = 0.01..=10_000.0;
    /// Tile edge in metres: below half a metre a tile holds too few clumps
    /// to be worth a draw and a coarse-phase test.
    pub const TILE_SIZE: std::ops::RangeInclusive<f32> = 0.5..=512.0;
    /// Mean clump width and height in metres.
    pub const CLUMP_SIZE: std::ops::RangeInclusive<f32> = 0.01..=100.0;
    /// Largest lean (horizontal offset per metre of height).
    pub const MAX_LEAN: std::ops::RangeInclusive<f32> = 0.0..=10.0;
    /// The most tiles a field has (2048 x 2048: an 8 km terrain of 4 m tiles).
    pub const MAX_TILES: u64 = 1 << 22;

    /// Checks the ranges of every parameter.
    pub fn validate(&self) -> Result<()> {
        use crate::error::check_range;
        check_range("density", self.density, Self::DENSITY, "clumps/m²")?;
        check_range("tile size", self.tile_size, Self::TILE_SIZE, "m")?;
        check_range("clump width", self.clump_size.x, Self::CLUMP_SIZE, "m")?;
        check_range("clump height", self.clump_size.y, Self::CLUMP_SIZE, "m")?;
        check_range("max lean", self.max_lean, Self::MAX_LEAN, "")?;
        self.stream.as_ref().map_or(Ok(()), |s| s.validate())
    }

    /// Tiles and the most clumps (every candidate cell kept) a terrain of
    /// `terrain_size` metres gets; an error when the tiles are more than
    /// [`FieldConfig::MAX_TILES`]. Cheap: callers check it before any long work.
    pub fn capacity(&self, terrain_size: Vec2) -> Result<(u64, u64)> {
        self.validate()?;
        let count = (terrain_size / self.tile_size).round().max(Vec2::ONE);
        let tiles = count.x as u64 * count.y as u64;
        if tiles > Self::MAX_TILES {
            return Err(Error::invalid(
                "tile size",
                format!(
                    "{} m on a {} x {} m terrain gives {tiles} tiles, more than {}; use a tile size of at least {:.1} m",
                    self.tile_size,
                    terrain_size.x,
                    terrain_size.y,
                    Self::MAX_TILES,
                    (terrain_size.x * terrain_size.y / Self::MAX_TILES as f32).sqrt()
                ),
            ));
        }
        let cells = self.cells(terrain_size);
        Ok((tiles, cells.x as u64 * cells.y as u64))
    }

    /// Checks, before anything is generated, that the clump buffer of a
    /// terrain of `terrain_size` metres fits the device: the error names the
    /// density and the largest terrain that fits.
    pub fn check_fits(&self, ctx: &GpuContext, terrain_size: Vec2) -> Result<()> {
        let limits = ctx.device.limits();
        self.check_clump_buffer(
            terrain_size,
            limits.max_storage_buffer_binding_size.min(limits.max_buffer_size),
        )
    }

    /// The densest field's clump buffer on `terrain_size` against `limit`
    /// bytes (no device needed: scene loading checks it before the terrain).
    pub fn check_clump_buffer(&self, terrain_size: Vec2, limit: u64) -> Result<()> {
        let (_, clumps) = self.capacity(terrain_size)?;
        let per = std::mem::size_of::<Clump>() as u64;
        let bytes = clumps.saturating_mul(per);
        if bytes <= limit {
            return Ok(());
        }
        let fits = (limit as f64 / per as f64 / self.density as f64).sqrt();
        Err(Error::TooLarge {
            what: format!(
                "the clump buffer of a {} x {} m terrain at {} clumps/m² (up to {clumps} clumps; at this density a square terrain of at most {fits:.0} m fits)",
                terrain_size.x, terrain_size.y, self.density
            ),
            requested: format!("{bytes} bytes"),
            limit: format!("{limit} bytes"),
        })
    }

    /// Candidate cells along x and z of one grid over a terrain of
    /// `terrain_size` metres: `density` per m², rounded per axis (so the
    /// realised density is within 1 % of it once each axis has 100 cells).
    pub fn cells(&self, terrain_size: Vec2) -> glam::UVec2 {
        (terrain_size * self.density.sqrt()).round().max(Vec2::ONE).as_uvec2()
    }

    /// The furthest a clump reaches from its root.
    pub fn reach(&self) -> ClumpReach {
        // Extremes of the jitter terms in generate.wgsl: width x1.3, height x1.35.
        let w = self.clump_size.x * 1.3;
        let h = self.clump_size.y * 1.35;
        let sink = crate::shaders::constants::ROOT_SINK;
        ClumpReach {
            half_width: 0.5 * w,
            length: h * ((1.0 + sink) * (1.0 + sink) + self.max_lean * self.max_lean).sqrt(),
            sink: h * sink,
            root_slack: 0.0,
        }
    }
}

/// A generated field on the GPU, with its tiles and octree.
pub struct Field {
    /// All clumps, tile by tile in octree order (`STORAGE | COPY_SRC | COPY_DST`).
    pub clumps: wgpu::Buffer,
    /// Number of clumps in `clumps`.
    pub clump_count: u32,
    /// One [`trail::Trail`] per clump of `clumps` (zero: none), written by
    /// the simulation, read by the card draw and the culling.
    pub trails: wgpu::Buffer,
    /// The tile grid.
    pub tiles: TileGrid,
    /// Bounds of each tile (by tile index).
    pub tile_bounds: Vec<Aabb>,
    /// The octree; leaves index ranges of `clumps`.
    pub octree: Octree,
    /// The generation parameters used (the CPU reference takes the same).
    pub params: GenParams,
    /// The configuration.
    pub config: FieldConfig,
    /// A streamed field's residency and generator.
    stream: Option<Streamed>,
    /// A ground mesh field's triangles and tiles.
    mesh: Option<mesh::MeshPlan>,
}

/// A zeroed lasting-trail buffer (8 bytes) for every clump `clumps` holds.
fn trail_buffer(ctx: &GpuContext, clumps: &wgpu::Buffer) -> Result<wgpu::Buffer> {
    let count = clumps.size() / std::mem::size_of::<Clump>() as u64;
    let bytes = count.max(1) * std::mem::size_of::<trail::Trail>() as u64;
    ctx.check_buffer_size("the lasting-trail buffer (8 bytes a clump)", bytes)?;
    ctx.allocate("the lasting-trail buffer", bytes, || {
        ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("sward lasting trails"),
            size: bytes,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    })
}

/// The two halves of streaming, and the maps the tiles are generated from.
struct Streamed {
    residency: stream::TileStream,
    generator: stream::StreamGenerator,
    /// The layout maps with their edits (a streamed or editable field's own copy).
    maps: crate::LayoutMaps,
    /// Every tile is resident and stays so (an editable whole field).
    whole: bool,
    /// Zeros of one tile slot's trails, to clear a refilled slot's.
    no_trails: Vec<u8>,
    /// The trails of evicted tiles, until they stream in again.
    archive: trail_archive::TrailArchive,
    /// (slot, last contact) of the slots the last update refilled with a
    /// tile that brought its trails back.
    restored: Vec<(u32, f64)>,
}

/// What a tile slot's clumps hold, as the simulation knows it: whether a
/// streamed field may empty the slot, and what it keeps if it does.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SlotUse {
    /// Standing clumps: the slot may take another tile.
    Idle,
    /// Clumps in contact or with refined meshes recovering: the tile keeps
    /// its slot.
    Busy,
    /// Lasting trails that can still show, the last contact at this
    /// simulation clock (s): the tile may leave, its trails go with it.
    Trailed(f64),
}

impl Field {
    /// Generation parameters, tile grid, tile bounds and octree for a scene.
    pub fn plan(
        scene: &Scene,
        config: &FieldConfig,
        texture_count: u32,
    ) -> Result<(GenParams, TileGrid, Vec<Aabb>, Octree)> {
        config.capacity(scene.terrain.size)?;
        let (params, tiles, reach) = Self::gen_params(scene, config, texture_count)?;
        let tile_bounds: Vec<Aabb> = (0..tiles.len() as u32)
            .map(|i| tiles.bounds(&scene.terrain, i, reach))
            .collect();
        let octree = Octree::build(&tile_bounds, 1);
        Ok((params, tiles, tile_bounds, octree))
    }

    /// The generator's parameters, the tile grid and the reach of a clump
    /// beyond its tile (whole or streamed fields alike).
    fn gen_params(
        scene: &Scene,
        config: &FieldConfig,
        texture_count: u32,
    ) -> Result<(GenParams, TileGrid, ClumpReach)> {
        check_texture_count(texture_count)?;
        let terrain = &scene.terrain;
        let tiles = TileGrid::new(terrain, config.tile_size);
        if tiles.count.x as u64 * tiles.count.y as u64 >= 1 << 32 {
            return Err(Error::invalid(
                "tile size",
                format!(
                    "{} m on a {} m terrain gives 2^32 tiles or more",
                    config.tile_size, terrain.size
                ),
            ));
        }
        let cells = config.cells(terrain.size);
        let mut reach = config.reach();
        // A tile holds the cells whose lower edge lies in it: a root can lie
        // up to one cell beyond the tile's far edge.
        reach.root_slack = (terrain.size / cells.as_vec2()).max_element();
        let params = GenParams {
            world_min: terrain.origin.to_array(),
            world_size: terrain.size.to_array(),
            tiles: tiles.count.to_array(),
            height_res: [terrain.resolution.0, terrain.resolution.1],
            layout_res: [scene.maps.resolution.0, scene.maps.resolution.1],
            cells: cells.to_array(),
            seed: config.seed,
            clump_size: config.clump_size.to_array(),
            max_lean: config.max_lean,
            texture_count,
            ..Default::default()
        };
        generate::check_params(&params)?;
        Ok((params, tiles, reach))
    }

    /// Generates the field on the GPU (§4).
    /// With `config.stream` the field starts empty and fills around the
    /// eye of each [`Field::stream_to`].
    pub fn generate(ctx: &GpuContext, scene: &Scene, config: &FieldConfig, texture_count: u32) -> Result<Self> {
        if let Some(ground) = &scene.ground {
            if config.stream.is_some() {
                return Err(Error::invalid(
                    "stream",
                    "a field on a ground mesh is generated whole; streaming is for heightfields",
                ));
            }
            return Self::on_mesh(ctx, scene, ground, config, texture_count);
        }
        if let Some(sc) = config.stream {
            return Self::streamed(ctx, scene, config, texture_count, sc);
        }
        if config.editable {
            return Self::editable(ctx, scene, config, texture_count);
        }
        config.check_fits(ctx, scene.terrain.size)?;
        let (params, tiles, tile_bounds, mut octree) = Self::plan(scene, config, texture_count)?;
        let pass = GeneratePass::new(ctx)?;
        let (counts, clumps) = pass.run(ctx, params, &scene.terrain, &scene.maps, &octree.tile_order)?;
        octree.assign_clumps(&counts);
        let clump_count = counts.iter().map(|&c| c as u64).sum::<u64>();
        let clump_count = u32::try_from(clump_count)
            .map_err(|_| Error::invalid("density", format!("{clump_count} clumps exceed 2^32")))?;
        log::info!(
            "field: {clump_count} clumps in {} tiles ({} x {}), {} octree nodes",
            tiles.len(),
            tiles.count.x,
            tiles.count.y,
            octree.nodes.len()
        );
        Ok(Self {
            trails: trail_buffer(ctx, &clumps)?,
            clumps,
            clump_count,
            tiles,
            tile_bounds,
            octree,
            params,
            config: *config,
            stream: None,
            mesh: None,
        })
    }

    /// The field of a ground mesh (§4 over its triangles, [`mesh`]).
    fn on_mesh(
        ctx: &GpuContext,
        scene: &Scene,
        ground: &crate::scene::Ground,
        config: &FieldConfig,
        texture_count: u32,
    ) -> Result<Self> {
        config.validate()?;
        check_texture_count(texture_count)?;
        let mut blockers = Vec::new();
        for v in scene.keep_out_volumes()? {
            blockers.extend(v.triangles()?);
        }
        let plan = mesh::MeshPlan::new(ground, &blockers, scene.maps.resolution, config)?;
        let bytes = plan.candidates.max(1) * std::mem::size_of::<Clump>() as u64;
        ctx.check_buffer_size(
            &format!("the clump buffer of the ground mesh {}", ground.mesh.name),
            bytes,
        )?;
        let params = mesh::gen_params(&plan, ground.mapping, scene.maps.resolution, config, texture_count);
        let mut octree = Octree::build(&plan.tile_bounds, 1);
        let pass = GeneratePass::for_mesh(ctx)?;
        let (counts, clumps) = pass.run_mesh(ctx, params, &plan, &scene.maps, &octree.tile_order)?;
        octree.assign_clumps(&counts);
        let clump_count = counts.iter().sum::<u32>();
        log::info!(
            "field: {clump_count} clumps on the ground mesh {} ({} triangles after splitting) in {} tiles, {} octree nodes",
            ground.mesh.name,
            plan.triangles.len(),
            plan.tiles.len(),
            octree.nodes.len()
        );
        Ok(Self {
            trails: trail_buffer(ctx, &clumps)?,
            clumps,
            clump_count,
            tiles: plan.tiles,
            tile_bounds: plan.tile_bounds.clone(),
            octree,
            params,
            config: *config,
            stream: None,
            mesh: Some(plan),
        })
    }

    /// A ground mesh field's plan (`None` over a heightfield).
    pub fn mesh_plan(&self) -> Option<&mesh::MeshPlan> {
        self.mesh.as_ref()
    }

    /// An empty streamed field: a pool of tile slots, each of the most
    /// clumps a tile has, and the generator that fills them.
    fn streamed(
        ctx: &GpuContext,
        scene: &Scene,
        config: &FieldConfig,
        texture_count: u32,
        sc: stream::StreamConfig,
    ) -> Result<Self> {
        config.validate()?;
        let (params, tiles, reach) = Self::gen_params(scene, config, texture_count)?;
        let residency = stream::TileStream::new(sc, tiles, params, reach, &scene.terrain, &scene.maps)?;
        let (slots, capacity) = (residency.slots(), residency.capacity());
        let total = slots as u64 * capacity as u64;
        let bytes = total.max(1) * std::mem::size_of::<Clump>() as u64;
        ctx.check_buffer_size(
            &format!("the clump buffer of a streamed field ({slots} tile slots of {capacity} clumps)"),
            bytes,
        )?;
        let clumps = ctx.allocate("the streamed clump buffer", bytes, || {
            ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("sward clumps (streamed)"),
                size: bytes,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        })?;
        let generator = stream::StreamGenerator::new(ctx, slots, &scene.terrain, &scene.maps, &clumps)?;
        if !config.editable || config.stream.is_some() {
            log::info!(
                "field: streamed, {} x {} tiles, {slots} tile slots of {capacity} clumps ({:.1} MB), tiles within {} m of the eye",
                tiles.count.x,
                tiles.count.y,
                bytes as f64 / 1e6,
                sc.radius
            );
        }
        Ok(Self {
            trails: trail_buffer(ctx, &clumps)?,
            clumps,
            clump_count: total as u32,
            tiles,
            tile_bounds: Vec::new(),
            octree: Octree::flat(slots),
            params,
            config: *config,
            stream: Some(Streamed {
                residency,
                generator,
                maps: scene.maps.clone(),
                whole: false,
                no_trails: Vec::new(),
                archive: Default::default(),
                restored: Vec::new(),
            }),
            mesh: None,
        })
    }

    /// A streamed field's residency (`None` for a whole field).
    pub fn stream(&self) -> Option<&stream::TileStream> {
        self.stream.as_ref().map(|s| &s.residency)
    }

    /// Moves a streamed field's resident tiles to `eye` (nothing for a
    /// whole field): fills slots with the tiles near it, written to the
    /// queue for [`Field::record_stream`], and empties the idle ones far
    /// from it (`use_of(slot)` says which are: a [`SlotUse::Busy`] slot
    /// keeps its tile). A tile that leaves with [`SlotUse::Trailed`] takes
    /// its lasting trails along and gets them back when it streams in again
    /// ([`Field::restored_contact`]). Returns the slots changed, whose
    /// octree leaves are new; a pool too small for the tiles near the eye
    /// leaves the farthest of them out and says so in
    /// [`stream::TileStream::shortfall`]. A non-finite eye is an error.
    pub fn stream_to(
        &mut self,
        ctx: &GpuContext,
        eye: glam::Vec3,
        use_of: impl Fn(u32) -> SlotUse,
    ) -> Result<Vec<u32>> {
        let Some(s) = self.stream.as_mut().filter(|s| !s.whole) else {
            return Ok(Vec::new());
        };
        if !eye.is_finite() {
            return Err(Error::invalid("eye", format!("{eye} is not finite")));
        }
        let capacity = s.residency.capacity();
        s.archive.collect(ctx, capacity)?;
        let fills = s.residency.update(
            Vec2::new(eye.x, eye.z),
            |k| use_of(k) == SlotUse::Busy,
            &mut self.octree,
        );
        let leaving: Vec<(u32, u32, f64)> = s
            .residency
            .evicted()
            .iter()
            .filter_map(|&(slot, tile)| match use_of(slot) {
                SlotUse::Trailed(contact) => Some((slot, tile, contact)),
                _ => None,
            })
            .collect();
        // Submitted before the clearing below, which lands at the next submit.
        s.archive.evict(ctx, &self.trails, capacity, &leaving);
        s.generator.write(&ctx.queue, self.params, capacity, &fills);
        // A refilled slot's clumps are another tile's: no trail of the old
        // one may bend them; a tile coming back brings its own.
        let bytes = capacity as usize * std::mem::size_of::<trail::Trail>();
        if s.no_trails.len() != bytes {
            s.no_trails = vec![0; bytes];
        }
        s.restored.clear();
        for f in &fills {
            let at = f.slot as u64 * bytes as u64;
            match f.tile.map(|t| s.archive.take(ctx, capacity, t)).transpose()?.flatten() {
                Some(a) => {
                    ctx.queue
                        .write_buffer(&self.trails, at, bytemuck::cast_slice(&a.expand(capacity)));
                    s.restored.push((f.slot, a.last_contact));
                }
                None => ctx.queue.write_buffer(&self.trails, at, &s.no_trails),
            }
        }
        Ok(fills.iter().map(|f| f.slot).collect())
    }

    /// The last contact (simulation clock, s) of the tile the last
    /// [`Field::stream_to`] put in `slot` with its trails, if it did.
    pub fn restored_contact(&self, slot: u32) -> Option<f64> {
        let s = self.stream.as_ref()?;
        s.restored.iter().find(|r| r.0 == slot).map(|r| r.1)
    }

    /// A streamed field's archive of evicted tiles' trails.
    pub fn trail_archive(&self) -> Option<&trail_archive::TrailArchive> {
        self.stream.as_ref().map(|s| &s.archive)
    }

    /// Drops the archived trails of evicted tiles that have recovered by
    /// `clock` (s), trails recovering over `duration` s.
    pub fn forget_recovered_trails(&mut self, clock: f64, duration: f32) {
        if let Some(s) = &mut self.stream {
            s.archive.forget_recovered(clock, duration);
        }
    }

    /// Records the generation of the tiles [`Field::stream_to`] filled.
    pub fn record_stream(&mut self, encoder: &mut wgpu::CommandEncoder, timer: &mut crate::gpu::GpuTimer) -> u32 {
        self.stream.as_mut().map_or(0, |s| s.generator.record(encoder, timer))
    }

    /// Clumps in the field (a streamed field's resident tiles).
    pub fn resident_clumps(&self) -> u64 {
        self.stream().map_or(self.clump_count as u64, |s| s.resident_clumps())
    }

    /// Tiles in the field (a streamed field's resident tiles).
    pub fn resident_tiles(&self) -> usize {
        self.stream().map_or(self.tiles.len(), |s| s.resident_tiles())
    }

    /// Reads the clumps back (tests, tools).
    pub fn read_clumps(&self, ctx: &GpuContext) -> Result<Vec<Clump>> {
        if self.clump_count == 0 {
            return Ok(Vec::new());
        }
        crate::gpu::readback::read_pod(ctx, &self.clumps, self.clump_count as usize)
    }

    /// The lasting trails, one per clump of [`Field::read_clumps`]. Waits for the GPU.
    pub fn read_trails(&self, ctx: &GpuContext) -> Result<Vec<trail::Trail>> {
        if self.clump_count == 0 {
            return Ok(Vec::new());
        }
        crate::gpu::readback::read_pod(ctx, &self.trails, self.clump_count as usize)
    }

    /// Bytes of GPU memory held by the clump buffer (and the trails beside it).
    pub fn clump_bytes(&self) -> u64 {
        self.clumps.size() + self.trails.size()
    }

    /// Bytes of GPU memory of a streamed field's generator (its copy of the
    /// heightfield and the layout maps, its tile lists); 0 for a whole field.
    pub fn stream_bytes(&self) -> u64 {
        self.stream.as_ref().map_or(0, |s| s.generator.gpu_bytes())
    }
}

/// The generators pack the texture layer in 8 bits.
fn check_texture_count(texture_count: u32) -> Result<()> {
    if texture_count == 0 || texture_count > 255 {
        return Err(Error::invalid("texture count", format!("{texture_count} (1..=255)")));
    }
    Ok(())
}
