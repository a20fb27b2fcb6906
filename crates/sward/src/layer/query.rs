//! "Is the player standing in grass, and how much?" (issue 18): queries
//! answered on the CPU from the layout maps, their edits and the latest
//! per-tile counts of deformed clumps, without a GPU stall.

use crate::scene::LayoutMaps;
use crate::{Error, FieldConfig, Result};
use glam::Vec2;

/// What grows about a ground point ([`crate::GrassLayer::grass_at`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GrassQuery {
    /// Clumps per m² the layout grows there: the field's density times the
    /// mean edited extent of the texels in the disc (0: bare ground).
    pub density: f32,
    /// Mean rest height of those clumps, metres, mow caps included (the
    /// expected height over the generator's random spread); 0 where none grow.
    pub standing_height: f32,
    /// Fraction of the clumps of the tiles the disc touches that are
    /// deformed (hold a refined mesh), from the latest frame whose
    /// statistics arrived; 0 without a simulation or before any arrived.
    pub deformed: f32,
}

/// The terrain rectangle the maps cover: origin and size (x, z).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MapRect {
    /// Smallest corner (x, z).
    pub origin: Vec2,
    /// Size (x, z).
    pub size: Vec2,
}

/// Samples of the height jitter's uniform random number (midpoints): the
/// cap makes the mean of a mowed texel's heights non-linear in it.
const HEIGHT_SAMPLES: usize = 8;
/// The most texels a query reads: a larger disc is read on a coarser,
/// evenly strided grid of its texels (an estimate, cheap at any radius).
const MAX_TEXELS: f32 = 256.0;

/// Mean height of the clumps of a texel of extent byte `e`, messiness byte
/// `m` and mow cap `cap`, as the generator's `clump_attributes` draws them.
fn mean_height(config: &FieldConfig, e: u8, m: u8, cap: Option<f32>) -> f32 {
    let (extent, messiness) = (e as f32 / 255.0, m as f32 / 255.0);
    let base = config.clump_size.y * (0.55 + 0.45 * extent);
    let Some(cap) = cap else {
        // The jitter is symmetric about 1: the mean is the base height.
        return base;
    };
    let spread = 0.1 + 0.6 * messiness;
    let sum: f32 = (0..HEIGHT_SAMPLES)
        .map(|i| {
            let u = (i as f32 + 0.5) / HEIGHT_SAMPLES as f32;
            (base * (1.0 + (u - 0.5) * spread)).min(cap)
        })
        .sum();
    sum / HEIGHT_SAMPLES as f32
}

/// Density and height within `radius` of `at` from the maps (the texels
/// whose centres lie in the disc, or the nearest one for a smaller disc).
pub fn from_maps(maps: &LayoutMaps, rect: &MapRect, config: &FieldConfig, at: Vec2, radius: f32) -> Result<GrassQuery> {
    if !at.is_finite() {
        return Err(Error::invalid("grass query", format!("point {at} is not finite")));
    }
    if !(radius.is_finite() && radius >= 0.0) {
        return Err(Error::invalid(
            "grass query",
            format!("radius {radius} must be finite and >= 0"),
        ));
    }
    let (w, h) = maps.resolution;
    let res = Vec2::new(w as f32, h as f32);
    let texel = rect.size / res;
    let to_texel = |p: Vec2| (p - rect.origin) / texel - 0.5;
    let lo = to_texel(at - radius).ceil().max(Vec2::ZERO);
    let hi = (to_texel(at + radius).floor() + 1.0).min(res);
    let mut texels = Vec::with_capacity(MAX_TEXELS as usize * 2);
    let r2 = radius * radius;
    if lo.x < hi.x && lo.y < hi.y {
        let area = (hi - lo).x * (hi - lo).y * std::f32::consts::FRAC_PI_4;
        let stride = (area / MAX_TEXELS).sqrt().ceil().max(1.0) as usize;
        for j in (lo.y as u32..hi.y as u32).step_by(stride) {
            for i in (lo.x as u32..hi.x as u32).step_by(stride) {
                let c = rect.origin + (Vec2::new(i as f32, j as f32) + 0.5) * texel;
                if c.distance_squared(at) <= r2 {
                    texels.push((j * w + i) as usize);
                }
            }
        }
    }
    if texels.is_empty() {
        let inside = at.cmpge(rect.origin).all() && at.cmple(rect.origin + rect.size).all();
        if !inside {
            return Ok(GrassQuery::default());
        }
        texels.push(maps.texel_at((at - rect.origin) / rect.size));
    }
    let (mut extent, mut height) = (0.0f32, 0.0f32);
    for &k in &texels {
        let e = maps.edited_extent(k);
        let weight = e as f32 / 255.0;
        extent += weight;
        height += weight * mean_height(config, e, maps.messiness[k], maps.edits.mow_cap(k));
    }
    let n = texels.len();
    Ok(GrassQuery {
        density: config.density * extent / n as f32,
        standing_height: if extent > 0.0 { height / extent } else { 0.0 },
        deformed: 0.0,
    })
}

/// What [`crate::GrassLayer::grass_at`] reads besides the field: the maps
/// of a field that keeps none itself (a whole, not editable field) and the
/// terrain rectangle they cover.
#[derive(Clone, Debug)]
pub struct QueryMaps {
    /// `None` when the field keeps its own (editable) or grows on a mesh.
    /// Only what a query reads: the direction map is left empty (3 of the 5
    /// bytes a texel, 50 MB of 4096² maps).
    pub maps: Option<LayoutMaps>,
    /// Where the maps lie.
    pub rect: MapRect,
    /// Each octree node's index among the leaves (the per-leaf counts' order).
    pub leaf_of: Vec<u32>,
}

impl QueryMaps {
    /// For a layer over `field` of `scene`.
    pub fn new(scene: &crate::Scene, field: &crate::Field) -> Self {
        let own = field.layout_maps().is_some() || scene.ground.is_some();
        Self {
            maps: (!own).then(|| LayoutMaps {
                resolution: scene.maps.resolution,
                extent: scene.maps.extent.clone(),
                messiness: scene.maps.messiness.clone(),
                direction: Vec::new(),
                edits: scene.maps.edits.clone(),
            }),
            rect: MapRect {
                origin: scene.terrain.origin,
                size: scene.terrain.size,
            },
            leaf_of: field
                .octree
                .nodes
                .iter()
                .scan(0u32, |k, n| {
                    let i = *k;
                    *k += n.is_leaf() as u32;
                    Some(i)
                })
                .collect(),
        }
    }
}

/// Deformed share of the clumps of the leaves whose bounds meet the disc
/// of `radius` about `at` (x, z), from per-leaf `counts` (leaf order). A
/// streamed or editable field finds its tiles on the tile grid (leaf `k` is
/// slot `k`), a whole field descends its octree: a query costs the leaves
/// near it, not all of them.
pub fn deformed_fraction(field: &crate::Field, counts: &[u32], leaf_of: &[u32], at: Vec2, radius: f32) -> f32 {
    let meets = |b: &crate::base::geom::Aabb| {
        let (lo, hi) = (Vec2::new(b.min.x, b.min.z), Vec2::new(b.max.x, b.max.z));
        lo.cmple(hi).all() && at.clamp(lo, hi).distance_squared(at) <= radius * radius
    };
    let (mut deformed, mut clumps) = (0u64, 0u64);
    let mut add = |leaf: usize, n: &crate::field::octree::OctreeNode| {
        if !n.clumps.is_empty() && meets(&n.bounds) {
            deformed += counts.get(leaf).copied().unwrap_or(0) as u64;
            clumps += n.clumps.len() as u64;
        }
    };
    if let Some(stream) = field.stream() {
        // Tiles reach past their rectangles by a clump's size: a tile one beyond.
        let g = &field.tiles;
        let lo = ((at - radius - g.origin) / g.tile_size).floor() - 1.0;
        let hi = ((at + radius - g.origin) / g.tile_size).floor() + 1.0;
        let max = (g.count - 1).as_vec2();
        let (lo, hi) = (
            lo.clamp(Vec2::ZERO, max).as_uvec2(),
            hi.clamp(Vec2::ZERO, max).as_uvec2(),
        );
        for y in lo.y..=hi.y {
            for x in lo.x..=hi.x {
                if let Some(slot) = stream.slot_of(y * g.count.x + x) {
                    add(slot as usize, &field.octree.nodes[slot as usize + 1]);
                }
            }
        }
    } else {
        let nodes = &field.octree.nodes;
        let mut stack = vec![0usize];
        while let Some(i) = stack.pop() {
            let n = &nodes[i];
            if !meets(&n.bounds) {
                continue;
            }
            if n.is_leaf() {
                add(leaf_of.get(i).copied().unwrap_or(u32::MAX) as usize, n);
            } else {
                stack.extend(n.children.iter().map(|&c| c as usize));
            }
        }
    }
    if clumps == 0 {
        0.0
    } else {
        (deformed as f64 / clumps as f64).min(1.0) as f32
    }
}
