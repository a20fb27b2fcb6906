//! Paper §5.1: the coarse phase on the CPU. Each frame the colliders'
//! bounding spheres are tested against the octree's leaf boxes; each leaf is
//! *possibly colliding*, *recovering* (for the recover duration after its
//! last contact) or *non-colliding*. The result are the clump ranges of the
//! two GPU passes, with each colliding range's colliders; non-colliding
//! leaves cost no GPU work.
//!
//! The paper descends the octree from the root. With thousands of
//! colliders (a crowd) the descent's box tests near the root dominate, so
//! the leaves are also filed in a uniform grid over their ground
//! footprints: a sphere tests only the leaves of the cells under it. Both
//! find exactly the leaves whose boxes a sphere meets (a leaf's box lies in
//! every ancestor's), which a test checks; [`overlapped_nodes`] is the
//! descent, for every node.

use crate::base::camera::{Camera, Frustum};
use crate::field::octree::{Aabb, Octree};
use glam::{UVec2, Vec2, Vec3};
use std::ops::Range;

/// State of an octree leaf (Figure 8: red = colliding, green = recovering).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NodeState {
    /// A collider's bounds overlap the leaf this frame.
    PossiblyColliding,
    /// No overlap now, but one within the recover duration.
    Recovering,
    /// Nothing to do.
    NonColliding,
}

/// A collider's bounds for the coarse phase: a world-space sphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundingSphere {
    /// Centre.
    pub center: Vec3,
    /// Radius.
    pub radius: f32,
}

/// Simulation culling: a leaf a collider overlaps is simulated
/// only when it is within `keep_radius` of the eye or meets the view frustum
/// grown by `margin` metres, so nothing in view or about to come into view
/// skips a step, while far grass behind the camera costs nothing. Recovery
/// is never culled: trampled grass keeps recovering out of view.
#[derive(Clone, Copy, Debug)]
pub struct SimView {
    /// The loose frustum (the view frustum grown by the margin).
    pub frustum: Frustum,
    /// Eye position.
    pub eye: Vec3,
    /// Leaves this close to the eye are always simulated, in metres.
    pub keep_radius: f32,
}

impl SimView {
    /// Margin (m) of the simulated frustum beyond the visible one.
    pub const DEFAULT_MARGIN: f32 = 8.0;
    /// Radius (m) around the eye that is always simulated.
    pub const DEFAULT_KEEP_RADIUS: f32 = 16.0;

    /// The view of `camera` at `aspect` with the default margins.
    pub fn new(camera: &Camera, aspect: f32) -> Self {
        Self::from_view_proj(camera.view_proj(aspect), camera.eye)
    }

    /// The view of a host's camera (clip from world, any depth convention)
    /// at `eye`, with the default margins.
    pub fn from_view_proj(view_proj: glam::Mat4, eye: Vec3) -> Self {
        Self {
            frustum: Frustum::from_view_proj(view_proj).expanded(Self::DEFAULT_MARGIN),
            eye,
            keep_radius: Self::DEFAULT_KEEP_RADIUS,
        }
    }

    /// Whether a leaf of these bounds is simulated.
    pub fn simulates(&self, b: &Aabb) -> bool {
        let near = self.eye.clamp(b.min, b.max).distance(self.eye) <= self.keep_radius;
        near || self.frustum.intersects(b)
    }
}

fn sphere_meets_box(s: &BoundingSphere, b: &Aabb) -> bool {
    s.center.clamp(b.min, b.max).distance_squared(s.center) <= s.radius * s.radius
}

/// Per-leaf contact times and the ranges of one frame.
#[derive(Clone, Debug)]
pub struct CoarsePhase {
    /// Node index of each leaf.
    leaves: Vec<u32>,
    /// Time of the last contact of each leaf (−∞ = never).
    last_contact: Vec<f64>,
    /// Time of the previous update (−∞ before the first).
    last_time: f64,
    /// State of each leaf after the last update.
    pub states: Vec<NodeState>,
    /// Each leaf's box, clumps and tile count (copied from the octree: the
    /// update reads these, not the octree's large nodes).
    info: Vec<LeafInfo>,
    /// The leaves filed by ground footprint.
    grid: LeafGrid,
    /// The colliders meeting each leaf this update, ascending: leaf k's
    /// are `ids[starts[k]..starts[k + 1]]` (a counting sort of `pairs`).
    ids: Vec<u32>,
    starts: Vec<u32>,
    /// Scratch: (leaf, collider) pairs in collider order.
    pairs: Vec<(u32, u32)>,
    /// Scratch: each leaf's next free place in `ids`.
    next: Vec<u32>,
}

/// What the update needs of one leaf.
#[derive(Clone, Debug)]
struct LeafInfo {
    bounds: Aabb,
    clumps: Range<u32>,
    tiles: u32,
}

/// A uniform grid over the leaves' ground footprints (x, z), each leaf
/// filed once, in the cell of its footprint's lower corner: cell `c`'s
/// leaves (indices into `CoarsePhase::leaves`) are `items[starts[c]..starts[c + 1]]`.
/// No footprint is wider than `reach`, so a rectangle's leaves lie in the
/// cells under it grown by `reach` toward the lower corner.
#[derive(Clone, Debug)]
struct LeafGrid {
    origin: Vec2,
    cell: f32,
    dims: UVec2,
    reach: Vec2,
    starts: Vec<u32>,
    items: Vec<u32>,
}

impl LeafGrid {
    /// Cells about a leaf's footprint in size, at most 2048 a side. Empty
    /// boxes (a streamed field's vacant slots) are not filed.
    fn new(all: &[Aabb]) -> Self {
        let xz = |v: Vec3| Vec2::new(v.x, v.z);
        let filed = |b: &Aabb| b.min.is_finite() && b.max.is_finite() && b.min.cmple(b.max).all();
        let boxes: Vec<(u32, &Aabb)> = (0..all.len() as u32).zip(all).filter(|(_, b)| filed(b)).collect();
        let (lo, hi) = boxes
            .iter()
            .map(|(_, b)| *b)
            .fold((Vec2::splat(f32::MAX), Vec2::splat(f32::MIN)), |(lo, hi), b| {
                (lo.min(xz(b.min)), hi.max(xz(b.max)))
            });
        if boxes.is_empty() || !(lo.is_finite() && hi.is_finite()) {
            return Self {
                origin: Vec2::ZERO,
                cell: 1.0,
                dims: UVec2::ZERO,
                reach: Vec2::ZERO,
                starts: vec![0],
                items: Vec::new(),
            };
        }
        let mean = boxes
            .iter()
            .map(|(_, b)| (xz(b.max) - xz(b.min)).max_element())
            .sum::<f32>()
            / boxes.len() as f32;
        let span = (hi - lo).max(Vec2::splat(1e-3));
        let cell = mean.max(span.max_element() / 2048.0).max(1e-3);
        let dims = (span / cell).ceil().as_uvec2().clamp(UVec2::ONE, UVec2::splat(2048));
        let reach = boxes.iter().fold(Vec2::ZERO, |m, (_, b)| m.max(xz(b.max) - xz(b.min)));
        let mut grid = Self {
            origin: lo,
            cell,
            dims,
            reach,
            starts: vec![0; (dims.x * dims.y) as usize + 1],
            items: Vec::new(),
        };
        // Counting sort of (cell, leaf) pairs into the cells' runs.
        let mut pairs = Vec::new();
        for &(k, b) in &boxes {
            grid.for_cells(xz(b.min), xz(b.min), |c| pairs.push((c, k)));
        }
        for &(c, _) in &pairs {
            grid.starts[c as usize + 1] += 1;
        }
        for c in 1..grid.starts.len() {
            grid.starts[c] += grid.starts[c - 1];
        }
        let mut fill = grid.starts.clone();
        grid.items = vec![0; pairs.len()];
        for (c, k) in pairs {
            grid.items[fill[c as usize] as usize] = k;
            fill[c as usize] += 1;
        }
        grid
    }

    /// Calls `f` with every cell the rectangle `lo..hi` (x, z) covers.
    fn for_cells(&self, lo: Vec2, hi: Vec2, mut f: impl FnMut(u32)) {
        if self.dims == UVec2::ZERO {
            return;
        }
        let max = (self.dims - 1).as_vec2();
        let a = ((lo - self.origin) / self.cell)
            .floor()
            .clamp(Vec2::ZERO, max)
            .as_uvec2();
        let b = ((hi - self.origin) / self.cell)
            .floor()
            .clamp(Vec2::ZERO, max)
            .as_uvec2();
        for y in a.y..=b.y {
            for x in a.x..=b.x {
                f(y * self.dims.x + x);
            }
        }
    }

    /// The leaves filed in cell `c`.
    fn leaves(&self, c: u32) -> &[u32] {
        &self.items[self.starts[c as usize] as usize..self.starts[c as usize + 1] as usize]
    }
}

/// What the coarse phase hands to the GPU passes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CoarseResult {
    /// Clump ranges of possibly colliding leaves (collision + recover pass).
    pub colliding: Vec<Range<u32>>,
    /// The colliders each colliding range is tested against, in the order of
    /// `colliding`: range k's are `collider_ids[colliding_lists[k]]`, in
    /// ascending order (indices into the update's collider slice).
    pub colliding_lists: Vec<Range<u32>>,
    /// The lists' collider indices.
    pub collider_ids: Vec<u32>,
    /// Clump ranges of recovering leaves (recover pass).
    pub recovering: Vec<Range<u32>>,
    /// Tiles possibly colliding.
    pub colliding_tiles: u32,
    /// Tiles recovering.
    pub recovering_tiles: u32,
    /// Tiles a collider overlaps that were not simulated (out of the view).
    pub skipped_tiles: u32,
}

impl CoarsePhase {
    /// Tracks the leaves of `octree` (its clump ranges assigned).
    pub fn new(octree: &Octree) -> Self {
        let leaves: Vec<u32> = (0..octree.nodes.len() as u32)
            .filter(|&i| octree.nodes[i as usize].is_leaf())
            .collect();
        let info: Vec<LeafInfo> = leaves
            .iter()
            .map(|&i| {
                let n = &octree.nodes[i as usize];
                LeafInfo {
                    bounds: n.bounds,
                    clumps: n.clumps.clone(),
                    tiles: n.tiles.len() as u32,
                }
            })
            .collect();
        let boxes: Vec<Aabb> = info.iter().map(|l| l.bounds).collect();
        Self {
            info,
            last_contact: vec![f64::NEG_INFINITY; leaves.len()],
            last_time: f64::NEG_INFINITY,
            states: vec![NodeState::NonColliding; leaves.len()],
            grid: LeafGrid::new(&boxes),
            ids: Vec::new(),
            starts: vec![0; leaves.len() + 1],
            pairs: Vec::new(),
            next: Vec::new(),
            leaves,
        }
    }

    /// Takes the new bounds and clump ranges of leaves `changed` (a
    /// streamed field's refilled tile slots) from `octree`, forgets their
    /// contacts and files the leaves in the grid again.
    pub fn refresh(&mut self, octree: &Octree, changed: &[u32]) {
        for &k in changed {
            let n = &octree.nodes[self.leaves[k as usize] as usize];
            self.info[k as usize] = LeafInfo {
                bounds: n.bounds,
                clumps: n.clumps.clone(),
                tiles: n.tiles.len() as u32,
            };
            self.last_contact[k as usize] = f64::NEG_INFINITY;
            self.states[k as usize] = NodeState::NonColliding;
        }
        if !changed.is_empty() {
            let boxes: Vec<Aabb> = self.info.iter().map(|l| l.bounds).collect();
            self.grid = LeafGrid::new(&boxes);
        }
    }

    /// Lists for every leaf the colliders whose spheres meet its box, in
    /// ascending order (pairs come in collider order and the counting sort
    /// is stable): flat arrays, no per-leaf allocation.
    fn fill_lists(&mut self, colliders: &[BoundingSphere]) {
        self.pairs.clear();
        let (grid, info, pairs) = (&self.grid, &self.info, &mut self.pairs);
        for (j, s) in colliders.iter().enumerate() {
            let r = Vec2::splat(s.radius.max(0.0));
            let c = Vec2::new(s.center.x, s.center.z);
            grid.for_cells(c - r - grid.reach, c + r, |cell| {
                for &k in grid.leaves(cell) {
                    if sphere_meets_box(s, &info[k as usize].bounds) {
                        pairs.push((k, j as u32));
                    }
                }
            });
        }
        self.starts.iter_mut().for_each(|s| *s = 0);
        for &(k, _) in &self.pairs {
            self.starts[k as usize + 1] += 1;
        }
        for k in 1..self.starts.len() {
            self.starts[k] += self.starts[k - 1];
        }
        self.ids.resize(self.pairs.len(), 0);
        self.next.clear();
        self.next.extend_from_slice(&self.starts);
        for &(k, j) in &self.pairs {
            self.ids[self.next[k as usize] as usize] = j;
            self.next[k as usize] += 1;
        }
    }

    /// The colliders (indices into the last update's slice, ascending)
    /// meeting leaf `k` (in the order of [`CoarsePhase::leaves`]).
    pub fn leaf_colliders(&self, k: usize) -> &[u32] {
        &self.ids[self.starts[k] as usize..self.starts[k + 1] as usize]
    }

    /// Sets leaf `k`'s last contact to `time` (a tile that brought its
    /// lasting trails back into a refilled slot).
    pub fn set_last_contact(&mut self, k: u32, time: f64) {
        if let Some(c) = self.last_contact.get_mut(k as usize) {
            *c = time;
        }
    }

    /// Seconds of the clock from leaf `k`'s last contact to the last update
    /// (infinite for a leaf never touched).
    pub fn since_contact(&self, k: u32) -> f64 {
        self.last_contact
            .get(k as usize)
            .map_or(f64::INFINITY, |&c| self.last_time - c)
    }

    /// Node indices of the leaves, in the order of [`CoarsePhase::states`].
    pub fn leaves(&self) -> &[u32] {
        &self.leaves
    }

    /// Classifies the leaves (of the octree given to [`CoarsePhase::new`])
    /// at `time` seconds; a leaf stays recovering for `recover_window`
    /// seconds after its last contact. With a `view`, overlapped leaves it
    /// does not simulate count as not overlapped.
    pub fn update(
        &mut self,
        colliders: &[BoundingSphere],
        time: f64,
        recover_window: f64,
        view: Option<&SimView>,
    ) -> CoarseResult {
        let mut out = CoarseResult::default();
        self.update_into(colliders, time, recover_window, view, &mut out);
        out
    }

    /// [`CoarsePhase::update`] into `out` (cleared first), reusing its
    /// allocations: the frame path allocates nothing once they have grown.
    pub fn update_into(
        &mut self,
        colliders: &[BoundingSphere],
        time: f64,
        recover_window: f64,
        view: Option<&SimView>,
        out: &mut CoarseResult,
    ) {
        self.fill_lists(colliders);
        out.clear();
        for (k, node) in self.info.iter().enumerate() {
            let mut hit = self.starts[k + 1] > self.starts[k];
            if hit && view.is_some_and(|v| !v.simulates(&node.bounds)) {
                hit = false;
                out.skipped_tiles += node.tiles;
            }
            // Recovering for every step that *starts* within the window
            // after the last contact, so the last recover step always
            // takes the clumps past the recover time, however long the
            // steps (a leaf left at the window's end with clumps still
            // deformed would keep them, and their pool slots, for good).
            self.states[k] = if hit {
                self.last_contact[k] = time;
                NodeState::PossiblyColliding
            } else if self.last_time.max(self.last_contact[k]) - self.last_contact[k] <= recover_window {
                NodeState::Recovering
            } else {
                NodeState::NonColliding
            };
            let tiles = node.tiles;
            match self.states[k] {
                NodeState::PossiblyColliding => {
                    out.colliding_tiles += tiles;
                    let list = &self.ids[self.starts[k] as usize..self.starts[k + 1] as usize];
                    out.push_colliding(node.clumps.clone(), list);
                }
                NodeState::Recovering => {
                    out.recovering_tiles += tiles;
                    push_merged(&mut out.recovering, node.clumps.clone());
                }
                NodeState::NonColliding => {}
            }
        }
        self.last_time = time;
    }
}

impl CoarseResult {
    /// Empties the result, keeping its allocations.
    pub fn clear(&mut self) {
        self.colliding.clear();
        self.colliding_lists.clear();
        self.collider_ids.clear();
        self.recovering.clear();
        self.colliding_tiles = 0;
        self.recovering_tiles = 0;
        self.skipped_tiles = 0;
    }

    /// Appends a colliding clump range and its colliders, merged with the
    /// last range when adjacent and tested against the same colliders.
    pub fn push_colliding(&mut self, r: Range<u32>, colliders: &[u32]) {
        if r.is_empty() {
            return;
        }
        if let (Some(last), Some(list)) = (self.colliding.last_mut(), self.colliding_lists.last()) {
            let same = &self.collider_ids[list.start as usize..list.end as usize] == colliders;
            if last.end == r.start && same {
                last.end = r.end;
                return;
            }
        }
        let start = self.collider_ids.len() as u32;
        self.collider_ids.extend_from_slice(colliders);
        self.colliding.push(r);
        self.colliding_lists.push(start..self.collider_ids.len() as u32);
    }

    /// The colliders of colliding range `k`.
    pub fn colliders_of(&self, k: usize) -> &[u32] {
        let l = &self.colliding_lists[k];
        &self.collider_ids[l.start as usize..l.end as usize]
    }
}

/// The nodes some collider's bounding sphere meets, with each met leaf's
/// colliders.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overlaps {
    /// Per node: whether a sphere meets its box.
    pub hit: Vec<bool>,
    /// Per node: for a met leaf, the range of `ids` holding the colliders
    /// that meet it, ascending; empty otherwise.
    pub lists: Vec<Range<u32>>,
    /// Collider indices of the leaves' lists.
    pub ids: Vec<u32>,
}

/// Which nodes of `octree` some collider's bounding sphere meets (§5.1's
/// hierarchical test), and which colliders meet each leaf: a node is tested
/// only against the colliders that met its parent (a child's box lies in
/// its parent's), so the work grows with the colliders near each visited
/// node, not with every collider at every node. `lists` is scratch space
/// for those per-node lists.
pub fn overlapped_nodes(octree: &Octree, colliders: &[BoundingSphere], lists: &mut Vec<u32>) -> Overlaps {
    let mut out = Overlaps {
        hit: vec![false; octree.nodes.len()],
        lists: vec![0..0; octree.nodes.len()],
        ids: Vec::new(),
    };
    lists.clear();
    lists.extend(0..colliders.len() as u32);
    // (node, its parent's colliders as a range of `lists`)
    let mut stack = vec![(0u32, 0..lists.len())];
    while let Some((i, parents)) = stack.pop() {
        // What lies beyond the parent's list belongs to finished subtrees.
        lists.truncate(parents.end);
        let node = &octree.nodes[i as usize];
        let first = lists.len();
        for k in parents {
            let c = lists[k];
            if sphere_meets_box(&colliders[c as usize], &node.bounds) {
                lists.push(c);
            }
        }
        if lists.len() == first {
            continue;
        }
        out.hit[i as usize] = true;
        if node.is_leaf() {
            let start = out.ids.len() as u32;
            out.ids.extend_from_slice(&lists[first..]);
            out.lists[i as usize] = start..out.ids.len() as u32;
        }
        stack.extend(node.children.iter().map(|&c| (c, first..lists.len())));
    }
    out
}

/// Appends `r`, merging with the last range when adjacent (leaves come in
/// buffer order, so this yields few, long ranges).
pub fn push_merged(ranges: &mut Vec<Range<u32>>, r: Range<u32>) {
    if r.is_empty() {
        return;
    }
    match ranges.last_mut() {
        Some(last) if last.end == r.start => last.end = r.end,
        _ => ranges.push(r),
    }
}
