//! Paper §3: the terrain is split into tiles; each tile's clumps are
//! generated together and culled together.

use crate::base::geom::Aabb;
use crate::scene::Terrain;
use glam::{UVec2, Vec2, Vec3};

/// A regular grid of square-ish tiles over the terrain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TileGrid {
    /// World position (x, z) of tile (0, 0)'s corner.
    pub origin: Vec2,
    /// Size (x, z) of one tile.
    pub tile_size: Vec2,
    /// Tiles along x and z.
    pub count: UVec2,
}

impl TileGrid {
    /// Tiles of about `tile_size` metres over the terrain.
    pub fn new(terrain: &Terrain, tile_size: f32) -> Self {
        Self::over(terrain.origin, terrain.size, tile_size)
    }

    /// Tiles of about `tile_size` metres over the rectangle at `origin` of `size`.
    pub fn over(origin: Vec2, size: Vec2, tile_size: f32) -> Self {
        let count = (size / tile_size).round().max(Vec2::ONE).as_uvec2();
        Self {
            origin,
            tile_size: size / count.as_vec2(),
            count,
        }
    }

    /// Index of the tile under `p` (x, z), the nearest one outside the grid.
    pub fn index_at(&self, p: Vec2) -> u32 {
        let t = ((p - self.origin) / self.tile_size).floor().max(Vec2::ZERO).as_uvec2();
        let t = t.min(self.count - 1);
        t.y * self.count.x + t.x
    }

    /// Number of tiles.
    pub fn len(&self) -> usize {
        (self.count.x * self.count.y) as usize
    }

    /// Whether the grid has no tile (never, for a valid terrain).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Ground rectangle of tile `index` (= z * count.x + x).
    pub fn rect(&self, index: u32) -> (Vec2, Vec2) {
        let t = UVec2::new(index % self.count.x, index / self.count.x).as_vec2();
        let lo = self.origin + t * self.tile_size;
        (lo, lo + self.tile_size)
    }

    /// Bounds of everything a tile's clumps can cover: the terrain under it
    /// raised by the tallest clump and widened by its widest reach (half
    /// width plus full length, since lean and wind can tip the blade over).
    pub fn bounds(&self, terrain: &Terrain, index: u32, reach: ClumpReach) -> Aabb {
        let (lo, hi) = self.rect(index);
        // Roots lie in the tile's rectangle grown by `root_slack`.
        let (lo, hi) = (lo - reach.root_slack, hi + reach.root_slack);
        let (hmin, hmax) = terrain.height_range(lo, hi);
        // A millimetre of slack covers float rounding in the GPU pose.
        let side = reach.half_width + reach.length + 1e-3;
        Aabb {
            min: Vec3::new(lo.x - side, hmin - reach.sink - 1e-3, lo.y - side),
            max: Vec3::new(hi.x + side, hmax + reach.length + 1e-3, hi.y + side),
        }
    }
}

/// The largest extent of a clump from its root.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClumpReach {
    /// Half the widest quad.
    pub half_width: f32,
    /// Longest distance from a bottom to a top vertex.
    pub length: f32,
    /// How far the quad reaches below the root (`ROOT_SINK` of the height).
    pub sink: f32,
    /// How far beyond the tile's rectangle a root can lie (a tile holds the
    /// candidate cells whose lower edge is in it: up to one cell).
    pub root_slack: f32,
}
