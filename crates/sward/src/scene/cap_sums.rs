//! Sums of weights over the unit normals inside a cone about a direction:
//! the query [`GroundMesh::corner_normals`](super::ground_mesh::GroundMesh::corner_normals)
//! makes once per corner, against the facings that meet at its position.
//!
//! A few facings are summed one by one. Many (a cone's apex, where every
//! triangle has its own facing) go into a k-d tree whose nodes keep the sum
//! of their weights: a node wholly inside the cone adds its sum, one wholly
//! outside is skipped, so a query costs far less than one test per facing
//! and the whole mesh is no longer quadratic in the facings at a position.

use glam::Vec3;

/// Up to this many facings are tested one by one (the answer is then the
/// plain sum in their order, as it always was).
const LINEAR: usize = 32;
/// Facings in a leaf of the tree.
const LEAF: usize = 8;

/// A facing: its unit normal and the weight it adds to a sum.
pub(crate) type Facing = (Vec3, Vec3);

/// The facings at one position, ready for cone queries.
pub(crate) enum CapSums {
    /// Few facings: tested in turn.
    Linear(Vec<Facing>),
    /// Many: a k-d tree over their normals.
    Tree(Tree),
}

impl CapSums {
    pub(crate) fn new(facings: Vec<Facing>) -> Self {
        if facings.len() <= LINEAR {
            Self::Linear(facings)
        } else {
            Self::Tree(Tree::new(facings))
        }
    }

    /// The sum of the weights of the facings whose normal `n` has
    /// `n · dir >= cos`.
    pub(crate) fn sum(&self, dir: Vec3, cos: f32) -> Vec3 {
        match self {
            Self::Linear(f) => f.iter().filter(|f| f.0.dot(dir) >= cos).map(|f| f.1).sum(),
            Self::Tree(t) => t.sum(0, dir, cos),
        }
    }
}

/// A node: the box around its normals, their weights' sum, its facings
/// (`start..end` of [`Tree::facings`]) and, unless a leaf, its children.
struct Node {
    lo: Vec3,
    hi: Vec3,
    sum: Vec3,
    start: usize,
    end: usize,
    children: Option<[usize; 2]>,
}

pub(crate) struct Tree {
    nodes: Vec<Node>,
    facings: Vec<Facing>,
}

impl Tree {
    fn new(mut facings: Vec<Facing>) -> Self {
        let mut nodes = Vec::new();
        build(&mut nodes, &mut facings, 0);
        Self { nodes, facings }
    }

    fn sum(&self, at: usize, dir: Vec3, cos: f32) -> Vec3 {
        let node = &self.nodes[at];
        // The least and greatest dir · n over the node's box.
        let (near, far) = (dir.cmpge(Vec3::ZERO), dir.cmplt(Vec3::ZERO));
        let least = dir.dot(Vec3::select(near, node.lo, node.hi));
        let most = dir.dot(Vec3::select(far, node.lo, node.hi));
        if most < cos - 1e-6 {
            return Vec3::ZERO;
        }
        // Each facing's own test may round either way at the boundary, so
        // take the whole node only with a margin and test the rest.
        if least >= cos + 1e-6 {
            return node.sum;
        }
        match node.children {
            Some([a, b]) => self.sum(a, dir, cos) + self.sum(b, dir, cos),
            None => {
                let f = &self.facings[node.start..node.end];
                f.iter().filter(|f| f.0.dot(dir) >= cos).map(|f| f.1).sum()
            }
        }
    }
}

/// Builds the node over `facings` (which start at `offset` in the tree's
/// list), splitting at the median of the box's longest side; returns its index.
fn build(nodes: &mut Vec<Node>, facings: &mut [Facing], offset: usize) -> usize {
    let lo = facings.iter().fold(Vec3::INFINITY, |m, f| m.min(f.0));
    let hi = facings.iter().fold(Vec3::NEG_INFINITY, |m, f| m.max(f.0));
    let at = nodes.len();
    nodes.push(Node {
        lo,
        hi,
        sum: facings.iter().map(|f| f.1).sum(),
        start: offset,
        end: offset + facings.len(),
        children: None,
    });
    if facings.len() > LEAF {
        let axis = (hi - lo).max_position();
        let mid = facings.len() / 2;
        facings.select_nth_unstable_by(mid, |a, b| a.0[axis].total_cmp(&b.0[axis]));
        let (left, right) = facings.split_at_mut(mid);
        let a = build(nodes, left, offset);
        let b = build(nodes, right, offset + mid);
        nodes[at].children = Some([a, b]);
    }
    at
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::rng::{pcg, rand01};

    /// Unit normals in every direction, each with a weight along it.
    fn random_facings(seed: u32, n: usize) -> Vec<Facing> {
        let mut h = seed;
        let mut next = move || {
            h = pcg(h);
            rand01(h) * 2.0 - 1.0
        };
        (0..n)
            .map(|_| {
                let n = Vec3::new(next(), next(), next()).normalize_or(Vec3::Y);
                (n, n * (next() + 1.5))
            })
            .collect()
    }

    #[test]
    fn the_tree_sums_what_testing_each_facing_sums() {
        let seed = crate::base::rng::test_seed("cap sums");
        let queries = random_facings(seed ^ 0x5eed, 60);
        for (k, n) in [33, 100, 1000, 5000].into_iter().enumerate() {
            let facings = random_facings(seed.wrapping_add(k as u32), n);
            let linear = CapSums::Linear(facings.clone());
            let tree = CapSums::new(facings);
            assert!(matches!(tree, CapSums::Tree(_)));
            let cones = [-0.3, 0.0, 0.5, 0.7, 0.95, 0.999].iter().cycle();
            for (q, &cos) in queries.iter().zip(cones) {
                let (want, got) = (linear.sum(q.0, cos), tree.sum(q.0, cos));
                assert!(
                    (want - got).length() <= 1e-4 * (1.0 + want.length()),
                    "seed {seed}, {n} facings, cos {cos}: {want} against {got}"
                );
            }
        }
    }
}
