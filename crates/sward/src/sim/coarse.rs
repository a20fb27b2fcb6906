//! Paper §5.1: the coarse phase on the CPU. Each frame the colliders'
//! bounding spheres are tested against the octree's node boxes; each leaf is
//! *possibly colliding*, *recovering* (for the recover duration after its
//! last contact) or *non-colliding*. The result are the clump ranges of the
//! two GPU passes; non-colliding leaves cost no GPU work.

use crate::base::camera::{Camera, Frustum};
use crate::field::octree::{Aabb, Octree};
use glam::Vec3;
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
    /// State of each leaf after the last update.
    pub states: Vec<NodeState>,
    /// Scratch of [`overlapped_nodes`]: the collider lists of the nodes.
    lists: Vec<u32>,
}

/// What the coarse phase hands to the GPU passes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CoarseResult {
    /// Clump ranges of possibly colliding leaves (collision + recover pass).
    pub colliding: Vec<Range<u32>>,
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
    /// Tracks the leaves of `octree`.
    pub fn new(octree: &Octree) -> Self {
        let leaves: Vec<u32> = (0..octree.nodes.len() as u32)
            .filter(|&i| octree.nodes[i as usize].is_leaf())
            .collect();
        Self {
            last_contact: vec![f64::NEG_INFINITY; leaves.len()],
            states: vec![NodeState::NonColliding; leaves.len()],
            leaves,
            lists: Vec::new(),
        }
    }

    /// Node indices of the leaves, in the order of [`CoarsePhase::states`].
    pub fn leaves(&self) -> &[u32] {
        &self.leaves
    }

    /// Classifies the leaves at `time` seconds; a leaf stays recovering for
    /// `recover_window` seconds after its last contact. With a `view`,
    /// overlapped leaves it does not simulate count as not overlapped.
    pub fn update(
        &mut self,
        octree: &Octree,
        colliders: &[BoundingSphere],
        time: f64,
        recover_window: f64,
        view: Option<&SimView>,
    ) -> CoarseResult {
        let mut hit = overlapped_nodes(octree, colliders, &mut self.lists);
        let mut out = CoarseResult::default();
        for (k, &leaf) in self.leaves.iter().enumerate() {
            let node = &octree.nodes[leaf as usize];
            if hit[leaf as usize] && view.is_some_and(|v| !v.simulates(&node.bounds)) {
                hit[leaf as usize] = false;
                out.skipped_tiles += node.tiles.len() as u32;
            }
            self.states[k] = if hit[leaf as usize] {
                self.last_contact[k] = time;
                NodeState::PossiblyColliding
            } else if time - self.last_contact[k] <= recover_window {
                NodeState::Recovering
            } else {
                NodeState::NonColliding
            };
            let tiles = node.tiles.len() as u32;
            match self.states[k] {
                NodeState::PossiblyColliding => {
                    out.colliding_tiles += tiles;
                    push_merged(&mut out.colliding, node.clumps.clone());
                }
                NodeState::Recovering => {
                    out.recovering_tiles += tiles;
                    push_merged(&mut out.recovering, node.clumps.clone());
                }
                NodeState::NonColliding => {}
            }
        }
        out
    }
}

/// Which nodes of `octree` some collider's bounding sphere meets (§5.1's
/// hierarchical test): a node is tested only against the colliders that
/// met its parent (a child's box lies in its parent's), so the work grows
/// with the colliders near each visited node, not with every collider at
/// every node. `lists` is scratch space for those per-node lists.
pub fn overlapped_nodes(octree: &Octree, colliders: &[BoundingSphere], lists: &mut Vec<u32>) -> Vec<bool> {
    let mut hit = vec![false; octree.nodes.len()];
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
        hit[i as usize] = true;
        stack.extend(node.children.iter().map(|&c| (c, first..lists.len())));
    }
    hit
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
