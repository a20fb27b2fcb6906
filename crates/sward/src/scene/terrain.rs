//! The terrain: a heightfield over a rectangle of the ground plane (x, z), y up.

use crate::base::geom::Aabb;
use crate::scene::{image_io, noise};
use crate::{Error, Result};
use glam::{UVec2, Vec2, Vec3};
use std::ops::Range;
use std::path::Path;

/// A regular grid of heights. Sample (0, 0) lies at `origin`, sample
/// (res.0 - 1, res.1 - 1) at `origin + size`.
#[derive(Clone, Debug, PartialEq)]
pub struct Terrain {
    /// World position (x, z) of the first sample.
    pub origin: Vec2,
    /// Extent (x, z) in metres.
    pub size: Vec2,
    /// Samples along x and z (each at least 2).
    pub resolution: (u32, u32),
    /// Heights in metres, row-major (z rows of x samples).
    pub heights: Vec<f32>,
}

/// One vertex of the terrain mesh. Mirrors `VsIn` in `shaders/terrain.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct TerrainVertex {
    /// World position.
    pub position: [f32; 3],
    /// Unit normal.
    pub normal: [f32; 3],
    /// Extent-map value here (ground is greener under grass).
    pub extent: f32,
}

impl TerrainVertex {
    /// Halfway between `a` and `b`: on the straight edge between them.
    fn midpoint(a: &Self, b: &Self) -> Self {
        let mid = |x: [f32; 3], y: [f32; 3]| (Vec3::from(x) + Vec3::from(y)) * 0.5;
        Self {
            position: mid(a.position, b.position).to_array(),
            normal: mid(a.normal, b.normal).normalize_or(Vec3::Y).to_array(),
            extent: (a.extent + b.extent) * 0.5,
        }
    }
}

fn check_size(size: Vec2) -> Result<()> {
    if !size.is_finite() || size.min_element() <= 0.0 {
        return Err(Error::invalid(
            "terrain size",
            format!("{size:?} must be finite and > 0"),
        ));
    }
    Ok(())
}

impl Terrain {
    /// Builds a terrain from heights, checking sizes and values.
    pub fn from_heights(origin: Vec2, size: Vec2, resolution: (u32, u32), heights: Vec<f32>) -> Result<Self> {
        check_size(size)?;
        if !origin.is_finite() {
            return Err(Error::invalid("terrain origin", format!("{origin:?} is not finite")));
        }
        if resolution.0 < 2 || resolution.1 < 2 {
            return Err(Error::invalid(
                "terrain resolution",
                format!("{resolution:?}: needs at least 2 x 2 samples"),
            ));
        }
        if heights.len() != (resolution.0 * resolution.1) as usize {
            return Err(Error::invalid(
                "terrain heights",
                format!("{} values for a {resolution:?} grid", heights.len()),
            ));
        }
        if let Some(i) = heights.iter().position(|h| !h.is_finite()) {
            return Err(Error::invalid("terrain heights", format!("value {i} is not finite")));
        }
        Ok(Self {
            origin,
            size,
            resolution,
            heights,
        })
    }

    /// Flat ground at height 0 (tests).
    pub fn flat(size: Vec2) -> Result<Self> {
        Self::from_heights(-size / 2.0, size, (2, 2), vec![0.0; 4])
    }

    /// The default procedural terrain: rolling hills of amplitude `height`.
    pub fn rolling_hills(size: Vec2, height: f32, resolution: u32, seed: u32) -> Result<Self> {
        check_size(size)?;
        let res = resolution.max(2);
        let mut heights = Vec::with_capacity((res * res) as usize);
        for j in 0..res {
            for i in 0..res {
                let u = Vec2::new(i as f32, j as f32) / (res - 1) as f32;
                let p = u * size / 24.0;
                let n = noise::fbm(p, 4, seed) - 0.5;
                let swell = (u.x * 3.1 + 0.4).sin() * (u.y * 2.3 + 1.1).cos() * 0.35;
                heights.push(height * (n * 1.6 + swell));
            }
        }
        Self::from_heights(-size / 2.0, size, (res, res), heights)
    }

    /// Loads a grayscale PNG (8 or 16 bit) as a heightfield: black is height
    /// 0, white is `height_scale` metres, over a rectangle of `size` metres
    /// centred on the origin.
    pub fn from_png(path: &Path, size: Vec2, height_scale: f32) -> Result<Self> {
        if !height_scale.is_finite() {
            return Err(Error::invalid(
                "terrain height scale",
                format!("{height_scale} is not finite"),
            ));
        }
        let img = image_io::read_png(path)?;
        if img.width < 2 || img.height < 2 {
            return Err(Error::Image {
                path: path.to_path_buf(),
                reason: format!(
                    "{}x{} is too small for a heightfield (at least 2x2)",
                    img.width, img.height
                ),
            });
        }
        let heights = (0..img.height)
            .flat_map(|y| (0..img.width).map(move |x| (x, y)))
            .map(|(x, y)| img.gray(x, y) * height_scale)
            .collect();
        Self::from_heights(-size / 2.0, size, (img.width, img.height), heights)
    }

    fn sample(&self, i: u32, j: u32) -> f32 {
        self.heights[(j * self.resolution.0 + i) as usize]
    }

    /// Bilinear height at ground position `p`, clamped to the terrain.
    /// Same arithmetic as `terrain_height` in `shaders/generate.wgsl`.
    pub fn height(&self, p: Vec2) -> f32 {
        let res = Vec2::new(self.resolution.0 as f32, self.resolution.1 as f32);
        let uv = ((p - self.origin) / self.size).clamp(Vec2::ZERO, Vec2::ONE) * (res - 1.0);
        let i = (uv.x.floor() as u32).min(self.resolution.0 - 2);
        let j = (uv.y.floor() as u32).min(self.resolution.1 - 2);
        let f = uv - Vec2::new(i as f32, j as f32);
        let h0 = lerp(self.sample(i, j), self.sample(i + 1, j), f.x);
        let h1 = lerp(self.sample(i, j + 1), self.sample(i + 1, j + 1), f.x);
        lerp(h0, h1, f.y)
    }

    /// Unit normal at ground position `p` (central differences).
    pub fn normal(&self, p: Vec2) -> Vec3 {
        let e = self.cell_size() * 0.5;
        let dx = self.height(p + Vec2::new(e.x, 0.0)) - self.height(p - Vec2::new(e.x, 0.0));
        let dz = self.height(p + Vec2::new(0.0, e.y)) - self.height(p - Vec2::new(0.0, e.y));
        Vec3::new(-dx / (2.0 * e.x), 1.0, -dz / (2.0 * e.y)).normalize()
    }

    /// Distance between samples (x, z).
    pub fn cell_size(&self) -> Vec2 {
        self.size / Vec2::new((self.resolution.0 - 1) as f32, (self.resolution.1 - 1) as f32)
    }

    /// Lowest and highest height over the rectangle `[lo, hi]`. Exact for
    /// the bilinear surface: on each piece of the rectangle cut by the sample
    /// grid the surface is one bilinear patch, whose extremes are its corners.
    pub fn height_range(&self, lo: Vec2, hi: Vec2) -> (f32, f32) {
        let cell = self.cell_size();
        let cuts = |lo: f32, hi: f32, origin: f32, step: f32| -> Vec<f32> {
            let mut v = vec![lo, hi];
            let mut k = ((lo - origin) / step).ceil();
            while origin + k * step < hi {
                v.push(origin + k * step);
                k += 1.0;
            }
            v
        };
        let xs = cuts(lo.x, hi.x, self.origin.x, cell.x);
        let zs = cuts(lo.y, hi.y, self.origin.y, cell.y);
        let (mut min, mut max) = (f32::INFINITY, f32::NEG_INFINITY);
        for &z in &zs {
            for &x in &xs {
                let h = self.height(Vec2::new(x, z));
                min = min.min(h);
                max = max.max(h);
            }
        }
        (min, max)
    }

    /// A triangle mesh of the heightfield with at most `max_quads` quads per
    /// side; `extent` gives the extent-map value at a ground position.
    pub fn mesh(&self, max_quads: u32, extent: impl Fn(Vec2) -> f32) -> (Vec<TerrainVertex>, Vec<u32>) {
        let nx = (self.resolution.0 - 1).min(max_quads).max(1);
        let nz = (self.resolution.1 - 1).min(max_quads).max(1);
        let mut vertices = Vec::with_capacity(((nx + 1) * (nz + 1)) as usize);
        for j in 0..=nz {
            for i in 0..=nx {
                let p = self.origin + self.size * Vec2::new(i as f32 / nx as f32, j as f32 / nz as f32);
                vertices.push(TerrainVertex {
                    position: [p.x, self.height(p), p.y],
                    normal: self.normal(p).to_array(),
                    extent: extent(p),
                });
            }
        }
        let mut indices = Vec::with_capacity((nx * nz * 6) as usize);
        for j in 0..nz {
            for i in 0..nx {
                let a = j * (nx + 1) + i;
                let b = a + nx + 1;
                indices.extend_from_slice(&[a, b, a + 1, a + 1, b, b + 1]);
            }
        }
        (vertices, indices)
    }
}

impl Terrain {
    /// A square patch of `quads` x `quads` quads about the eye, for a
    /// renderer that draws the ground near the eye finer than a
    /// whole-terrain mesh can; its lower corner at sample `corner` (clamped
    /// to the terrain). Drawn in nested square rings (a geometry clipmap):
    /// the innermost, `fine` samples either side of the patch's centre, at
    /// the heightfield's own spacing; each ring around it twice as wide at
    /// twice the spacing, the last one the patch's border. A `fine` of at
    /// least half of `quads` gives one ring: the heightfield's spacing
    /// everywhere. A ring's border samples between those of the coarser
    /// ring outside it lie on the coarser ring's edges, so the rings meet
    /// without cracks. A skirt hangs `skirt` metres down from the patch's
    /// border, so a coarser mesh around it leaves no crack.
    pub fn mesh_patch(
        &self,
        corner: glam::UVec2,
        quads: u32,
        fine: u32,
        skirt: f32,
        extent: impl Fn(Vec2) -> f32,
    ) -> PatchMesh {
        let max = glam::UVec2::new(self.resolution.0 - 1, self.resolution.1 - 1);
        let rings = PatchRings::new(quads.min(max.min_element()).max(1), fine);
        let n = glam::UVec2::splat(rings.side).min(max);
        let corner = corner.min(max - n);
        let cell = self.cell_size();
        let at = |i: u32, j: u32| self.origin + (corner + glam::UVec2::new(i, j)).as_vec2() * cell;
        let vertex = |i: u32, j: u32, drop: f32| {
            let p = at(i, j);
            TerrainVertex {
                position: [p.x, self.height(p) - drop, p.y],
                normal: self.normal(p).to_array(),
                extent: extent(p),
            }
        };
        let mut vertices = Vec::new();
        let mut indices = Vec::new();
        let mut chunks = Vec::new();
        let mut inner: Option<(u32, u32)> = None;
        let mut outer = 0;
        let mut fine_indices = 0;
        for (k, &(lo, hi)) in rings.squares.iter().enumerate() {
            let step = 1 << k;
            let w = (hi - lo) / step;
            let base = vertices.len() as u32;
            let id = |i: u32, j: u32| base + j * (w + 1) + i;
            for j in 0..=w {
                for i in 0..=w {
                    vertices.push(vertex(lo + i * step, lo + j * step, 0.0));
                }
            }
            if k + 1 < rings.squares.len() {
                // Samples between the coarser ring's: onto its edges.
                for e in (1..w).step_by(2) {
                    for (m, a, b) in [
                        (id(e, 0), id(e - 1, 0), id(e + 1, 0)),
                        (id(e, w), id(e - 1, w), id(e + 1, w)),
                        (id(0, e), id(0, e - 1), id(0, e + 1)),
                        (id(w, e), id(w, e - 1), id(w, e + 1)),
                    ] {
                        let mid = TerrainVertex::midpoint(&vertices[a as usize], &vertices[b as usize]);
                        vertices[m as usize] = mid;
                    }
                }
            }
            let keep = |i: u32, j: u32| {
                let (x, z) = (lo + i * step, lo + j * step);
                let inside = |(a, b): (u32, u32)| x >= a && z >= a && x + step <= b && z + step <= b;
                !inner.is_some_and(inside)
            };
            let grid = GridChunks {
                quads: UVec2::splat(w),
                first: base,
                ring: k as u32,
            };
            grid.emit(&vertices, keep, &mut indices, &mut chunks);
            if k == 0 {
                fine_indices = indices.len() as u32;
            }
            inner = Some((lo, hi));
            outer = base;
        }
        // The border of the outer ring, once around, and a dropped copy of it.
        let (lo, hi) = *rings.squares.last().expect("at least one ring");
        let step = 1 << (rings.squares.len() - 1);
        let w = (hi - lo) / step;
        let mut ring: Vec<(u32, u32)> = (0..w).map(|i| (i, 0)).collect();
        ring.extend((0..w).map(|j| (w, j)));
        ring.extend((1..=w).rev().map(|i| (i, w)));
        ring.extend((1..=w).rev().map(|j| (0, j)));
        let first = vertices.len() as u32;
        for &(i, j) in &ring {
            vertices.push(vertex(lo + i * step, lo + j * step, skirt));
        }
        let k = ring.len() as u32;
        let skirt_from = indices.len() as u32;
        for r in 0..k {
            let (i0, j0) = ring[r as usize];
            let (i1, j1) = ring[((r + 1) % k) as usize];
            let (a, b) = (outer + j0 * (w + 1) + i0, outer + j1 * (w + 1) + i1);
            let (c, d) = (first + r, first + (r + 1) % k);
            indices.extend_from_slice(&[a, c, b, b, c, d]);
        }
        let rim: Vec<Vec3> = vertices[outer as usize..]
            .iter()
            .map(|v| Vec3::from(v.position))
            .collect();
        chunks.push(MeshChunk {
            indices: skirt_from..indices.len() as u32,
            bounds: Aabb::of_points(&rim),
            ring: rings.squares.len() as u32,
        });
        PatchMesh {
            vertices,
            indices,
            rect: (at(0, 0), at(n.x, n.y)),
            fine_indices,
            chunks,
        }
    }
}

/// A detail patch ([`Terrain::mesh_patch`]).
pub struct PatchMesh {
    /// Its vertices: each ring's grid, then the skirt's.
    pub vertices: Vec<TerrainVertex>,
    /// Its triangles: the finest ring's first.
    pub indices: Vec<u32>,
    /// Its ground rectangle (lower corner, upper corner).
    pub rect: (Vec2, Vec2),
    /// Indices of the finest ring (the first ones).
    pub fine_indices: u32,
    /// Its triangles in runs of at most [`CHUNK_QUADS`]² quads, ring by
    /// ring (the skirt last, as ring "rings + 1"), for frustum culling.
    pub chunks: Vec<MeshChunk>,
}

/// Quads per side of a [`MeshChunk`]: a square of the terrain that a
/// renderer culls against the view frustum as a whole. Flying over a 4 km
/// world, about a quarter of the patch about the eye is in view.
pub const CHUNK_QUADS: u32 = 32;

/// A run of a terrain mesh's indices that covers one square of at most
/// [`CHUNK_QUADS`]² quads, and the box around its vertices.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshChunk {
    /// Its indices in the mesh's index list.
    pub indices: Range<u32>,
    /// Box around its triangles.
    pub bounds: Aabb,
    /// The ring of a detail patch it belongs to (0: the finest); 0 in a
    /// whole-terrain mesh.
    pub ring: u32,
}

/// A row-major grid of `quads` quads whose vertex (i, j) is
/// `first + j * (quads.x + 1) + i`, emitted chunk by chunk.
pub(crate) struct GridChunks {
    pub quads: UVec2,
    pub first: u32,
    pub ring: u32,
}

impl GridChunks {
    /// Appends the triangles of the quads that `keep` (by quad (i, j)) to
    /// `indices`, in runs of a chunk each, and the chunks to `chunks`.
    pub fn emit(
        &self,
        vertices: &[TerrainVertex],
        keep: impl Fn(u32, u32) -> bool,
        indices: &mut Vec<u32>,
        chunks: &mut Vec<MeshChunk>,
    ) {
        let n = self.quads;
        let row = n.x + 1;
        let y = |v: u32| vertices[v as usize].position[1];
        for cj in (0..n.y).step_by(CHUNK_QUADS as usize) {
            for ci in (0..n.x).step_by(CHUNK_QUADS as usize) {
                let start = indices.len() as u32;
                let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
                for j in cj..(cj + CHUNK_QUADS).min(n.y) {
                    for i in ci..(ci + CHUNK_QUADS).min(n.x) {
                        if !keep(i, j) {
                            continue;
                        }
                        let a = self.first + j * row + i;
                        let b = a + row;
                        indices.extend_from_slice(&[a, b, a + 1, a + 1, b, b + 1]);
                        for v in [a, a + 1, b, b + 1] {
                            lo = lo.min(y(v));
                            hi = hi.max(y(v));
                        }
                    }
                }
                if indices.len() as u32 == start {
                    continue;
                }
                let corner = |i: u32, j: u32| {
                    let i = (i.min(n.x) + j.min(n.y) * row) + self.first;
                    Vec3::from(vertices[i as usize].position)
                };
                let (c0, c1) = (corner(ci, cj), corner(ci + CHUNK_QUADS, cj + CHUNK_QUADS));
                chunks.push(MeshChunk {
                    indices: start..indices.len() as u32,
                    bounds: Aabb {
                        min: Vec3::new(c0.x.min(c1.x), lo, c0.z.min(c1.z)),
                        max: Vec3::new(c0.x.max(c1.x), hi, c0.z.max(c1.z)),
                    },
                    ring: self.ring,
                });
            }
        }
    }
}

/// The rings of a detail patch ([`Terrain::mesh_patch`]): squares in
/// samples from the patch's lower corner, ring `k` at a spacing of `2^k`
/// samples (the last is the whole patch).
struct PatchRings {
    /// Samples per side of the patch.
    side: u32,
    /// Ring `k`'s square (low, high), the same on both axes.
    squares: Vec<(u32, u32)>,
}

impl PatchRings {
    fn new(side: u32, fine: u32) -> Self {
        let fine = fine.max(1).next_multiple_of(2);
        // As many rings as double before reaching the border, and a side
        // that every ring's spacing divides (centre on the coarsest grid).
        let mut levels = 1;
        while fine << (levels - 1) < side / 2 {
            levels += 1;
        }
        loop {
            let side = if levels == 1 { side } else { side >> levels << levels };
            let c = side / 2;
            if levels == 1 || (fine << (levels - 2)) < c {
                let mut squares: Vec<(u32, u32)> =
                    (0..levels - 1).map(|k| (c - (fine << k), c + (fine << k))).collect();
                squares.push((0, side));
                return Self { side, squares };
            }
            levels -= 1;
        }
    }
}

fn lerp(a: f32, b: f32, t: f32) -> f32 {
    a + (b - a) * t
}
