//! Paper §4/§5.1: an octree over the tiles' bounding boxes. Tiles are stored
//! in the clump buffer in the octree's leaf order, so every node, not only
//! every leaf, owns one contiguous index range of clumps.

use crate::base::camera::Frustum;
pub use crate::base::geom::Aabb;
use std::ops::Range;

/// One node of the octree.
#[derive(Clone, Debug)]
pub struct OctreeNode {
    /// Union of the bounds of the tiles below.
    pub bounds: Aabb,
    /// Child node indices (empty for a leaf).
    pub children: Vec<u32>,
    /// Tile slots (positions in the octree's tile order) below this node.
    pub tiles: Range<u32>,
    /// Clump indices below this node, a range into the clump buffer.
    pub clumps: Range<u32>,
}

impl OctreeNode {
    /// Whether the node has no children.
    pub fn is_leaf(&self) -> bool {
        self.children.is_empty()
    }
}

/// The tile octree; node 0 is the root.
#[derive(Clone, Debug)]
pub struct Octree {
    /// All nodes, parents before children.
    pub nodes: Vec<OctreeNode>,
    /// Tile index of each slot: the order of tiles in the clump buffer.
    pub tile_order: Vec<u32>,
}

const MAX_DEPTH: u32 = 16;

impl Octree {
    /// Builds the octree over tile bounds; a leaf holds at most
    /// `tiles_per_leaf` tiles. Clump ranges stay empty until
    /// [`Octree::assign_clumps`].
    pub fn build(tile_bounds: &[Aabb], tiles_per_leaf: usize) -> Self {
        let mut tree = Octree {
            nodes: Vec::new(),
            tile_order: Vec::with_capacity(tile_bounds.len()),
        };
        let all: Vec<u32> = (0..tile_bounds.len() as u32).collect();
        tree.build_node(tile_bounds, all, tiles_per_leaf.max(1), 0);
        tree
    }

    fn build_node(&mut self, bounds: &[Aabb], tiles: Vec<u32>, per_leaf: usize, depth: u32) -> u32 {
        let index = self.nodes.len() as u32;
        let node_bounds = tiles.iter().fold(Aabb::EMPTY, |b, &t| b.union(&bounds[t as usize]));
        let first = self.tile_order.len() as u32;
        self.nodes.push(OctreeNode {
            bounds: node_bounds,
            children: Vec::new(),
            tiles: first..first,
            clumps: 0..0,
        });
        if tiles.len() <= per_leaf || depth >= MAX_DEPTH {
            self.tile_order.extend_from_slice(&tiles);
        } else {
            // Split at the centre of a cube around the node, by tile centroid.
            let c = node_bounds.center();
            let mut octants: [Vec<u32>; 8] = Default::default();
            for &t in &tiles {
                let p = bounds[t as usize].center();
                let o = (p.x > c.x) as usize | ((p.y > c.y) as usize) << 1 | ((p.z > c.z) as usize) << 2;
                octants[o].push(t);
            }
            if octants.iter().filter(|o| !o.is_empty()).count() == 1 {
                // Degenerate (all centroids on one side): split the list in half.
                let mut rest = std::mem::take(octants.iter_mut().find(|o| !o.is_empty()).unwrap());
                let second = rest.split_off(rest.len() / 2);
                octants[0] = rest;
                octants[1] = second;
            }
            for o in octants.into_iter().filter(|o| !o.is_empty()) {
                let child = self.build_node(bounds, o, per_leaf, depth + 1);
                self.nodes[index as usize].children.push(child);
            }
        }
        self.nodes[index as usize].tiles = first..self.tile_order.len() as u32;
        index
    }

    /// The octree of a streamed field ([`crate::field::stream`]): a root
    /// over `slots` leaves, leaf `k` (node `k + 1`) being tile slot `k`,
    /// all empty until [`Octree::set_leaf`] fills them. The root's clump
    /// range stays empty: slots are not contiguous, so the root is never
    /// taken whole.
    pub fn flat(slots: u32) -> Self {
        let leaf = |k: u32| OctreeNode {
            bounds: Aabb::EMPTY,
            children: Vec::new(),
            tiles: k..k,
            clumps: 0..0,
        };
        let mut nodes = vec![OctreeNode {
            bounds: Aabb::EMPTY,
            children: (1..=slots).collect(),
            tiles: 0..slots,
            clumps: 0..0,
        }];
        nodes.extend((0..slots).map(leaf));
        Self {
            nodes,
            tile_order: vec![u32::MAX; slots as usize],
        }
    }

    /// Puts tile `tile` (`None`: none) in leaf `slot` of a [`Octree::flat`]
    /// tree with its bounds and clump range; [`Octree::fit_root`] after the
    /// last one.
    pub fn set_leaf(&mut self, slot: u32, tile: Option<u32>, bounds: Aabb, clumps: Range<u32>) {
        let n = &mut self.nodes[slot as usize + 1];
        n.tiles = slot..slot + tile.is_some() as u32;
        n.bounds = if tile.is_some() { bounds } else { Aabb::EMPTY };
        n.clumps = clumps;
        self.tile_order[slot as usize] = tile.unwrap_or(u32::MAX);
    }

    /// Sets a [`Octree::flat`] tree's root bounds to its filled leaves'.
    pub fn fit_root(&mut self) {
        let root = self.nodes[1..]
            .iter()
            .filter(|n| !n.tiles.is_empty())
            .fold(Aabb::EMPTY, |b, n| b.union(&n.bounds));
        self.nodes[0].bounds = root;
    }

    /// Sets every node's clump range from the clump count of each tile slot.
    pub fn assign_clumps(&mut self, slot_counts: &[u32]) {
        let mut prefix = Vec::with_capacity(slot_counts.len() + 1);
        prefix.push(0u32);
        for &c in slot_counts {
            prefix.push(prefix.last().unwrap() + c);
        }
        for n in &mut self.nodes {
            n.clumps = prefix[n.tiles.start as usize]..prefix[n.tiles.end as usize];
        }
    }

    /// Clump ranges of the nodes the frustum sees, merged where adjacent, and
    /// the number of visible tiles. Fully visible subtrees are taken whole.
    pub fn visible_ranges(&self, frustum: &Frustum) -> (Vec<Range<u32>>, u32) {
        let mut ranges: Vec<Range<u32>> = Vec::new();
        let mut tiles = 0;
        let mut stack = vec![0u32];
        while let Some(i) = stack.pop() {
            let n = &self.nodes[i as usize];
            if n.clumps.is_empty() && n.tiles.is_empty() {
                continue;
            }
            if !frustum.intersects(&n.bounds) {
                continue;
            }
            // A node with no range of its own (a streamed field's root) is
            // never taken whole.
            if n.is_leaf() || (frustum.contains(&n.bounds) && !n.clumps.is_empty()) {
                tiles += n.tiles.len() as u32;
                push_merged(&mut ranges, n.clumps.clone());
            } else {
                // Reverse so children pop in ascending order and ranges merge.
                stack.extend(n.children.iter().rev());
            }
        }
        ranges.retain(|r| !r.is_empty());
        (ranges, tiles)
    }

    /// Leaf nodes.
    pub fn leaves(&self) -> impl Iterator<Item = &OctreeNode> {
        self.nodes.iter().filter(|n| n.is_leaf())
    }
}

fn push_merged(ranges: &mut Vec<Range<u32>>, r: Range<u32>) {
    match ranges.last_mut() {
        Some(last) if last.end == r.start => last.end = r.end,
        _ => ranges.push(r),
    }
}
