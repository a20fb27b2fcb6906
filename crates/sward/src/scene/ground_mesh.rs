//! A ground mesh: the triangle mesh grass grows on in place of the heightfield.

use crate::base::geom::Aabb;
use crate::error::{Error, Result};
use crate::scene::cap_sums::CapSums;
use glam::{Vec2, Vec3};
use std::collections::hash_map::Entry;
use std::collections::HashMap;
use std::f32::consts::{PI, TAU};
use std::path::Path;

/// Smallest triangle area (m²) grass can be spread over; below it the normal is noise.
const MIN_AREA: f64 = 1e-10;

/// How the layout maps (extent, direction, messiness) are read on a ground mesh.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum LayoutMapping {
    /// Through the mesh's texture coordinates as stored in [`GroundMesh::uvs`]:
    /// (0, 0) is the map's first texel (top-left of the image), u runs along a
    /// row and v down the rows. OBJ's `vt` v points up, so the loader stores 1 - v.
    Uv,
    /// Through the texture coordinates as [`LayoutMapping::Uv`], the maps
    /// repeating every unit of u and v (a terrain mesh whose uvs tile a
    /// texture many times); `Uv` clamps to the maps' edge.
    UvRepeat,
    /// Projected from above: the map spans the mesh's bounding rectangle in x and z
    /// (u along +x, v along +z).
    #[default]
    WorldXz,
}

impl LayoutMapping {
    /// Whether the maps are read through the mesh's texture coordinates.
    pub fn through_uvs(self) -> bool {
        matches!(self, Self::Uv | Self::UvRepeat)
    }

    /// Its name in a scene file (`[terrain] mapping`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Uv => "uv",
            Self::UvRepeat => "uv-repeat",
            Self::WorldXz => "world-xz",
        }
    }
}

/// A triangle mesh grass grows on.
#[derive(Clone, Debug, PartialEq)]
pub struct GroundMesh {
    /// Names the mesh in errors: the file path or a built-in name.
    pub name: String,
    /// Vertex positions (m).
    pub positions: Vec<Vec3>,
    /// One map coordinate per position when present, with (0, 0) at the map's
    /// first texel row and column (see [`LayoutMapping::Uv`]).
    pub uvs: Option<Vec<Vec2>>,
    /// One unit normal per position when present (a file's OBJ `vn` or
    /// glTF `NORMAL`, [`GroundMesh::with_normals`], or
    /// [`GroundMesh::with_corner_normals`]): clumps stand along it,
    /// interpolated over each triangle (given normals make the ground's
    /// smooth angle moot). `None`: computed from the faces
    /// ([`GroundMesh::corner_normals`]).
    pub normals: Option<Vec<Vec3>>,
    /// Triangles, three indices each, counter-clockwise seen from the side grass
    /// grows on: the front normal is `(b - a) × (c - a)` normalized.
    pub indices: Vec<u32>,
}

/// `(x, y, z)` with the shortest round-tripping digits, for messages.
fn fmt3(p: Vec3) -> String {
    format!("({}, {}, {})", p.x, p.y, p.z)
}

impl GroundMesh {
    /// Checks the mesh can be grown on and builds it; errors name the first
    /// vertex or triangle that is wrong.
    pub fn new(name: &str, positions: Vec<Vec3>, uvs: Option<Vec<Vec2>>, indices: Vec<u32>) -> Result<Self> {
        let mesh = Self {
            name: name.to_string(),
            positions,
            uvs,
            normals: None,
            indices,
        };
        mesh.validate()?;
        Ok(mesh)
    }

    /// The mesh with one unit normal per position (a file's), checked.
    pub fn with_normals(self, normals: Vec<Vec3>) -> Result<Self> {
        let mesh = Self {
            normals: Some(normals),
            ..self
        };
        mesh.validate()?;
        Ok(mesh)
    }

    /// The checks of [`GroundMesh::new`], for a mesh whose fields were
    /// changed since (given [`GroundMesh::normals`] among them).
    pub fn validate(&self) -> Result<()> {
        self.check().map_err(|reason| Error::InvalidGroundMesh {
            mesh: self.name.clone(),
            reason,
        })
    }

    fn check(&self) -> std::result::Result<(), String> {
        self.check_counts()?;
        self.check_vertices()?;
        self.check_indices()?;
        (0..self.triangle_count()).try_for_each(|t| self.check_triangle(t))
    }

    fn check_counts(&self) -> std::result::Result<(), String> {
        let n = self.indices.len();
        if n == 0 {
            return Err("has no triangles".into());
        }
        if !n.is_multiple_of(3) {
            return Err(format!("index count {n} is not a multiple of 3"));
        }
        if n / 3 > (u32::MAX / 2) as usize {
            return Err(format!(
                "has {} triangles, more than the {} allowed",
                n / 3,
                u32::MAX / 2
            ));
        }
        match (&self.uvs, &self.normals) {
            (Some(uv), _) if uv.len() != self.positions.len() => Err(format!(
                "has {} texture coordinates for {} vertices (needs one per vertex)",
                uv.len(),
                self.positions.len()
            )),
            (_, Some(n)) if n.len() != self.positions.len() => Err(format!(
                "has {} normals for {} vertices (needs one per vertex)",
                n.len(),
                self.positions.len()
            )),
            _ => Ok(()),
        }
    }

    fn check_vertices(&self) -> std::result::Result<(), String> {
        if let Some(i) = self.positions.iter().position(|p| !p.is_finite()) {
            return Err(format!("vertex {i} is not finite: {}", fmt3(self.positions[i])));
        }
        let normals = self.normals.as_deref().unwrap_or(&[]);
        if let Some(i) = normals
            .iter()
            .position(|n| !(n.is_finite() && (n.length() - 1.0).abs() < 1e-3))
        {
            return Err(format!(
                "normal of vertex {i} is not a finite unit vector: {}",
                fmt3(normals[i])
            ));
        }
        let uvs = self.uvs.as_deref().unwrap_or(&[]);
        match uvs.iter().position(|uv| !uv.is_finite()) {
            Some(i) => Err(format!(
                "texture coordinate of vertex {i} is not finite: ({}, {})",
                uvs[i].x, uvs[i].y
            )),
            None => Ok(()),
        }
    }

    fn check_indices(&self) -> std::result::Result<(), String> {
        let n = self.positions.len();
        match self.indices.iter().position(|&i| i as usize >= n) {
            Some(k) => Err(format!(
                "triangle {} uses vertex {}, out of range ({n} vertices)",
                k / 3,
                self.indices[k]
            )),
            None => Ok(()),
        }
    }

    fn check_triangle(&self, t: usize) -> std::result::Result<(), String> {
        let [a, b, c] = self.triangle(t);
        // In f64 so that huge but finite coordinates do not overflow the test itself.
        let (da, db, dc) = (a.as_dvec3(), b.as_dvec3(), c.as_dvec3());
        let area = 0.5 * (db - da).cross(dc - da).length();
        let corners = format!("{}, {}, {}", fmt3(a), fmt3(b), fmt3(c));
        if area < MIN_AREA {
            return Err(format!("triangle {t} is degenerate (area {area} m²): {corners}"));
        }
        if !self.normal(t).is_finite() {
            return Err(format!("triangle {t} has a non-finite normal: {corners}"));
        }
        Ok(())
    }

    /// Loads a mesh file by its extension: Wavefront OBJ (`.obj`, see
    /// [`GroundMesh::parse_obj`]) or glTF 2.0 (`.gltf`, `.glb`: every
    /// triangle primitive of the default scene, placed by its nodes).
    pub fn from_file(path: &Path) -> Result<Self> {
        let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("obj") => Self::from_obj(path),
            Some("gltf" | "glb") => super::gltf_ground::load(path),
            _ => Err(Error::InvalidGroundMesh {
                mesh: path.display().to_string(),
                reason: "unknown format: use a .obj, .gltf or .glb file".into(),
            }),
        }
    }

    /// Loads a Wavefront OBJ file like [`GroundMesh::parse_obj`].
    pub fn from_obj(path: &Path) -> Result<Self> {
        let text = crate::error::read_text(path)?;
        Self::parse_obj(&text, &path.display().to_string())
    }

    /// Parses Wavefront OBJ text: `v`, `vt`, `vn` and `f` lines (corners `v`,
    /// `v/vt`, `v//vn`, `v/vt/vn`, negative indices relative); polygons are
    /// fanned, other lines ignored. Each distinct (v, vt, vn) triple becomes
    /// one vertex, and `vt` is stored as (u, 1 - v) so (0, 0) is the map's
    /// top-left texel. The `vn` normals are kept when every corner has one.
    /// `name` names the mesh in errors.
    pub fn parse_obj(text: &str, name: &str) -> Result<Self> {
        let mut obj = ObjReader::default();
        for (n, line) in text.lines().enumerate() {
            obj.line_number = n + 1;
            obj.line(line).map_err(|what| Error::InvalidGroundMesh {
                mesh: name.to_string(),
                reason: format!("line {}: {what}", n + 1),
            })?;
        }
        let uvs = (obj.has_vt == Some(true)).then_some(obj.out_uvs);
        let mesh = Self::new(name, obj.out_positions, uvs, obj.indices)?;
        match (obj.normal_fault, obj.any_vn) {
            (None, true) => mesh.with_normals(obj.out_normals),
            (Some(fault), _) => {
                log::warn!("ground mesh {name}: its vn normals are not used ({fault}); they come from the faces");
                Ok(mesh)
            }
            (None, false) => Ok(mesh),
        }
    }

    /// Checks the mesh carries what `mapping` reads.
    pub fn validate_mapping(&self, mapping: LayoutMapping) -> Result<()> {
        if mapping.through_uvs() && self.uvs.is_none() {
            return Err(Error::InvalidGroundMesh {
                mesh: self.name.clone(),
                reason: format!(
                    "has no texture coordinates (vt), which mapping = \"{}\" needs; \
                     use mapping = \"world-xz\" or add them",
                    mapping.name()
                ),
            });
        }
        Ok(())
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Corners of triangle `t`, in winding order.
    pub fn triangle(&self, t: usize) -> [Vec3; 3] {
        let i = &self.indices[3 * t..3 * t + 3];
        [0, 1, 2].map(|k| self.positions[i[k] as usize])
    }

    /// Unit front normal of triangle `t`: `(b - a) × (c - a)` normalized.
    pub fn normal(&self, t: usize) -> Vec3 {
        let [a, b, c] = self.triangle(t);
        (b - a).cross(c - a).normalize()
    }

    /// The normal clumps stand along at each corner (one per index): the
    /// given [`GroundMesh::normals`], or else the mean of the normals of
    /// the triangles meeting at the corner's position whose normal lies
    /// within `smooth_angle` degrees of this triangle's, each weighted by
    /// its angle at the corner (so how a face is split into triangles does
    /// not matter). A curved surface (a planet, rolling ground) is smooth
    /// across its facets, while a sharper crease (a roof's ridge, a wall's
    /// foot) keeps each side's own normal; 0 gives the flat normals.
    /// Corners meet by position, so a seam of split vertices (uvs) is
    /// smoothed too. A given normal facing away from its triangle (more
    /// than 90 degrees off: a flipped normal) gives way to the triangle's,
    /// as does a mean facing away (possible past 90 degrees).
    pub fn corner_normals(&self, smooth_angle: f32) -> Vec<Vec3> {
        let flat: Vec<Vec3> = (0..self.triangle_count()).map(|t| self.normal(t)).collect();
        if let Some(n) = &self.normals {
            // `get`: a mesh whose normals were changed unchecked does not panic.
            let given = |(k, &i): (usize, &u32)| match n.get(i as usize) {
                Some(&n) if n.dot(flat[k / 3]) > 0.0 => n,
                _ => flat[k / 3],
            };
            return self.indices.iter().enumerate().map(given).collect();
        }
        if smooth_angle.is_nan() || smooth_angle <= 0.0 {
            return (0..self.indices.len()).map(|k| flat[k / 3]).collect();
        }
        // -0.0 + 0.0 is +0.0: both zeros are one position.
        let key = |i: u32| (self.positions[i as usize] + Vec3::ZERO).to_array().map(f32::to_bits);
        // The faces at a position, those of one facing (to 1e-5) summed: a
        // corner then tests each facing once, so a fan of thousands of
        // coplanar triangles about one vertex costs as much as one; many
        // distinct facings (a cone's apex) are summed by a tree (CapSums).
        let facing = |n: Vec3| (n * 65536.0).round().as_ivec3().to_array();
        let mut meeting: HashMap<[u32; 3], Vec<(Vec3, Vec3)>> = HashMap::new();
        let mut slot: HashMap<([u32; 3], [i32; 3]), usize> = HashMap::new();
        for (k, &i) in self.indices.iter().enumerate() {
            let (n, w) = (flat[k / 3], flat[k / 3] * self.corner_angle(k));
            let faces = meeting.entry(key(i)).or_default();
            match slot.entry((key(i), facing(n))) {
                Entry::Occupied(f) => faces[*f.get()].1 += w,
                Entry::Vacant(f) => {
                    f.insert(faces.len());
                    faces.push((n, w));
                }
            }
        }
        let cos = smooth_angle.min(180.0).to_radians().cos() - 1e-6;
        let meeting: HashMap<[u32; 3], CapSums> = meeting
            .into_iter()
            .map(|(at, faces)| (at, CapSums::new(faces)))
            .collect();
        self.indices
            .iter()
            .enumerate()
            .map(|(k, &i)| {
                let own = flat[k / 3];
                let sum = meeting[&key(i)].sum(own, cos);
                // Past 90 degrees the mean may face away (a thin wedge's edge).
                if sum.dot(own) > 1e-6 {
                    sum.normalize()
                } else {
                    own
                }
            })
            .collect()
    }

    /// The angle (radians) of corner `k` (an index into `indices`) in its triangle.
    fn corner_angle(&self, k: usize) -> f32 {
        let [a, b, c] = self.triangle(k / 3);
        let (p, q, r) = match k % 3 {
            0 => (a, b, c),
            1 => (b, c, a),
            _ => (c, a, b),
        };
        // atan2, not acos of the cosine: a thin triangle's angle of 1e-4
        // rad is lost in f32's acos near 1 (the weights of a fine fan's apex
        // would be noise and its mean normal tilted).
        let (u, v) = (q - p, r - p);
        u.cross(v).length().atan2(u.dot(v))
    }

    /// The mesh with one vertex per corner, each with its
    /// [`GroundMesh::corner_normals`] as [`GroundMesh::normals`].
    pub fn with_corner_normals(&self, smooth_angle: f32) -> Self {
        let corner = |i: &u32| self.positions[*i as usize];
        Self {
            name: self.name.clone(),
            positions: self.indices.iter().map(corner).collect(),
            uvs: self
                .uvs
                .as_ref()
                .map(|uv| self.indices.iter().map(|&i| uv[i as usize]).collect()),
            normals: Some(self.corner_normals(smooth_angle)),
            indices: (0..self.indices.len() as u32).collect(),
        }
    }

    /// Area of triangle `t` (m²).
    pub fn area(&self, t: usize) -> f32 {
        let [a, b, c] = self.triangle(t);
        0.5 * (b - a).cross(c - a).length()
    }

    /// Sum of the triangle areas (m²), summed in f64 so large meshes keep precision.
    pub fn total_area(&self) -> f64 {
        (0..self.triangle_count())
            .map(|t| {
                let [a, b, c] = self.triangle(t).map(Vec3::as_dvec3);
                0.5 * (b - a).cross(c - a).length()
            })
            .sum()
    }

    /// Bounding box of all vertices.
    pub fn bounds(&self) -> Aabb {
        Aabb::of_points(&self.positions)
    }

    /// The mesh seen from above as a heightfield: at each sample, the
    /// highest point of the mesh over it, or the mesh's lowest height where
    /// none lies over it. Samples every `cell` metres (coarser where the
    /// mesh is wider than 2,048 cells) over its x-z bounds, a cell beyond on
    /// each side, so past them [`crate::scene::Terrain::height`]'s clamp reads the low
    /// ground. Where colliders, cameras and statics rest on a ground mesh.
    pub fn top_surface(&self, cell: f32) -> Result<crate::scene::Terrain> {
        let b = self.bounds();
        let (lo, hi) = (Vec2::new(b.min.x, b.min.z), Vec2::new(b.max.x, b.max.z));
        let cell = cell.max((hi - lo).max_element() / 2048.0).max(1e-3);
        let origin = lo - cell;
        let n = ((hi - lo) / cell).ceil().as_uvec2() + 3;
        let mut heights = vec![f32::NEG_INFINITY; (n.x * n.y) as usize];
        for t in 0..self.triangle_count() {
            let [a, b2, c] = self.triangle(t).map(|v| (Vec2::new(v.x, v.z), v.y));
            let (e1, e2) = (b2.0 - a.0, c.0 - a.0);
            let det = e1.perp_dot(e2);
            if det.abs() < 1e-9 {
                continue; // edge-on from above (a wall): the faces beside it cover it
            }
            let tmin = ((a.0.min(b2.0).min(c.0) - origin) / cell)
                .ceil()
                .max(Vec2::ZERO)
                .as_uvec2();
            let tmax = ((a.0.max(b2.0).max(c.0) - origin) / cell).floor().as_uvec2().min(n - 1);
            for j in tmin.y..=tmax.y {
                for i in tmin.x..=tmax.x {
                    let d = origin + Vec2::new(i as f32, j as f32) * cell - a.0;
                    let (u, v) = (d.perp_dot(e2) / det, e1.perp_dot(d) / det);
                    if u >= -1e-5 && v >= -1e-5 && u + v <= 1.0 + 1e-5 {
                        let y = a.1 + (b2.1 - a.1) * u + (c.1 - a.1) * v;
                        let h = &mut heights[(j * n.x + i) as usize];
                        *h = h.max(y);
                    }
                }
            }
        }
        for h in &mut heights {
            if !h.is_finite() {
                *h = b.min.y;
            }
        }
        let size = (n - 1).as_vec2() * cell;
        crate::scene::Terrain::from_heights(origin, size, (n.x, n.y), heights)
    }

    /// Layout-map coordinate (nominally in [0, 1]², not clamped) of the point
    /// with barycentric weights `bary` (of a, b, c) on triangle `t`.
    /// `WorldXz` computes the bounds on every call; loops should use
    /// [`GroundMesh::map_coord_in`] with [`GroundMesh::bounds`] computed once.
    pub fn map_coord(&self, t: usize, bary: Vec3, mapping: LayoutMapping) -> Vec2 {
        let bounds = match mapping {
            LayoutMapping::WorldXz => self.bounds(),
            LayoutMapping::Uv | LayoutMapping::UvRepeat => Aabb::EMPTY,
        };
        self.map_coord_in(t, bary, mapping, &bounds)
    }

    /// [`GroundMesh::map_coord`] with the mesh's bounds given (only `WorldXz` reads them).
    /// `Uv` on a mesh without uvs is a caller bug ([`GroundMesh::validate_mapping`]):
    /// it asserts in debug builds and falls back to `WorldXz` in release.
    pub fn map_coord_in(&self, t: usize, bary: Vec3, mapping: LayoutMapping, bounds: &Aabb) -> Vec2 {
        let i = &self.indices[3 * t..3 * t + 3];
        match (mapping, &self.uvs) {
            (LayoutMapping::Uv | LayoutMapping::UvRepeat, Some(uv)) => {
                uv[i[0] as usize] * bary.x + uv[i[1] as usize] * bary.y + uv[i[2] as usize] * bary.z
            }
            // validate_mapping rejects this; falling back keeps release builds drawing.
            (LayoutMapping::Uv | LayoutMapping::UvRepeat, None) => {
                debug_assert!(false, "mapping = uv on a mesh without uvs");
                self.map_coord_in(t, bary, LayoutMapping::WorldXz, &self.bounds())
            }
            (LayoutMapping::WorldXz, _) => {
                let [a, b, c] = self.triangle(t);
                let p = a * bary.x + b * bary.y + c * bary.z;
                let min = Vec2::new(bounds.min.x, bounds.min.z);
                let ext = Vec2::new(bounds.max.x, bounds.max.z) - min;
                // A mesh flat in x or z (a wall) still gets a defined coordinate.
                let ext = Vec2::select(ext.cmpgt(Vec2::ZERO), ext, Vec2::ONE);
                (Vec2::new(p.x, p.z) - min) / ext
            }
        }
    }

    /// Splits every triangle at the midpoint of its longest edge, recursively,
    /// until no edge is longer than `max_edge` (m). Children of triangle i come
    /// before those of i + 1, winding and normals are kept, uvs (and
    /// [`GroundMesh::normals`], left unnormalized) interpolated;
    /// midpoints are not shared between neighbours. A `max_edge` that is not a
    /// positive number returns a clone.
    pub fn subdivided(&self, max_edge: f32) -> GroundMesh {
        if !(max_edge.is_finite() && max_edge > 0.0) {
            return self.clone();
        }
        let mut out = self.clone();
        out.indices.clear();
        for tri in self.indices.chunks_exact(3) {
            out.split_into(max_edge, [tri[0], tri[1], tri[2]]);
        }
        out
    }

    /// Appends triangle `tri` (indices into `self`), split until short enough.
    fn split_into(&mut self, max_edge: f32, tri: [u32; 3]) {
        let p = tri.map(|i| self.positions[i as usize]);
        let len = [0, 1, 2].map(|k| p[k].distance(p[(k + 1) % 3]));
        // Ties go to the first edge (ab, bc, ca) so the result is deterministic.
        let e = (0..3).fold(0, |m, k| if len[k] > len[m] { k } else { m });
        if len[e] <= max_edge {
            self.indices.extend(tri);
            return;
        }
        let (i, j) = (tri[e], tri[(e + 1) % 3]);
        let m = self.push_midpoint(i, j);
        // Replacing the edge's end, then its start, by m keeps the winding.
        let mut first = tri;
        first[(e + 1) % 3] = m;
        let mut second = tri;
        second[e] = m;
        self.split_into(max_edge, first);
        self.split_into(max_edge, second);
    }

    fn push_midpoint(&mut self, i: u32, j: u32) -> u32 {
        let (i, j) = (i as usize, j as usize);
        let m = self.positions.len() as u32;
        self.positions.push((self.positions[i] + self.positions[j]) * 0.5);
        if let Some(uv) = &mut self.uvs {
            uv.push((uv[i] + uv[j]) * 0.5);
        }
        if let Some(n) = &mut self.normals {
            // Not normalized: interpolating a split triangle's corners then
            // gives the parent's interpolation exactly (the kernel normalizes).
            n.push((n[i] + n[j]) * 0.5);
        }
        m
    }

    /// The mesh moved by `offset`.
    pub fn translated(&self, offset: Vec3) -> Self {
        self.with_positions(|p| p + offset)
    }

    /// The mesh scaled by `s` about the origin; `s` should be positive, since a
    /// negative one turns the front faces inside.
    pub fn scaled(&self, s: f32) -> Self {
        self.with_positions(|p| p * s)
    }

    fn with_positions(&self, f: impl Fn(Vec3) -> Vec3) -> Self {
        Self {
            positions: self.positions.iter().map(|&p| f(p)).collect(),
            ..self.clone()
        }
    }

    /// A sphere: an icosahedron split `subdivisions` times (each triangle into 4,
    /// midpoints pushed onto the sphere), facing outward, with equirectangular
    /// uvs u = atan2(z, x) / τ + 0.5, v = acos(y / r) / π (v = 0 at the north
    /// pole, the map's first row; the seam at -x is not split).
    pub fn icosphere(name: &str, center: Vec3, radius: f32, subdivisions: u32) -> Self {
        let (mut dirs, mut tris) = icosahedron();
        for _ in 0..subdivisions {
            tris = split_sphere(&mut dirs, &tris);
        }
        let uvs = dirs
            .iter()
            .map(|d| Vec2::new(d.z.atan2(d.x) / TAU + 0.5, d.y.clamp(-1.0, 1.0).acos() / PI))
            .collect();
        Self {
            name: name.to_string(),
            positions: dirs.iter().map(|&d| center + d * radius).collect(),
            uvs: Some(uvs),
            normals: None,
            indices: tris.into_iter().flatten().collect(),
        }
    }

    /// A flat grid facing up (+y) at `y = height` over x in [min.x, min.x + size.x]
    /// and z in [min.y, min.y + size.y], `quads` squares per side (at least 1),
    /// with uvs ((x - min.x) / size.x, (z - min.y) / size.y).
    pub fn grid(name: &str, min: Vec2, size: Vec2, height: f32, quads: u32) -> Self {
        let n = quads.max(1);
        let row = n + 1;
        let mut positions = Vec::with_capacity((row * row) as usize);
        let mut uvs = Vec::with_capacity((row * row) as usize);
        for j in 0..row {
            for i in 0..row {
                let uv = Vec2::new(i as f32, j as f32) / n as f32;
                let xz = min + uv * size;
                positions.push(Vec3::new(xz.x, height, xz.y));
                uvs.push(uv);
            }
        }
        let mut indices = Vec::with_capacity((6 * n * n) as usize);
        for j in 0..n {
            for i in 0..n {
                let (a, c) = (j * row + i, j * row + i + 1);
                let (b, d) = (a + row, c + row);
                // (x0,z0), (x0,z1), (x1,z0): (0,0,dz) × (dx,0,0) = (0, dx·dz, 0), up.
                indices.extend([a, b, c, c, b, d]);
            }
        }
        Self {
            name: name.to_string(),
            positions,
            uvs: Some(uvs),
            normals: None,
            indices,
        }
    }

    /// A closed box house: a `size` square centred on `center` (x, z), from
    /// `y = ground` to `ground + wall`; walls face out, the roof up (+y) and the
    /// floor down (-y), so grass grown on front faces lands on the roof, not under
    /// the house. Four vertices per face, no uvs (use `mapping = "world-xz"`).
    pub fn house(name: &str, center: Vec2, ground: f32, size: f32, wall: f32) -> Self {
        let h = size * 0.5;
        let (x0, x1, z0, z1) = (center.x - h, center.x + h, center.y - h, center.y + h);
        let (y0, y1) = (ground, ground + wall);
        let corner = |x, y, z| Vec3::new(x, y, z);
        let faces = [
            (
                [
                    corner(x0, y1, z0),
                    corner(x1, y1, z0),
                    corner(x1, y1, z1),
                    corner(x0, y1, z1),
                ],
                Vec3::Y,
            ),
            (
                [
                    corner(x0, y0, z0),
                    corner(x1, y0, z0),
                    corner(x1, y0, z1),
                    corner(x0, y0, z1),
                ],
                Vec3::NEG_Y,
            ),
            (
                [
                    corner(x0, y0, z0),
                    corner(x1, y0, z0),
                    corner(x1, y1, z0),
                    corner(x0, y1, z0),
                ],
                Vec3::NEG_Z,
            ),
            (
                [
                    corner(x0, y0, z1),
                    corner(x1, y0, z1),
                    corner(x1, y1, z1),
                    corner(x0, y1, z1),
                ],
                Vec3::Z,
            ),
            (
                [
                    corner(x0, y0, z0),
                    corner(x0, y0, z1),
                    corner(x0, y1, z1),
                    corner(x0, y1, z0),
                ],
                Vec3::NEG_X,
            ),
            (
                [
                    corner(x1, y0, z0),
                    corner(x1, y0, z1),
                    corner(x1, y1, z1),
                    corner(x1, y1, z0),
                ],
                Vec3::X,
            ),
        ];
        let mut mesh = Self {
            name: name.to_string(),
            positions: Vec::with_capacity(24),
            uvs: None,
            normals: None,
            indices: Vec::with_capacity(36),
        };
        for (quad, out) in faces {
            mesh.push_quad(quad, out);
        }
        mesh
    }

    /// Appends the convex quad `q` (corners in order around it) as two
    /// triangles, wound to face `outward` whichever way round `q` was listed.
    fn push_quad(&mut self, q: [Vec3; 4], outward: Vec3) {
        let q = if (q[1] - q[0]).cross(q[2] - q[0]).dot(outward) < 0.0 {
            [q[0], q[3], q[2], q[1]]
        } else {
            q
        };
        let base = self.positions.len() as u32;
        self.positions.extend(q);
        self.indices.extend([0, 1, 2, 0, 2, 3].map(|k| base + k));
    }
}

/// The 12 unit vertices and 20 outward (counter-clockwise from outside) faces.
fn icosahedron() -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let t = (1.0 + 5f32.sqrt()) * 0.5;
    let v = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ];
    let faces = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    let dirs = v.iter().map(|&(x, y, z)| Vec3::new(x, y, z).normalize()).collect();
    (dirs, faces)
}

/// Splits each triangle into 4 with midpoints on the unit sphere, shared
/// between neighbours so the sphere stays closed.
fn split_sphere(dirs: &mut Vec<Vec3>, tris: &[[u32; 3]]) -> Vec<[u32; 3]> {
    let mut mid = HashMap::new();
    let mut midpoint = |a: u32, b: u32| {
        *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
            dirs.push((dirs[a as usize] + dirs[b as usize]).normalize());
            dirs.len() as u32 - 1
        })
    };
    let mut out = Vec::with_capacity(tris.len() * 4);
    for &[a, b, c] in tris {
        let (ab, bc, ca) = (midpoint(a, b), midpoint(b, c), midpoint(c, a));
        out.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
    }
    out
}

/// Parsing state of [`GroundMesh::parse_obj`]: OBJ's separate position and
/// texture indices, and the de-indexed output built from them.
#[derive(Default)]
struct ObjReader {
    positions: Vec<Vec3>,
    texcoords: Vec<Vec2>,
    normals: Vec<Vec3>,
    corners: HashMap<(u32, Option<u32>, Option<u32>), u32>,
    out_positions: Vec<Vec3>,
    out_uvs: Vec<Vec2>,
    /// Each output vertex's `vn` (zero where its corner has none).
    out_normals: Vec<Vec3>,
    indices: Vec<u32>,
    /// Whether the face corners seen so far have `vt`; `None` before the first.
    has_vt: Option<bool>,
    /// Whether a face corner seen so far has a `vn`.
    any_vn: bool,
    /// Whether a face corner seen so far has none.
    any_missing: bool,
    /// Why the file's normals cannot be used (the first fault, with its line).
    normal_fault: Option<String>,
    /// The line being read (from 1).
    line_number: usize,
}

impl ObjReader {
    /// Notes the first reason the file's normals cannot be used.
    fn fault(&mut self, why: String) {
        let line = self.line_number;
        self.normal_fault.get_or_insert_with(|| format!("line {line}: {why}"));
    }

    fn line(&mut self, line: &str) -> std::result::Result<(), String> {
        let line = line.split('#').next().unwrap_or("");
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => {
                let v = floats(it, 3, 3, "a vertex needs x y z")?;
                let p = Vec3::new(v[0], v[1], v[2]);
                if !p.is_finite() {
                    return Err(format!("vertex {} is not finite: {p}", self.positions.len() + 1));
                }
                self.positions.push(p);
            }
            Some("vt") => {
                let t = floats(it, 1, 2, "a texture coordinate needs u [v]")?;
                if !t.iter().all(|x| x.is_finite()) {
                    return Err(format!(
                        "texture coordinate {} is not finite: {t:?}",
                        self.texcoords.len() + 1
                    ));
                }
                // OBJ's v points up the image; maps count rows down from the top.
                self.texcoords
                    .push(Vec2::new(t[0], 1.0 - t.get(1).copied().unwrap_or(0.0)));
            }
            Some("vn") => {
                // A bad normal only costs the file's normals (they are optional).
                let n = floats(it, 3, 3, "a normal needs x y z")
                    .ok()
                    .map(|n| Vec3::new(n[0], n[1], n[2]))
                    .filter(|n| n.is_finite() && n.length() > 1e-12);
                if n.is_none() {
                    self.fault(format!(
                        "normal {} is not a finite, non-zero vector",
                        self.normals.len() + 1
                    ));
                }
                self.normals.push(n.map_or(Vec3::ZERO, Vec3::normalize));
            }
            Some("f") => self.face(it)?,
            _ => {}
        }
        Ok(())
    }

    fn face<'a>(&mut self, tokens: impl Iterator<Item = &'a str>) -> std::result::Result<(), String> {
        let face = tokens
            .map(|tok| self.corner(tok))
            .collect::<std::result::Result<Vec<u32>, String>>()?;
        if face.len() < 3 {
            return Err(format!("a face needs at least 3 corners, this one has {}", face.len()));
        }
        for k in 1..face.len() - 1 {
            self.indices.extend([face[0], face[k], face[k + 1]]);
        }
        Ok(())
    }

    /// The output vertex of one face corner `v[/vt[/vn]]`.
    fn corner(&mut self, tok: &str) -> std::result::Result<u32, String> {
        let parts: Vec<&str> = tok.split('/').collect();
        if parts.len() > 3 {
            return Err(format!("bad face corner {tok:?}: expected v, v/vt, v//vn or v/vt/vn"));
        }
        let v = resolve(parts[0], self.positions.len(), "vertex", tok)?;
        let vt = match parts.get(1) {
            Some(s) if !s.is_empty() => Some(resolve(s, self.texcoords.len(), "texture coordinate", tok)?),
            _ => None,
        };
        if *self.has_vt.get_or_insert(vt.is_some()) != vt.is_some() {
            return Err("face corners without texture coordinates beside ones with them".into());
        }
        let vn = match parts.get(2) {
            Some(s) if !s.is_empty() => match resolve(s, self.normals.len(), "normal", tok) {
                Ok(n) => Some(n),
                Err(e) => {
                    self.fault(e);
                    None
                }
            },
            _ => None,
        };
        let had = if vn.is_some() { self.any_missing } else { self.any_vn };
        if had {
            self.fault(format!(
                "face corner {tok:?} and an earlier one differ in having a normal"
            ));
        }
        self.any_vn |= vn.is_some();
        self.any_missing |= vn.is_none();
        let next = self.out_positions.len() as u32;
        let id = *self.corners.entry((v, vt, vn)).or_insert(next);
        if id == next {
            self.out_positions.push(self.positions[v as usize]);
            if let Some(t) = vt {
                self.out_uvs.push(self.texcoords[t as usize]);
            }
            self.out_normals
                .push(vn.map_or(Vec3::ZERO, |n| self.normals[n as usize]));
        }
        Ok(id)
    }
}

/// Parses between `min` and `max` floats (extra values such as `w` are ignored).
fn floats<'a>(
    it: impl Iterator<Item = &'a str>,
    min: usize,
    max: usize,
    need: &str,
) -> std::result::Result<Vec<f32>, String> {
    let v = it
        .take(max)
        .map(|s| s.parse::<f32>().map_err(|e| format!("bad number {s:?}: {e}")))
        .collect::<std::result::Result<Vec<f32>, String>>()?;
    if v.len() < min {
        return Err(need.to_string());
    }
    Ok(v)
}

/// Resolves a 1-based or negative (relative to the end) OBJ index among `count` so far.
fn resolve(s: &str, count: usize, what: &str, tok: &str) -> std::result::Result<u32, String> {
    let i: i64 = s
        .parse()
        .map_err(|e| format!("bad {what} index in face corner {tok:?}: {e}"))?;
    let k = if i < 0 { count as i64 + i } else { i - 1 };
    if i == 0 || k < 0 || k >= count as i64 {
        return Err(format!(
            "{what} index {i} in face corner {tok:?} out of range ({count} so far)"
        ));
    }
    Ok(k as u32)
}

impl GroundMesh {
    /// Appends the mesh to `occ` in chunks of the triangles whose centroids
    /// share a `chunk`-metre x-z cell, each with its bounding sphere, so a
    /// ray tests only the chunks it passes near.
    pub fn push_chunks(&self, occ: &mut crate::base::geom::Occluders, chunk: f32) {
        let mut cells: std::collections::BTreeMap<(i64, i64), Vec<usize>> = Default::default();
        for t in 0..self.triangle_count() {
            let p = self.triangle(t);
            let c = (p[0] + p[1] + p[2]) / 3.0;
            let key = ((c.x / chunk).floor() as i64, (c.z / chunk).floor() as i64);
            cells.entry(key).or_default().push(t);
        }
        for list in cells.values() {
            let first = occ.triangles.len() as u32 / 3;
            let mut b = Aabb::EMPTY;
            for &t in list {
                let p = self.triangle(t);
                occ.triangles.extend(p);
                b = b.union(&Aabb::of_points(&p));
            }
            occ.spheres.push((b.center(), 0.5 * (b.max - b.min).length() + 1e-3));
            occ.ranges.push((first, list.len() as u32));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reason(r: Result<GroundMesh>) -> String {
        match r {
            Err(Error::InvalidGroundMesh { reason, .. }) => reason,
            other => panic!("expected InvalidGroundMesh, got {other:?}"),
        }
    }

    fn tri(a: Vec3, b: Vec3, c: Vec3) -> Result<GroundMesh> {
        GroundMesh::new("t", vec![a, b, c], None, vec![0, 1, 2])
    }

    #[test]
    fn obj_corner_forms_and_deindexing() {
        let text = "# a quad and a triangle\no quad\nv 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\n\
                    vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 1 0\ns off\nusemtl grass\n\
                    f 1/1/1 4/4/1 3/3/1 2/2/1\nf -4/-4/1 -1/-1/-1 -2/2/1\n";
        let m = GroundMesh::parse_obj(text, "q").unwrap();
        // The second face reuses (1,1), (4,4), (3,3) and adds (3,2).
        assert_eq!(m.positions.len(), 5);
        assert_eq!(m.triangle_count(), 3);
        assert_eq!(&m.indices[..6], &[0, 1, 2, 0, 2, 3]);
        assert_eq!(&m.indices[6..], &[0, 1, 4]);
        let uvs = m.uvs.as_ref().unwrap();
        assert_eq!(uvs[0], Vec2::new(0.0, 1.0));
        assert_eq!(uvs[2], Vec2::new(1.0, 0.0));
        assert_eq!(uvs[4], Vec2::new(1.0, 1.0));
        assert!((0..3).all(|t| m.normal(t).abs_diff_eq(Vec3::Y, 1e-6)));
        assert_eq!(m.normals, Some(vec![Vec3::Y; 5]), "every corner has its vn");
    }

    #[test]
    fn obj_normals_are_kept_when_every_corner_has_one() {
        // A ridge of two faces, their shared edge's vn along +y: smooth.
        let ridge = "v 0 0 0\nv 0 0 1\nv 1 1 0\nv 1 1 1\nv 2 0 0\nv 2 0 1\n\
                     vn -1 1 0\nvn 0 1 0\nvn 1 1 0\n\
                     f 1//1 2//1 4//2 3//2\nf 3//2 4//2 6//3 5//3\n";
        let m = GroundMesh::parse_obj(ridge, "ridge").unwrap();
        let n = m.corner_normals(0.0);
        let on_ridge = |k: usize| m.positions[m.indices[k] as usize].y == 1.0;
        // Given normals win over the angle (0 would be flat).
        assert!((0..n.len()).filter(|&k| on_ridge(k)).all(|k| n[k] == Vec3::Y));
        let s2 = std::f32::consts::FRAC_1_SQRT_2;
        assert!((0..n.len())
            .filter(|&k| !on_ridge(k))
            .all(|k| (n[k].y - s2).abs() < 1e-6));
        // A flipped vn (pointing into the ground) gives way to its face's normal.
        let flipped = ridge.replace("vn 0 1 0", "vn 0 -1 0");
        let m = GroundMesh::parse_obj(&flipped, "flipped").unwrap();
        let n = m.corner_normals(45.0);
        for k in (0..n.len()).filter(|&k| on_ridge(k)) {
            assert_eq!(n[k], m.normal(k / 3), "corner {k}");
        }
        // One face without vn: the file's normals are dropped.
        let mixed = ridge.replace("f 3//2 4//2 6//3 5//3", "f 3 4 6 5");
        assert!(GroundMesh::parse_obj(&mixed, "mixed").unwrap().normals.is_none());
        // A bad normal or reference costs the file its normals, not its load.
        for bad in [
            ridge.replace("vn 1 1 0", "vn 0 0 0"),
            ridge.replace("vn 1 1 0", "vn 1 nan 0"),
            ridge.replace("vn 1 1 0", "vn 1"),
            ridge.replace("6//3", "6//7"),
            ridge.replace("vn -1 1 0\nvn 0 1 0\nvn 1 1 0\n", ""),
        ] {
            let m = GroundMesh::parse_obj(&bad, "bad").unwrap_or_else(|e| panic!("{bad}: {e}"));
            assert!(m.normals.is_none() && m.triangle_count() == 4, "{bad}");
        }
    }

    #[test]
    fn obj_without_texture_coordinates() {
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1//1 2//1 3//1\nf -4 -1 -3\n";
        let m = GroundMesh::parse_obj(text, "n").unwrap();
        assert!(m.uvs.is_none());
        assert_eq!(m.positions.len(), 4);
        assert_eq!(m.indices, vec![0, 1, 2, 0, 3, 1]);
    }

    #[test]
    fn obj_syntax_errors_name_the_line() {
        let r = reason(GroundMesh::parse_obj("v 0 0 0\nv 1 x 0\n", "s"));
        assert!(r.starts_with("line 2: bad number \"x\""), "{r}");
        let r = reason(GroundMesh::parse_obj("v 0 0 0\nv 1 0 0\nf 1 2 3\n", "s"));
        assert!(r.contains("line 3") && r.contains("vertex index 3"), "{r}");
        let r = reason(GroundMesh::parse_obj("v 0 0 0\nv 1 0 0\nf 1 2\n", "s"));
        assert!(r.contains("line 3: a face needs at least 3 corners"), "{r}");
    }

    #[test]
    fn obj_mixed_texture_coordinates() {
        let text = "v 0 0 0\nv 1 0 0\nv 0 0 1\nvt 0 0\nf 1/1 3/1 2/1\nf 1 3 2\n";
        let r = reason(GroundMesh::parse_obj(text, "mix"));
        assert_eq!(
            r,
            "line 6: face corners without texture coordinates beside ones with them"
        );
    }

    #[test]
    fn empty_mesh() {
        let r = reason(GroundMesh::parse_obj("# nothing\n", "e"));
        assert_eq!(r, "has no triangles");
        let r = reason(GroundMesh::new("e", vec![Vec3::ZERO], None, vec![0, 0]));
        assert!(r.contains("not a multiple of 3"), "{r}");
    }

    #[test]
    fn degenerate_triangle() {
        let r = reason(tri(Vec3::ZERO, Vec3::X, Vec3::X * 2.0));
        assert_eq!(
            r,
            "triangle 0 is degenerate (area 0 m²): (0, 0, 0), (1, 0, 0), (2, 0, 0)"
        );
    }

    #[test]
    fn nan_vertex_and_bad_index() {
        let r = reason(tri(Vec3::ZERO, Vec3::new(1.0, f32::NAN, 0.0), Vec3::Z));
        assert_eq!(r, "vertex 1 is not finite: (1, NaN, 0)");
        let r = reason(GroundMesh::new(
            "i",
            vec![Vec3::ZERO, Vec3::X, Vec3::Z],
            None,
            vec![0, 1, 7],
        ));
        assert_eq!(r, "triangle 0 uses vertex 7, out of range (3 vertices)");
        let uvs = Some(vec![Vec2::ZERO; 2]);
        let r = reason(GroundMesh::new(
            "u",
            vec![Vec3::ZERO, Vec3::X, Vec3::Z],
            uvs,
            vec![0, 1, 2],
        ));
        assert!(r.contains("2 texture coordinates for 3 vertices"), "{r}");
    }

    #[test]
    fn uv_mapping_needs_uvs() {
        let m = GroundMesh::house("house", Vec2::ZERO, 0.0, 4.0, 3.0);
        assert!(m.validate_mapping(LayoutMapping::WorldXz).is_ok());
        match m.validate_mapping(LayoutMapping::Uv) {
            Err(e @ Error::InvalidGroundMesh { .. }) => {
                let s = e.to_string();
                assert!(
                    s.starts_with("ground mesh house: has no texture coordinates (vt)"),
                    "{s}"
                );
                assert!(s.contains("mapping = \"world-xz\""), "{s}");
            }
            other => panic!("{other:?}"),
        }
        let g = GroundMesh::grid("g", Vec2::ZERO, Vec2::ONE, 0.0, 2);
        assert!(g.validate_mapping(LayoutMapping::Uv).is_ok());
    }

    #[test]
    fn icosphere_faces_out_and_has_sphere_area() {
        let (c, r) = (Vec3::new(1.0, -2.0, 3.0), 5.0);
        let m = GroundMesh::icosphere("ico", c, r, 3);
        assert_eq!(m.triangle_count(), 20 * 64);
        for t in 0..m.triangle_count() {
            let [a, b, cc] = m.triangle(t);
            assert!(m.normal(t).dot((a + b + cc) / 3.0 - c) > 0.0, "triangle {t}");
        }
        let want = 4.0 * std::f64::consts::PI * (r as f64).powi(2);
        assert!((m.total_area() / want - 1.0).abs() < 0.02, "{}", m.total_area());
        let m = GroundMesh::new(&m.name, m.positions, m.uvs, m.indices).unwrap();
        assert!(m
            .uvs
            .unwrap()
            .iter()
            .all(|uv| (0.0..=1.0).contains(&uv.x) && (0.0..=1.0).contains(&uv.y)));
    }

    #[test]
    fn the_top_surface_is_the_highest_point_over_each_sample() {
        // A 4 m house 3 m high on a 12 m grid, and a sphere floating over it.
        let mut m = GroundMesh::grid("g", Vec2::splat(-6.0), Vec2::splat(12.0), 0.5, 6);
        for part in [
            GroundMesh::house("h", Vec2::new(-2.0, 0.0), 0.5, 4.0, 3.0),
            GroundMesh::icosphere("s", Vec3::new(3.0, 6.0, 3.0), 1.5, 3),
        ] {
            let base = m.positions.len() as u32;
            m.positions.extend(&part.positions);
            m.indices.extend(part.indices.iter().map(|i| i + base));
        }
        let top = m.top_surface(0.25).unwrap();
        let h = |x: f32, z: f32| top.height(Vec2::new(x, z));
        assert!((h(-2.0, 0.0) - 3.5).abs() < 1e-4, "the roof: {}", h(-2.0, 0.0));
        assert!((h(-2.0, 1.9) - 3.5).abs() < 1e-4, "the roof near its edge");
        assert!((h(1.0, -4.0) - 0.5).abs() < 1e-4, "the meadow");
        // The sphere's top: its radius above its centre, less the facets' sag.
        assert!((h(3.0, 3.0) - 7.5).abs() < 0.02, "the sphere's top: {}", h(3.0, 3.0));
        // Past the mesh, the clamp reads the meadow's level.
        assert!((h(40.0, -40.0) - 0.5).abs() < 1e-4);
        assert!(top.cell_size().max_element() <= 0.25 + 1e-6);
    }

    #[test]
    fn grid_faces_up() {
        let (min, size) = (Vec2::new(-3.0, 2.0), Vec2::new(6.0, 4.0));
        let m = GroundMesh::grid("g", min, size, 1.5, 5);
        assert_eq!(m.triangle_count(), 50);
        assert!((0..50).all(|t| m.normal(t).abs_diff_eq(Vec3::Y, 1e-6)));
        assert!((m.total_area() - 24.0).abs() < 1e-4);
        let b = m.bounds();
        assert_eq!((b.min, b.max), (Vec3::new(-3.0, 1.5, 2.0), Vec3::new(3.0, 1.5, 6.0)));
        assert!(GroundMesh::new("g", m.positions, m.uvs, m.indices).is_ok());
    }

    #[test]
    fn house_roof_up_floor_down() {
        let m = GroundMesh::house("h", Vec2::new(10.0, -4.0), 2.0, 4.0, 3.0);
        let m = GroundMesh::new("h", m.positions, m.uvs, m.indices).unwrap();
        assert_eq!(m.triangle_count(), 12);
        let (mut roof, mut floor, mut walls) = (0, 0, 0);
        for t in 0..12 {
            let [a, b, c] = m.triangle(t);
            let (n, y) = (m.normal(t), (a.y + b.y + c.y) / 3.0);
            if (y - 5.0).abs() < 1e-6 {
                assert!(n.abs_diff_eq(Vec3::Y, 1e-6), "roof {t}: {n}");
                roof += 1;
            } else if (y - 2.0).abs() < 1e-6 {
                assert!(n.abs_diff_eq(Vec3::NEG_Y, 1e-6), "floor {t}: {n}");
                floor += 1;
            } else {
                let out = (a + b + c) / 3.0 - Vec3::new(10.0, 3.5, -4.0);
                assert!(n.y.abs() < 1e-6 && n.dot(out) > 0.0, "wall {t}: {n}");
                walls += 1;
            }
        }
        assert_eq!((roof, floor, walls), (2, 2, 8));
        assert!((m.total_area() - (2.0 * 16.0 + 4.0 * 12.0)).abs() < 1e-4);
    }

    #[test]
    fn subdivided_keeps_area_normals_and_order() {
        let base = GroundMesh::icosphere("s", Vec3::ZERO, 3.0, 1);
        let max_edge = 0.4;
        let m = base.subdivided(max_edge);
        assert!(m.triangle_count() > base.triangle_count());
        let rel = (m.total_area() - base.total_area()).abs() / base.total_area();
        assert!(rel < 1e-5, "{rel}");
        // Children follow their parent's order, so each run of children shares its normal.
        let mut parent = 0;
        for t in 0..m.triangle_count() {
            let [a, b, c] = m.triangle(t);
            assert!(a.distance(b) <= max_edge && b.distance(c) <= max_edge && c.distance(a) <= max_edge);
            while !m.normal(t).abs_diff_eq(base.normal(parent), 1e-4) {
                parent += 1;
                assert!(parent < base.triangle_count(), "triangle {t} out of order or turned");
            }
        }
        assert_eq!(parent, base.triangle_count() - 1);
        assert_eq!(m.uvs.as_ref().unwrap().len(), m.positions.len());
        assert_eq!(m, base.subdivided(max_edge));
        assert_eq!(base.subdivided(f32::NAN), base);
        assert_eq!(base.subdivided(0.0), base);
    }

    #[test]
    fn corner_normals_are_smooth_across_gentle_facets_and_sharp_at_creases() {
        // A sphere's corners meet at about 12 degrees: each gets the sphere's normal.
        let ball = GroundMesh::icosphere("ball", Vec3::new(1.0, 2.0, 3.0), 2.0, 2);
        let normals = ball.corner_normals(45.0);
        for (k, &i) in ball.indices.iter().enumerate() {
            let radial = (ball.positions[i as usize] - Vec3::new(1.0, 2.0, 3.0)).normalize();
            assert!(
                normals[k].dot(radial) > 0.9995,
                "corner {k}: {} for {radial}",
                normals[k]
            );
            assert!(
                ball.normal(k / 3).dot(radial) < 0.999,
                "corner {k}: the facet is not the sphere"
            );
        }
        // 0 degrees: every corner keeps its triangle's normal.
        let flat = ball.corner_normals(0.0);
        assert!((0..flat.len()).all(|k| flat[k] == ball.normal(k / 3)));
        // A box's faces meet at 90 degrees: sharp at 45, rounded at 100.
        let house = GroundMesh::house("house", Vec2::ZERO, 0.0, 2.0, 1.0);
        let sharp = house.corner_normals(45.0);
        assert!((0..sharp.len()).all(|k| sharp[k].abs_diff_eq(house.normal(k / 3), 1e-6)));
        let round = house.corner_normals(100.0);
        let top = Vec3::new(1.0, 1.0, 1.0);
        let k = house
            .indices
            .iter()
            .position(|&i| house.positions[i as usize] == top)
            .unwrap();
        // The roof, x and z walls meet there, equal in area: the diagonal.
        assert!(round[k].abs_diff_eq(top.normalize(), 1e-5), "{}", round[k]);
    }

    #[test]
    fn a_fan_of_coplanar_triangles_about_one_vertex_is_flat() {
        // An OBJ polygon of 20,000 corners, fanned from its first: the
        // centre's 20,000 corners share one facing (tested once each).
        let n = 20_000;
        let ring = (0..n).map(|k| {
            let a = k as f32 / n as f32 * TAU;
            Vec3::new(a.cos(), 0.5, -a.sin()) * 3.0
        });
        let positions: Vec<Vec3> = std::iter::once(Vec3::new(0.0, 1.5, 0.0)).chain(ring).collect();
        let indices = (1..n).flat_map(|k| [0, k, k + 1]).collect();
        let fan = GroundMesh::new("fan", positions, None, indices).unwrap();
        let normals = fan.corner_normals(45.0);
        assert!(normals.iter().all(|m| m.abs_diff_eq(Vec3::Y, 1e-5)));
    }

    #[test]
    fn a_cones_apex_of_many_facings_is_smoothed_toward_its_axis() {
        // 20,000 sides, each 30 degrees off the axis: 20,000 distinct
        // facings at the apex (summed by CapSums' tree, not one by one).
        let n = 20_000;
        let ring = (0..n).map(|k| {
            let a = k as f32 / n as f32 * TAU;
            Vec3::new(a.cos(), -1.0 / 3f32.sqrt(), -a.sin())
        });
        let positions: Vec<Vec3> = std::iter::once(Vec3::ZERO).chain(ring).collect();
        let indices = (1..=n).flat_map(|k| [0, k, k % n + 1]).collect();
        let cone = GroundMesh::new("cone", positions, None, indices).unwrap();
        let apex = |normals: Vec<Vec3>| -> Vec<(Vec3, Vec3)> {
            (0..cone.triangle_count())
                .map(|t| (cone.normal(t), normals[3 * t]))
                .collect()
        };
        // Every side within 180 degrees: the apex stands on the axis.
        for (_, m) in apex(cone.corner_normals(180.0)) {
            assert!(m.abs_diff_eq(Vec3::Y, 1e-4), "{m}");
        }
        // Within 45: the sides up to 45 degrees round, a mean nearer the axis than its own.
        for (own, m) in apex(cone.corner_normals(45.0)) {
            assert!(
                own.dot(Vec3::Y) < 0.867 && m.dot(Vec3::Y) > own.dot(Vec3::Y) + 0.01,
                "{own} {m}"
            );
            assert!(
                m.dot(own.cross(Vec3::Y)).abs() < 1e-4,
                "{m} leaves the plane of {own} and the axis"
            );
        }
    }

    #[test]
    fn corner_normals_travel_with_the_corners_and_are_interpolated_by_splits() {
        let ball = GroundMesh::icosphere("ball", Vec3::ZERO, 3.0, 1);
        let smooth = ball.with_corner_normals(45.0);
        assert_eq!(smooth.positions.len(), ball.indices.len());
        assert_eq!(
            smooth.corner_normals(0.0),
            ball.corner_normals(45.0),
            "given normals win"
        );
        assert!(smooth.validate().is_ok());
        let split = smooth.subdivided(0.5);
        let normals = split.normals.as_ref().unwrap();
        assert_eq!(normals.len(), split.positions.len());
        // Midpoints of (nearly) radial normals are nearly radial.
        for (p, n) in split.positions.iter().zip(normals) {
            assert!(n.normalize().dot(p.normalize()) > 0.9995, "{n} at {p}");
        }
        let mut bad = smooth.clone();
        bad.normals.as_mut().unwrap()[4] = Vec3::new(0.0, 2.0, 0.0);
        let e = bad.validate().unwrap_err().to_string();
        assert!(
            e.contains("ball") && e.contains("normal of vertex 4 is not a finite unit vector"),
            "{e}"
        );
        bad.normals.as_mut().unwrap().pop();
        let e = bad.validate().unwrap_err().to_string();
        assert!(e.contains("normals for"), "{e}");
    }

    #[test]
    fn subdivided_interpolates_uvs() {
        let g = GroundMesh::grid("g", Vec2::new(2.0, 1.0), Vec2::new(4.0, 8.0), 0.0, 1);
        let m = g.subdivided(1.0);
        let uvs = m.uvs.as_ref().unwrap();
        for (p, uv) in m.positions.iter().zip(uvs) {
            let want = Vec2::new((p.x - 2.0) / 4.0, (p.z - 1.0) / 8.0);
            assert!(uv.abs_diff_eq(want, 1e-6), "{p} {uv}");
        }
    }

    #[test]
    fn map_coord_world_xz_and_uv() {
        let g = GroundMesh::grid("g", Vec2::new(-2.0, 4.0), Vec2::new(4.0, 2.0), 7.0, 1);
        let bary = Vec3::new(0.2, 0.3, 0.5);
        let [a, b, c] = g.triangle(0);
        let p = a * bary.x + b * bary.y + c * bary.z;
        let want = Vec2::new((p.x + 2.0) / 4.0, (p.z - 4.0) / 2.0);
        assert!(g.map_coord(0, bary, LayoutMapping::WorldXz).abs_diff_eq(want, 1e-6));
        assert!(g.map_coord(0, bary, LayoutMapping::Uv).abs_diff_eq(want, 1e-6));
        // Uv reads the stored coordinates, not the position.
        let mut odd = g.clone();
        odd.uvs = Some(vec![Vec2::new(0.5, 0.5); 4]);
        assert_eq!(odd.map_coord(1, bary, LayoutMapping::Uv), Vec2::new(0.5, 0.5));
        // A mesh with no extent in z still maps to finite coordinates.
        let wall = tri(Vec3::ZERO, Vec3::X, Vec3::Y).unwrap();
        let uv = wall.map_coord(0, Vec3::new(0.0, 1.0, 0.0), LayoutMapping::WorldXz);
        assert_eq!(uv, Vec2::new(1.0, 0.0));
    }

    #[test]
    fn translated_and_scaled() {
        let g = GroundMesh::grid("g", Vec2::ZERO, Vec2::ONE, 0.0, 2);
        let t = g.translated(Vec3::new(1.0, 2.0, 3.0));
        assert_eq!((t.name.as_str(), &t.uvs, &t.indices), ("g", &g.uvs, &g.indices));
        assert_eq!(t.bounds().min, Vec3::new(1.0, 2.0, 3.0));
        let s = g.scaled(3.0);
        assert!((s.total_area() - 9.0).abs() < 1e-5);
        assert!(s.normal(0).abs_diff_eq(Vec3::Y, 1e-6));
    }
}
