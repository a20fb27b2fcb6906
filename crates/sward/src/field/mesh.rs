//! Paper §4 on a ground mesh (`shaders/generate_mesh.wgsl`) and its CPU
//! port ([`cpu`]): grass on any triangle mesh instead of the heightfield.
//!
//! The mesh is split until no edge is longer than half a tile, and each
//! triangle joins the tile (of a grid over the mesh's x-z rectangle) under
//! its centroid. Candidates are spread by area: triangle `i` holds the
//! candidates `floor(A<i * density)` up to `floor(A<=i * density)` of the
//! whole mesh (`A` the running area), so every triangle gets its share and
//! a candidate's random key is its index in the whole mesh, whatever the
//! tiles. The extent, direction and messiness maps are read at the point
//! through the mesh's texture coordinates or from above
//! ([`LayoutMapping`]); each clump stands along the mesh's normal at its
//! root, interpolated from the triangle's corner normals
//! ([`GroundMesh::corner_normals`]: smooth across facets meeting at less
//! than the ground's `smooth_angle`).
//!
//! Grass grows where it sees the sky: a part of a triangle whose normal
//! meets the mesh or a blocker (a static mesh) again (the ground under a
//! roof, an overhang or a rock, inside a closed shape) grows none; the
//! test is made for 16 sub-triangles of each ([`sub_triangle`]). Nor does
//! a triangle steeper than the ground's `max_slope` grow any (its flat
//! normal decides; a clump near a smoothed edge may lean a little past it).

use crate::base::geom::Aabb;
use crate::field::clump::{pack2x16float, pack_orientation, surface_tangent, Clump, NO_SLOT};
use crate::field::generate::{cpu::attributes, pcg, GenParams};
use crate::field::tiles::{ClumpReach, TileGrid};
use crate::field::FieldConfig;
use crate::scene::ground_mesh::{GroundMesh, LayoutMapping};
use crate::scene::Ground;
use crate::{Error, Result};
use glam::{IVec2, UVec2, Vec2, Vec3};

pub use crate::shaders::constants::{BARY_STEPS, MAP_SUBTEXELS};

/// A triangle of the split ground mesh. Mirrors `struct MeshTriangle` in
/// `shaders/generate_mesh.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct MeshTriangle {
    /// First vertex.
    pub a: [f32; 3],
    /// Index of its first candidate in the whole mesh (the random key).
    pub first: u32,
    /// Second vertex.
    pub b: [f32; 3],
    /// Its candidates.
    pub count: u32,
    /// Third vertex.
    pub c: [f32; 3],
    /// Index of its first candidate within its tile.
    pub tile_first: u32,
    /// Unit normal at a: interpolated with those at b and c, the up vector
    /// of its clumps.
    pub normal_a: [f32; 3],
    /// Bit k: [`sub_triangle`] k does not see the sky and grows nothing.
    pub covered: u32,
    /// Unit normal at b.
    pub normal_b: [f32; 3],
    /// Padding.
    pub _pad0: u32,
    /// Unit normal at c.
    pub normal_c: [f32; 3],
    /// Padding.
    pub _pad1: u32,
    /// Unit tangent along the direction map's x axis, in the triangle's
    /// plane (projected onto the clump's tangent plane).
    pub tangent: [f32; 3],
    /// Padding.
    pub _pad2: u32,
    /// Layout-map coordinates of a, b and c in 1/[`MAP_SUBTEXELS`] texels.
    pub map: [[i32; 2]; 3],
    /// Padding.
    pub _pad3: [u32; 2],
}

/// The triangles, tiles and bounds a ground mesh's field is generated from.
#[derive(Clone, Debug)]
pub struct MeshPlan {
    /// The split triangles, tile by tile (tile index order), each tile's in
    /// mesh order.
    pub triangles: Vec<MeshTriangle>,
    /// First triangle and triangle count of each tile (by tile index).
    pub tile_triangles: Vec<[u32; 2]>,
    /// The tile grid over the mesh's x-z rectangle.
    pub tiles: TileGrid,
    /// Bounds of everything each tile's clumps can cover.
    pub tile_bounds: Vec<Aabb>,
    /// Candidates over the whole mesh.
    pub candidates: u64,
}

impl MeshPlan {
    /// Splits `ground`, spreads `config.density` candidates a square metre
    /// over it and sorts its triangles into tiles of `config.tile_size`.
    /// `blockers` (world triangles, three corners each: the scene's static
    /// meshes) keep the grass from under and inside them.
    pub fn new(ground: &Ground, blockers: &[Vec3], layout_res: (u32, u32), config: &FieldConfig) -> Result<Self> {
        let mapping = ground.mapping;
        ground.mesh.validate_mapping(mapping)?;
        for (what, degrees) in [("max slope", ground.max_slope), ("smooth angle", ground.smooth_angle)] {
            if !(0.0..=180.0).contains(&degrees) {
                return Err(Error::invalid(what, format!("{degrees} degrees (0 to 180)")));
            }
        }
        ground.mesh.validate()?;
        let max_edge = 0.5 * config.tile_size;
        check_split(&ground.mesh, max_edge, config.tile_size)?;
        let mesh = ground
            .mesh
            .with_corner_normals(ground.smooth_angle)
            .subdivided(max_edge);
        let mut cover = Cover::new(&ground.mesh, blockers);
        let min_up = ground.max_slope.to_radians().cos() - 1e-6;
        let bounds = mesh.bounds();
        let origin = Vec2::new(bounds.min.x, bounds.min.z);
        let size = (Vec2::new(bounds.max.x, bounds.max.z) - origin).max(Vec2::splat(1e-3));
        let tiles = TileGrid::over(origin, size, config.tile_size);
        if tiles.len() as u64 > FieldConfig::MAX_TILES {
            return Err(Error::invalid(
                "tile size",
                format!(
                    "{} m over the {size} m x-z bounds of the ground mesh {} gives {} tiles (at most {})",
                    config.tile_size,
                    ground.mesh.name,
                    tiles.len(),
                    FieldConfig::MAX_TILES
                ),
            ));
        }
        let n = mesh.triangle_count();
        let mut running = 0.0f64;
        let mut per_tile: Vec<Vec<u32>> = vec![Vec::new(); tiles.len()];
        let mut spans = Vec::with_capacity(n);
        for t in 0..n {
            let first = (running * config.density as f64).floor() as u64;
            running += mesh.area(t) as f64;
            let last = (running * config.density as f64).floor() as u64;
            let covered = if mesh.normal(t).y >= min_up {
                cover.covered(&mesh, t)
            } else {
                u16::MAX as u32
            };
            let count = if covered == u16::MAX as u32 { 0 } else { last - first };
            spans.push((first, count, covered));
            per_tile[tiles.index_at(centroid(&mesh, t)) as usize].push(t as u32);
        }
        let candidates = (running * config.density as f64).floor() as u64;
        if candidates >= 1 << 32 {
            return Err(Error::invalid(
                "density",
                format!(
                    "{candidates} candidates over the ground mesh {} exceed 2^32",
                    ground.mesh.name
                ),
            ));
        }
        let res = Vec2::new(layout_res.0 as f32, layout_res.1 as f32);
        let reach = config.reach();
        let mut triangles = Vec::with_capacity(n);
        let mut tile_triangles = Vec::with_capacity(tiles.len());
        let mut tile_bounds = Vec::with_capacity(tiles.len());
        for (tile, list) in per_tile.iter().enumerate() {
            tile_triangles.push([triangles.len() as u32, list.len() as u32]);
            let mut in_tile = 0u64;
            let mut b = Aabb::EMPTY;
            for &t in list {
                let (first, count, covered) = spans[t as usize];
                let tri = triangle_record(&mesh, t as usize, mapping, &bounds, res);
                check_map_span(&ground.mesh.name, &mesh, t as usize, &tri, res)?;
                triangles.push(MeshTriangle {
                    first: first as u32,
                    count: count as u32,
                    covered,
                    tile_first: in_tile as u32,
                    ..tri
                });
                in_tile += count;
                b = b.union(&Aabb::of_points(&mesh.triangle(t as usize)));
            }
            tile_bounds.push(grown(
                (!list.is_empty()).then_some(b),
                &tiles,
                tile as u32,
                bounds.min.y,
                reach,
            ));
        }
        Ok(Self {
            triangles,
            tile_triangles,
            tiles,
            tile_bounds,
            candidates,
        })
    }
}

/// Most triangles a ground mesh may be split into.
pub const MAX_SPLIT_TRIANGLES: u64 = 1 << 24;

/// Refuses, before splitting, a mesh whose split would pass
/// [`MAX_SPLIT_TRIANGLES`] (each triangle splits into at most about twice
/// its longest edge over `max_edge`, squared).
fn check_split(mesh: &GroundMesh, max_edge: f32, tile_size: f32) -> Result<()> {
    let estimate: f64 = (0..mesh.triangle_count())
        .map(|t| {
            let p = mesh.triangle(t);
            let longest = p[0].distance(p[1]).max(p[1].distance(p[2])).max(p[2].distance(p[0]));
            (2.0 * (longest / max_edge) as f64).powi(2).max(1.0)
        })
        .sum();
    if estimate > MAX_SPLIT_TRIANGLES as f64 {
        return Err(Error::InvalidGroundMesh {
            mesh: mesh.name.clone(),
            reason: format!(
                "split to triangles of at most half a tile ({tile_size} m tiles) it would have about {estimate:.0} triangles (at most {MAX_SPLIT_TRIANGLES}); use larger tiles or a smaller mesh"
            ),
        });
    }
    Ok(())
}

/// Which of 16 sub-triangles holds the point of integer barycentric
/// weights `(u, v)` of b and c (`u + v < BARY_STEPS`): two levels of
/// midpoint splits, each into the corners at a, b and c (0, 1, 2) and the
/// middle (3). Mirrors `sub_triangle` in `shaders/generate_mesh.wgsl`.
pub fn sub_triangle(mut u: u32, mut v: u32) -> u32 {
    let half = BARY_STEPS / 2;
    let mut index = 0;
    for _ in 0..2 {
        let r = if u >= half {
            (u, v) = (2 * (u - half), 2 * v);
            1
        } else if v >= half {
            (u, v) = (2 * u, 2 * (v - half));
            2
        } else if u + v < half {
            (u, v) = (2 * u, 2 * v);
            0
        } else {
            (u, v) = (BARY_STEPS - 1 - 2 * u, BARY_STEPS - 1 - 2 * v);
            3
        };
        index = index * 4 + r;
    }
    index
}

/// The (u, v) barycentric centroid of [`sub_triangle`] `k`.
fn sub_triangle_centroid(k: u32) -> Vec2 {
    let mut q = [Vec2::ZERO, Vec2::X, Vec2::Y];
    for r in [k / 4, k % 4] {
        let (ab, bc, ca) = ((q[0] + q[1]) * 0.5, (q[1] + q[2]) * 0.5, (q[2] + q[0]) * 0.5);
        q = match r {
            0 => [q[0], ab, ca],
            1 => [ab, q[1], bc],
            2 => [ca, bc, q[2]],
            _ => [bc, ca, ab],
        };
    }
    (q[0] + q[1] + q[2]) / 3.0
}

/// The ground mesh's and the blockers' triangles binned in x-z cells, to
/// ask whether a point's normal ray sees the sky.
struct Cover<'a> {
    origin: Vec2,
    cell: f32,
    cells: UVec2,
    bins: Vec<Vec<u32>>,
    mesh: &'a GroundMesh,
    blockers: &'a [Vec3],
    reach: f32,
    /// Per triangle, the last query that tested it.
    tested: Vec<u32>,
    query: u32,
}

impl<'a> Cover<'a> {
    fn new(mesh: &'a GroundMesh, blockers: &'a [Vec3]) -> Self {
        let all = Aabb::of_points(blockers).union(&mesh.bounds());
        let origin = Vec2::new(all.min.x, all.min.z);
        let size = Vec2::new(all.max.x, all.max.z) - origin;
        // At most 256 cells a side.
        let cell = (size.max_element() / 256.0).max(0.25);
        let cells = (size / cell).floor().as_uvec2() + 1;
        let mut cover = Self {
            origin,
            cell,
            cells,
            bins: vec![Vec::new(); (cells.x * cells.y) as usize],
            mesh,
            blockers,
            reach: (all.max - all.min).length() + 1.0,
            tested: vec![0; mesh.triangle_count() + blockers.len() / 3],
            query: 0,
        };
        for k in 0..cover.tested.len() {
            let tb = Aabb::of_points(&cover.triangle(k));
            let (a, z) = (cover.cell_of(tb.min), cover.cell_of(tb.max));
            for y in a.y..=z.y {
                for x in a.x..=z.x {
                    cover.bins[(y * cells.x + x) as usize].push(k as u32);
                }
            }
        }
        cover
    }

    /// Triangle `k`: the mesh's, then the blockers'.
    fn triangle(&self, k: usize) -> [Vec3; 3] {
        let n = self.mesh.triangle_count();
        if k < n {
            self.mesh.triangle(k)
        } else {
            let b = &self.blockers[3 * (k - n)..3 * (k - n) + 3];
            [b[0], b[1], b[2]]
        }
    }

    fn cell_of(&self, p: Vec3) -> UVec2 {
        let c = ((Vec2::new(p.x, p.z) - self.origin) / self.cell)
            .floor()
            .max(Vec2::ZERO)
            .as_uvec2();
        c.min(self.cells - 1)
    }

    /// The covered bits of split triangle `t`'s 16 sub-triangles: the four
    /// of the first level are asked, and where they differ all sixteen.
    fn covered(&mut self, split: &GroundMesh, t: usize) -> u32 {
        let p = split.triangle(t);
        let n = split.normal(t);
        let mut ask = |k: u32| {
            let w = sub_triangle_centroid(k);
            self.hits(p[0] + (p[1] - p[0]) * w.x + (p[2] - p[0]) * w.y, n)
        };
        // Level-1 sub-triangle r holds the level-2 ones 4r..4r+4; 4r+3 is its middle.
        let first: Vec<bool> = (0..4).map(|r| ask(4 * r + 3)).collect();
        if first.iter().all(|&c| c == first[0]) {
            return if first[0] { u16::MAX as u32 } else { 0 };
        }
        (0..16).filter(|&k| ask(k)).fold(0, |m, k| m | 1 << k)
    }

    /// Whether the ray from `p` along `n` meets a triangle (either face):
    /// then `p` is under a roof, an overhang, a blocker or inside a closed
    /// shape. The ray is walked through the cells in steps of at most a
    /// cell in x-z.
    fn hits(&mut self, p: Vec3, n: Vec3) -> bool {
        let o = p + n * 1e-3;
        let end = o + n * self.reach;
        let steps = ((Vec2::new(n.x, n.z).length() * self.reach / self.cell).ceil() as u32).clamp(1, 4096);
        self.query += 1;
        for i in 0..steps {
            let (s0, s1) = (
                o.lerp(end, i as f32 / steps as f32),
                o.lerp(end, (i + 1) as f32 / steps as f32),
            );
            let (a, z) = (self.cell_of(s0.min(s1)), self.cell_of(s0.max(s1)));
            for y in a.y..=z.y {
                for x in a.x..=z.x {
                    for b in 0..self.bins[(y * self.cells.x + x) as usize].len() {
                        let k = self.bins[(y * self.cells.x + x) as usize][b] as usize;
                        if std::mem::replace(&mut self.tested[k], self.query) == self.query {
                            continue;
                        }
                        let q = self.triangle(k);
                        if crate::base::geom::ray_triangle(o, n, q[0], q[1], q[2]).is_some_and(|(d, _, _)| d > 1e-4) {
                            return true;
                        }
                    }
                }
            }
        }
        false
    }
}

fn centroid(mesh: &GroundMesh, t: usize) -> Vec2 {
    let p = mesh.triangle(t);
    let c = (p[0] + p[1] + p[2]) / 3.0;
    Vec2::new(c.x, c.z)
}

/// A tile's triangles' box grown by the farthest a clump reaches from its
/// root in any direction (it stands along the mesh's normal); an empty
/// tile is a point under its rectangle's centre.
fn grown(b: Option<Aabb>, tiles: &TileGrid, tile: u32, floor: f32, reach: ClumpReach) -> Aabb {
    let Some(b) = b else {
        let (lo, hi) = tiles.rect(tile);
        let c = 0.5 * (lo + hi);
        let p = Vec3::new(c.x, floor, c.y);
        return Aabb { min: p, max: p };
    };
    // A millimetre of slack covers float rounding in the GPU pose.
    let side = Vec3::splat(reach.half_width + reach.length.max(reach.sink) + 1e-3);
    Aabb {
        min: b.min - side,
        max: b.max + side,
    }
}

/// The kernel interpolates map coordinates in i32 at BARY_STEPS steps: a
/// triangle may span at most `i32::MAX / BARY_STEPS` sub-texels. Only
/// `mapping = "uv-repeat"` can reach that (clamped coordinates span one map).
fn check_map_span(name: &str, mesh: &GroundMesh, t: usize, tri: &MeshTriangle, res: Vec2) -> Result<()> {
    let limit = (i32::MAX as u32 / BARY_STEPS) as i32;
    let widest = tri.map.iter().flatten().copied().max().unwrap_or(0);
    if widest < limit {
        return Ok(());
    }
    let per_map = res.max_element() * MAP_SUBTEXELS as f32;
    let [a, b, c] = mesh.triangle(t);
    Err(Error::InvalidGroundMesh {
        mesh: name.to_string(),
        reason: format!(
            "the triangle at {:?} spans {:.0} repeats of the {}x{} layout maps with mapping = \"uv-repeat\"; \
             a triangle may span at most {:.0}: repeat the uvs less often, or split the mesh finer",
            ((a + b + c) / 3.0).to_array(),
            widest as f32 / per_map,
            res.x,
            res.y,
            limit as f32 / per_map
        ),
    })
}

/// Triangle `t`'s vertices, corner normals, map tangent and map
/// coordinates; `mesh` has [`GroundMesh::normals`].
fn triangle_record(mesh: &GroundMesh, t: usize, mapping: LayoutMapping, bounds: &Aabb, res: Vec2) -> MeshTriangle {
    let p = mesh.triangle(t);
    let normal = mesh.normal(t);
    let normals = mesh.normals.as_deref().unwrap_or(&[]);
    let corner_normal = |k: usize| {
        let i = mesh.indices[3 * t + k] as usize;
        normals.get(i).copied().unwrap_or(normal).to_array()
    };
    let corner = |k: usize| {
        let mut bary = Vec3::ZERO;
        bary[k] = 1.0;
        mesh.map_coord_in(t, bary, mapping, bounds)
    };
    let mut uv = [corner(0), corner(1), corner(2)];
    if mapping == LayoutMapping::UvRepeat {
        // Whole repeats off, so the corners are small and at least 0: the
        // kernel wraps the texel (a triangle may still span a seam).
        let shift = uv[0].min(uv[1]).min(uv[2]).floor();
        uv = uv.map(|m| m - shift);
    } else {
        uv = uv.map(|m| m.clamp(Vec2::ZERO, Vec2::ONE));
    }
    let to_fixed = |m: Vec2| -> [i32; 2] {
        let f = (m * res * MAP_SUBTEXELS as f32).round();
        [f.x as i32, f.y as i32]
    };
    MeshTriangle {
        a: p[0].to_array(),
        b: p[1].to_array(),
        c: p[2].to_array(),
        normal_a: corner_normal(0),
        normal_b: corner_normal(1),
        normal_c: corner_normal(2),
        tangent: map_tangent(p, uv, normal, mapping).to_array(),
        map: [to_fixed(uv[0]), to_fixed(uv[1]), to_fixed(uv[2])],
        ..Default::default()
    }
}

/// The direction map's x axis on the triangle: the surface direction in
/// which the map's u grows (through uvs), or world x projected onto it
/// (from above, and where the uvs are degenerate).
fn map_tangent(p: [Vec3; 3], uv: [Vec2; 3], n: Vec3, mapping: LayoutMapping) -> Vec3 {
    let fallback = surface_tangent(n);
    if !mapping.through_uvs() {
        return fallback;
    }
    let (e1, e2) = (p[1] - p[0], p[2] - p[0]);
    let (d1, d2) = (uv[1] - uv[0], uv[2] - uv[0]);
    let det = d1.x * d2.y - d2.x * d1.y;
    let t = (e1 * d2.y - e2 * d1.y) / det;
    let t = t - n * t.dot(n);
    let t = t.normalize_or_zero();
    if det.abs() < 1e-12 || t == Vec3::ZERO || !t.is_finite() {
        fallback
    } else {
        t
    }
}

/// Generation parameters of a mesh field (the fields of a heightfield's
/// grid stay zero but `tiles`).
pub fn gen_params(
    plan: &MeshPlan,
    mapping: LayoutMapping,
    layout_res: (u32, u32),
    config: &FieldConfig,
    texture_count: u32,
) -> GenParams {
    GenParams {
        map_repeat: (mapping == LayoutMapping::UvRepeat) as u32,
        tiles: plan.tiles.count.to_array(),
        layout_res: [layout_res.0, layout_res.1],
        clump_size: config.clump_size.to_array(),
        seed: config.seed,
        max_lean: config.max_lean,
        texture_count,
        ..Default::default()
    }
}

/// CPU port of `shaders/generate_mesh.wgsl`.
pub mod cpu {
    use super::*;

    /// The clump's up vector at barycentric weights `w` (of b and c): the
    /// corner normals interpolated; and the map tangent projected onto
    /// the plane it is normal to (world x where they are parallel).
    pub fn surface_frame(t: &MeshTriangle, w: Vec2) -> (Vec3, Vec3) {
        let [na, nb, nc] = [t.normal_a, t.normal_b, t.normal_c].map(Vec3::from);
        let n = (na * (1.0 - w.x - w.y) + nb * w.x + nc * w.y).normalize();
        let tangent = Vec3::from(t.tangent);
        let projected = tangent - n * tangent.dot(n);
        if projected.length() > 1e-4 {
            (n, projected.normalize())
        } else {
            (n, surface_tangent(n))
        }
    }

    /// Candidate `k` of triangle `t`, and whether it survives the extent test.
    pub fn candidate(p: &GenParams, layout: &[[u32; 2]], t: &MeshTriangle, k: u32) -> (bool, Clump) {
        let h = pcg(p.seed ^ pcg(t.first.wrapping_add(k)));
        let (mut u, mut v) = (pcg(h.wrapping_add(1)) >> 20, pcg(h.wrapping_add(2)) >> 20);
        if u + v > BARY_STEPS - 1 {
            (u, v) = (BARY_STEPS - 1 - u, BARY_STEPS - 1 - v);
        }
        let [ma, mb, mc] = t.map.map(IVec2::from);
        let m = ma * BARY_STEPS as i32 + (mb - ma) * u as i32 + (mc - ma) * v as i32;
        let texel = (m / (BARY_STEPS * MAP_SUBTEXELS) as i32).max(IVec2::ZERO).as_uvec2();
        let res = UVec2::from(p.layout_res);
        let texel = if p.map_repeat == 1 {
            texel % res
        } else {
            texel.min(res - 1)
        };
        let lay = layout[(texel.y * p.layout_res[0] + texel.x) as usize];
        let accepted = crate::field::generate::accepts(pcg(h), lay[0]) && (t.covered >> sub_triangle(u, v)) & 1 == 0;

        let w = (Vec2::new(u as f32, v as f32) + 0.5) / BARY_STEPS as f32;
        let (a, b, c) = (Vec3::from(t.a), Vec3::from(t.b), Vec3::from(t.c));
        let position = a + (b - a) * w.x + (c - a) * w.y;
        let at = attributes(p, h, lay);
        let (n, tangent) = surface_frame(t, w);
        let lean = tangent * at.lean.x + tangent.cross(n) * at.lean.y;
        let st = surface_tangent(n);
        let clump = Clump {
            position: position.to_array(),
            orientation: pack_orientation(n, at.yaw),
            size: at.size,
            lean: pack2x16float(Vec2::new(lean.dot(st), lean.dot(st.cross(n)))),
            info: at.info,
            slot: NO_SLOT,
        };
        (accepted, clump)
    }

    /// All clumps, tile slot by tile slot in `tile_order`; returns the clump
    /// count of each slot and the clumps.
    pub fn generate(p: &GenParams, plan: &MeshPlan, layout: &[[u32; 2]], tile_order: &[u32]) -> (Vec<u32>, Vec<Clump>) {
        let mut counts = Vec::with_capacity(tile_order.len());
        let mut clumps = Vec::new();
        for &tile in tile_order {
            let [s, n] = plan.tile_triangles[tile as usize];
            let before = clumps.len();
            for t in &plan.triangles[s as usize..(s + n) as usize] {
                for k in 0..t.count {
                    let (ok, c) = candidate(p, layout, t, k);
                    if ok {
                        clumps.push(c);
                    }
                }
            }
            counts.push((clumps.len() - before) as u32);
        }
        (counts, clumps)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The clump frame at a corner is that corner's normal; between them
    /// the interpolation, normalized; the tangent is always perpendicular
    /// to it and falls back to world x (or z) where the map tangent is the
    /// normal itself.
    #[test]
    fn surface_frame_interpolates_corner_normals_and_keeps_the_tangent_on_the_surface() {
        let (na, nb, nc) = (
            Vec3::Y,
            Vec3::new(1.0, 1.0, 0.0).normalize(),
            Vec3::new(0.0, 1.0, 1.0).normalize(),
        );
        let t = MeshTriangle {
            normal_a: na.to_array(),
            normal_b: nb.to_array(),
            normal_c: nc.to_array(),
            tangent: [1.0, 0.0, 0.0],
            ..Default::default()
        };
        for (w, want) in [(Vec2::ZERO, na), (Vec2::X, nb), (Vec2::Y, nc)] {
            assert!(cpu::surface_frame(&t, w).0.abs_diff_eq(want, 1e-6), "{w}");
        }
        let (n, tangent) = cpu::surface_frame(&t, Vec2::new(0.25, 0.5));
        let want = (na * 0.25 + nb * 0.25 + nc * 0.5).normalize();
        assert!(n.abs_diff_eq(want, 1e-6) && (tangent.length() - 1.0).abs() < 1e-6);
        assert!(tangent.dot(n).abs() < 1e-6 && tangent.x > 0.8, "{tangent}");
        let along = MeshTriangle {
            tangent: [0.0, 1.0, 0.0],
            ..t
        };
        let (n, tangent) = cpu::surface_frame(&along, Vec2::ZERO);
        assert_eq!((n, tangent), (Vec3::Y, surface_tangent(Vec3::Y)));
    }

    /// Every sub-triangle's centroid lies in it, and the 16 split the
    /// triangle evenly.
    #[test]
    fn sub_triangles_hold_their_centroids_and_split_evenly() {
        for k in 0..16 {
            let w = sub_triangle_centroid(k) * BARY_STEPS as f32;
            assert_eq!(sub_triangle(w.x as u32, w.y as u32), k, "centroid {w}");
        }
        let mut count = [0u32; 16];
        for u in (0..BARY_STEPS).step_by(7) {
            for v in (0..BARY_STEPS - u).step_by(7) {
                count[sub_triangle(u, v) as usize] += 1;
            }
        }
        let mean = count.iter().sum::<u32>() as f32 / 16.0;
        assert!(count.iter().all(|&c| (c as f32 / mean - 1.0).abs() < 0.03), "{count:?}");
    }
}
