//! Streaming open worlds (issue 17): on a terrain larger than the resident
//! field, tiles are generated on the GPU on demand in a disc around the
//! camera, into the recycled slots of a fixed pool.
//!
//! Every slot holds up to [`TileStream::capacity`] clumps (the most
//! candidate cells a tile has), at `slot * capacity` in the clump buffer,
//! so the buffer's size does not depend on the world's. A tile's clumps
//! depend only on the seed and its global cells (§4's generator, unchanged),
//! so a tile generated again is identical, whatever its slot. The CPU counts
//! a tile's clumps itself (the accept test is integer-exact,
//! [`super::generate::accepts`]), so nothing is read back.
//!
//! A tile is resident before a frame is drawn when its rectangle meets the
//! disc of [`StreamConfig::radius`] about the eye (x, z). Tiles of the ring
//! beyond, out to `radius + prefetch`, are generated ahead, a few per
//! frame, so crossing a tile edge rarely makes a whole row at once. A tile
//! leaves the pool once it is outside that outer disc and idle: a tile whose
//! clumps are deformed or recovering (the simulation says which) keeps its
//! slot until it has recovered, even out of range.

use super::generate::{cpu, GenParams, GeneratePass};
use super::octree::Octree;
use super::tiles::{ClumpReach, TileGrid};
use crate::gpu::layout;
use crate::scene::{LayoutMaps, Terrain};
use crate::{Error, GpuContext, Result};
use glam::Vec2;
use std::collections::HashMap;
use wgpu::util::DeviceExt;

/// How a streamed field keeps tiles resident.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StreamConfig {
    /// Metres about the eye (on the ground) within which every tile is
    /// resident when a frame is drawn.
    pub radius: f32,
    /// Metres beyond `radius` of tiles generated ahead.
    pub prefetch: f32,
    /// Most tiles generated ahead per frame (tiles within `radius` are
    /// generated in the frame they are needed, however many).
    pub prefetch_per_frame: u32,
    /// Tile slots in the pool; 0 sizes it from the discs: the tiles of the
    /// outer disc and a half again (for tiles kept while they recover).
    pub slots: u32,
}

impl Default for StreamConfig {
    fn default() -> Self {
        Self {
            radius: 96.0,
            prefetch: 16.0,
            prefetch_per_frame: 48,
            slots: 0,
        }
    }
}

impl StreamConfig {
    /// The most tile slots a pool has (one generation dispatch's workgroups).
    pub const MAX_SLOTS: u32 = 65_535;

    /// Checks the radii and the pool size.
    pub fn validate(&self) -> Result<()> {
        use crate::error::check_range;
        check_range("stream radius", self.radius, 1.0..=100_000.0, "m")?;
        check_range("stream prefetch", self.prefetch, 0.0..=10_000.0, "m")?;
        if self.slots > Self::MAX_SLOTS {
            return Err(Error::invalid(
                "stream slots",
                format!("{} (at most {})", self.slots, Self::MAX_SLOTS),
            ));
        }
        Ok(())
    }

    /// The most tiles of `tile_size` whose rectangles meet a disc of `radius` m.
    pub fn tiles_within(radius: f32, tile_size: Vec2) -> u32 {
        let r = (Vec2::splat(radius) / tile_size).ceil().as_uvec2() + 1;
        let mut n = 0;
        for y in 0..2 * r.y + 1 {
            for x in 0..2 * r.x + 1 {
                // Worst case over the eye's place in its tile: the nearest
                // point of a tile is at most this far.
                let d = (Vec2::new(x as f32, y as f32) - r.as_vec2()).abs() - 1.0;
                n += ((d.max(Vec2::ZERO) * tile_size).length() <= radius) as u32;
            }
        }
        n
    }

    /// The pool size for tiles of `tile_size`.
    pub fn pool_slots(&self, tile_size: Vec2) -> u32 {
        if self.slots > 0 {
            return self.slots;
        }
        let outer = Self::tiles_within(self.radius + self.prefetch, tile_size);
        (outer + outer / 2).min(Self::MAX_SLOTS)
    }
}

/// One refill of a slot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SlotFill {
    /// The slot.
    pub slot: u32,
    /// The tile (z * tiles.x + x) it now holds; `None`: emptied.
    pub tile: Option<u32>,
}

/// Tiles within the radius the pool could not hold in one update.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Shortfall {
    /// Tiles within the radius left out (0: none, the usual case).
    pub missing: u32,
    /// Tiles that were missing before the update.
    pub needed: u32,
    /// Resident tiles kept while their clumps recover.
    pub kept: u32,
}

impl Shortfall {
    /// The error a host may raise or log for it (`None` without one),
    /// asking for a pool large enough, with the numbers.
    pub fn error(&self, slots: u32, radius: f32) -> Option<Error> {
        (self.missing > 0).then(|| Error::StreamPoolTooSmall {
            what: format!(
                "the tiles within {radius} m of the eye and the {} kept while they recover ({} of {} new tiles left out)",
                self.kept, self.missing, self.needed
            ),
            slots,
            needed: slots as u64 + self.missing as u64,
            suggest: (slots as u64 + self.missing as u64) * 5 / 4,
        })
    }
}

/// The residency of a streamed field: which tile is in which slot.
#[derive(Clone, Debug)]
pub struct TileStream {
    config: StreamConfig,
    grid: TileGrid,
    capacity: u32,
    slot_tile: Vec<Option<u32>>,
    slot_count: Vec<u32>,
    resident: HashMap<u32, u32>,
    free: Vec<u32>,
    reach: ClumpReach,
    params: GenParams,
    layout: Vec<[u32; 2]>,
    terrain: Terrain,
    /// Tiles generated since the start.
    pub generated: u64,
    shortfall: Shortfall,
    /// (slot, tile) of each tile the last update took out of its slot.
    evicted: Vec<(u32, u32)>,
}

impl TileStream {
    /// Slots of `capacity` clumps for the tiles of `grid`.
    pub fn new(
        config: StreamConfig,
        grid: TileGrid,
        params: GenParams,
        reach: ClumpReach,
        terrain: &Terrain,
        maps: &LayoutMaps,
    ) -> Result<Self> {
        config.validate()?;
        // Before counting tiles one by one: a disc far larger than any pool.
        let outer = config.radius + config.prefetch;
        let approx = std::f32::consts::PI * (outer / grid.tile_size.min_element() + 1.0).powi(2);
        if approx > 2.0 * StreamConfig::MAX_SLOTS as f32 {
            return Err(Error::invalid(
                "stream radius",
                format!(
                    "{} m (+{} m ahead) with {} m tiles would need about {approx:.0} tile slots; a pool holds at most {} slots: lower the radius or raise the tile size",
                    config.radius,
                    config.prefetch,
                    grid.tile_size.min_element(),
                    StreamConfig::MAX_SLOTS
                ),
            ));
        }
        let slots = config.pool_slots(grid.tile_size);
        let needed = StreamConfig::tiles_within(config.radius, grid.tile_size).min(grid.len() as u32);
        if slots < needed {
            return Err(Error::StreamPoolTooSmall {
                what: format!(
                    "the tiles within {} m of the eye ({}x{} m tiles)",
                    config.radius, grid.tile_size.x, grid.tile_size.y
                ),
                slots,
                needed: needed as u64,
                suggest: needed as u64,
            });
        }
        Ok(Self {
            capacity: cpu::max_tile_cells(&params),
            slot_tile: vec![None; slots as usize],
            slot_count: vec![0; slots as usize],
            resident: HashMap::new(),
            free: (0..slots).rev().collect(),
            config,
            grid,
            reach,
            params,
            layout: maps.packed(),
            terrain: terrain.clone(),
            generated: 0,
            shortfall: Shortfall::default(),
            evicted: Vec::new(),
        })
    }

    /// Clumps a slot holds at most.
    pub fn capacity(&self) -> u32 {
        self.capacity
    }

    /// The terrain its tiles lie on.
    pub fn terrain(&self) -> &Terrain {
        &self.terrain
    }

    /// Slots in the pool.
    pub fn slots(&self) -> u32 {
        self.slot_tile.len() as u32
    }

    /// The configuration.
    pub fn config(&self) -> &StreamConfig {
        &self.config
    }

    /// The tile in `slot`.
    pub fn slot_tile(&self, slot: u32) -> Option<u32> {
        self.slot_tile[slot as usize]
    }

    /// The slot holding `tile`, if resident.
    pub fn slot_of(&self, tile: u32) -> Option<u32> {
        self.resident.get(&tile).copied()
    }

    /// Resident tiles.
    pub fn resident_tiles(&self) -> usize {
        self.resident.len()
    }

    /// Clumps in the resident tiles.
    pub fn resident_clumps(&self) -> u64 {
        self.slot_count.iter().map(|&c| c as u64).sum()
    }

    /// Ground distance from `eye` to tile `t`'s rectangle.
    fn distance(&self, t: u32, eye: Vec2) -> f32 {
        let (lo, hi) = self.grid.rect(t);
        eye.clamp(lo, hi).distance(eye)
    }

    /// Tiles whose rectangle meets the disc of `radius` about `eye`, nearest first.
    pub fn tiles_near(&self, eye: Vec2, radius: f32) -> Vec<u32> {
        let g = &self.grid;
        let lo = ((eye - radius - g.origin) / g.tile_size).floor().max(Vec2::ZERO);
        let hi = ((eye + radius - g.origin) / g.tile_size).floor();
        let max = (g.count - 1).as_vec2();
        if hi.x < 0.0 || hi.y < 0.0 || lo.x > max.x || lo.y > max.y {
            return Vec::new();
        }
        let (lo, hi) = (lo.as_uvec2(), hi.min(max).as_uvec2());
        let mut out: Vec<(f32, u32)> = Vec::new();
        for y in lo.y..=hi.y {
            for x in lo.x..=hi.x {
                let t = y * g.count.x + x;
                let d = self.distance(t, eye);
                if d <= radius {
                    out.push((d, t));
                }
            }
        }
        out.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        out.into_iter().map(|(_, t)| t).collect()
    }

    /// Moves the resident set to `eye`: empties the idle slots outside the
    /// outer disc, then fills slots with the missing tiles within `radius`
    /// (all of them, nearest first) and of the ring beyond (nearest first,
    /// at most `prefetch_per_frame`). When the free slots are too few for
    /// the tiles within `radius`, idle tiles of the ring beyond give theirs
    /// up, farthest first. `busy(slot)`: the slot's clumps are deformed or
    /// recovering, so it keeps its tile. Writes each changed leaf of
    /// `octree` and returns the slots changed. When even then the pool is
    /// short (too many tiles kept while they recover), the nearest tiles
    /// are filled and [`TileStream::shortfall`] says what is missing.
    pub fn update(&mut self, eye: Vec2, busy: impl Fn(u32) -> bool, octree: &mut Octree) -> Vec<SlotFill> {
        let outer = self.config.radius + self.config.prefetch;
        let needed: Vec<u32> = self
            .tiles_near(eye, self.config.radius)
            .into_iter()
            .filter(|t| !self.resident.contains_key(t))
            .collect();
        // Idle tiles, farthest first: those beyond the outer disc all leave,
        // those of the ring beyond `radius` only when slots are short.
        let mut idle: Vec<(f32, u32)> = (0..self.slots())
            .filter_map(|s| {
                let d = self.distance(self.slot_tile[s as usize]?, eye);
                (d > self.config.radius && !busy(s)).then_some((d, s))
            })
            .collect();
        idle.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        let short = needed.len().saturating_sub(self.free.len());
        let leaving = idle
            .iter()
            .enumerate()
            .take_while(|(i, (d, _))| *d > outer || *i < short)
            .map(|(_, &(_, s))| s);
        let mut changed: Vec<SlotFill> = Vec::new();
        self.evicted.clear();
        for s in leaving.collect::<Vec<_>>() {
            let t = self.slot_tile[s as usize].take().expect("an idle slot holds a tile");
            self.evicted.push((s, t));
            self.resident.remove(&t);
            self.slot_count[s as usize] = 0;
            self.free.push(s);
            octree.set_leaf(
                s,
                None,
                super::octree::Aabb::EMPTY,
                s * self.capacity..s * self.capacity,
            );
            changed.push(SlotFill { slot: s, tile: None });
        }
        self.shortfall = Shortfall {
            missing: needed.len().saturating_sub(self.free.len()) as u32,
            kept: (0..self.slots())
                .filter(|&s| self.slot_tile[s as usize].is_some() && busy(s))
                .count() as u32,
            needed: needed.len() as u32,
        };
        let wanted: std::collections::HashSet<u32> = needed.iter().copied().collect();
        let ahead: Vec<u32> = self
            .tiles_near(eye, outer)
            .into_iter()
            .filter(|t| !self.resident.contains_key(t) && !wanted.contains(t))
            .take(self.config.prefetch_per_frame as usize)
            .collect();
        let mut index: HashMap<u32, usize> = changed.iter().enumerate().map(|(i, c)| (c.slot, i)).collect();
        for t in needed.into_iter().chain(ahead) {
            let Some(s) = self.free.pop() else { break };
            self.fill(s, t, octree);
            // A slot emptied and refilled in one update is one change.
            match index.get(&s) {
                Some(&i) => changed[i].tile = Some(t),
                None => {
                    index.insert(s, changed.len());
                    changed.push(SlotFill { slot: s, tile: Some(t) });
                }
            }
        }
        if !changed.is_empty() {
            octree.fit_root();
        }
        changed
    }

    /// Replaces the packed layout texels of `rect` (row by row, `words`
    /// holding the rect's texels) after an edit.
    pub fn set_layout(&mut self, rect: &crate::scene::edits::TexelRect, words: &[[u32; 2]]) {
        let w = self.params.layout_res[0] as usize;
        let row = (rect.max.x - rect.min.x) as usize;
        for (j, chunk) in (rect.min.y..rect.max.y).zip(words.chunks_exact(row)) {
            let at = j as usize * w + rect.min.x as usize;
            self.layout[at..at + row].copy_from_slice(chunk);
        }
    }

    /// Generates the resident tiles among `tiles` again in their slots (an
    /// edit changed what they read): each leaf of `octree` gets its new
    /// count. Returns the fills; tiles not resident are left to stream in.
    pub fn refill(&mut self, tiles: impl Iterator<Item = u32>, octree: &mut Octree) -> Vec<SlotFill> {
        let mut fills = Vec::new();
        for t in tiles {
            if let Some(&s) = self.resident.get(&t) {
                self.fill(s, t, octree);
                fills.push(SlotFill { slot: s, tile: Some(t) });
            }
        }
        if !fills.is_empty() {
            octree.fit_root();
        }
        fills
    }

    /// (slot, tile) of each tile the last [`TileStream::update`] took out
    /// of its slot (the slot may hold another tile now).
    pub fn evicted(&self) -> &[(u32, u32)] {
        &self.evicted
    }

    /// What the last [`TileStream::update`] could not make resident.
    pub fn shortfall(&self) -> Shortfall {
        self.shortfall
    }

    fn fill(&mut self, s: u32, t: u32, octree: &mut Octree) {
        let count = cpu::tile_clump_count(&self.params, &self.layout, t);
        let bounds = self.grid.bounds(&self.terrain, t, self.reach);
        let first = s * self.capacity;
        self.slot_tile[s as usize] = Some(t);
        self.slot_count[s as usize] = count;
        self.resident.insert(t, s);
        self.generated += 1;
        octree.set_leaf(s, Some(t), bounds, first..first + count);
    }
}

/// The GPU half: the generation kernel run on the refilled slots, recorded
/// into the frame's encoder (nothing waits).
pub struct StreamGenerator {
    pass: GeneratePass,
    params: wgpu::Buffer,
    layout: wgpu::Buffer,
    order: wgpu::Buffer,
    offsets: wgpu::Buffer,
    group: wgpu::BindGroup,
    /// Bytes of its own buffers (heightfield, layout maps, tile lists).
    bytes: u64,
    /// Fills since the last record, and the tiles among them.
    queued: Vec<SlotFill>,
    /// Where each queued slot is in `queued`.
    queued_at: HashMap<u32, usize>,
    pending: u32,
}

impl StreamGenerator {
    /// Buffers for up to `slots` tiles per frame, writing into `clumps`.
    pub fn new(
        ctx: &GpuContext,
        slots: u32,
        terrain: &Terrain,
        maps: &LayoutMaps,
        clumps: &wgpu::Buffer,
    ) -> Result<Self> {
        let pass = GeneratePass::new(ctx)?;
        ctx.checked("creating the tile streaming buffers", || {
            let device = &ctx.device;
            let init = |label: &str, bytes: &[u8], usage| {
                device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some(label),
                    contents: bytes,
                    usage: usage | wgpu::BufferUsages::COPY_DST,
                })
            };
            let storage = wgpu::BufferUsages::STORAGE;
            let heights = init(
                "sward stream heightfield",
                bytemuck::cast_slice(&terrain.heights),
                storage,
            );
            let layout_buf = init(
                "sward stream layout maps",
                bytemuck::cast_slice(&maps.packed()),
                storage,
            );
            let zeros = vec![0u32; slots.max(1) as usize];
            let order = init("sward stream tile order", bytemuck::cast_slice(&zeros), storage);
            let offsets = init("sward stream tile offsets", bytemuck::cast_slice(&zeros), storage);
            let counts = init("sward stream tile counts", bytemuck::cast_slice(&zeros), storage);
            let params = init(
                "sward stream generate params",
                bytemuck::bytes_of(&GenParams::default()),
                wgpu::BufferUsages::UNIFORM,
            );
            let mut resources = vec![params.as_entire_binding()];
            resources.extend(layout::buffers(&[
                &heights,
                &layout_buf,
                &order,
                &offsets,
                &counts,
                clumps,
            ]));
            let group = pass.layout().group(device, &resources);
            let bytes = [&heights, &layout_buf, &order, &offsets, &counts, &params]
                .iter()
                .map(|b| b.size())
                .sum();
            Self {
                bytes,
                pass,
                params,
                layout: layout_buf,
                order,
                offsets,
                group,
                queued: Vec::new(),
                queued_at: HashMap::new(),
                pending: 0,
            }
        })
    }

    /// Writes the packed layout texels of `rect` (its rows, `words` holding
    /// the rect's texels) to the generator's copy of the maps.
    pub fn write_layout(
        &self,
        queue: &wgpu::Queue,
        layout_width: u32,
        rect: &crate::scene::edits::TexelRect,
        words: &[[u32; 2]],
    ) {
        let row = (rect.max.x - rect.min.x) as usize;
        for (j, chunk) in (rect.min.y..rect.max.y).zip(words.chunks_exact(row)) {
            let at = (j as u64 * layout_width as u64 + rect.min.x as u64) * 8;
            queue.write_buffer(&self.layout, at, bytemuck::cast_slice(chunk));
        }
    }

    /// Bytes of GPU memory of its own buffers (the heightfield and layout
    /// maps it samples, its tile lists), besides the clump buffer.
    pub fn gpu_bytes(&self) -> u64 {
        self.bytes
    }

    /// Queues the filled slots of `fills` and writes every queued tile
    /// for [`StreamGenerator::record`] (an update with no record between
    /// keeps the earlier fills; a slot refilled keeps its last tile).
    /// `params` are the field's.
    pub fn write(&mut self, queue: &wgpu::Queue, params: GenParams, capacity: u32, fills: &[SlotFill]) {
        if fills.is_empty() {
            return;
        }
        for f in fills {
            match self.queued_at.get(&f.slot) {
                Some(&i) => self.queued[i] = *f,
                None => {
                    self.queued_at.insert(f.slot, self.queued.len());
                    self.queued.push(*f);
                }
            }
        }
        let (tiles, offsets): (Vec<u32>, Vec<u32>) = self
            .queued
            .iter()
            .filter_map(|f| f.tile.map(|t| (t, f.slot * capacity)))
            .unzip();
        self.pending = tiles.len() as u32;
        if tiles.is_empty() {
            return;
        }
        let p = GenParams {
            mode: 1,
            slot_base: 0,
            ..params
        };
        queue.write_buffer(&self.params, 0, bytemuck::bytes_of(&p));
        queue.write_buffer(&self.order, 0, bytemuck::cast_slice(&tiles));
        queue.write_buffer(&self.offsets, 0, bytemuck::cast_slice(&offsets));
    }

    /// Records the generation of the written tiles (one workgroup each);
    /// returns how many.
    pub fn record(&mut self, encoder: &mut wgpu::CommandEncoder, timer: &mut crate::gpu::GpuTimer) -> u32 {
        let n = self.pending;
        self.queued.clear();
        self.queued_at.clear();
        self.pending = 0;
        if n == 0 {
            return 0;
        }
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("sward stream generate"),
            timestamp_writes: timer.compute_pass("stream"),
        });
        pass.set_pipeline(self.pass.pipeline());
        pass.set_bind_group(0, &self.group, &[]);
        pass.dispatch_workgroups(n, 1, 1);
        n
    }
}
