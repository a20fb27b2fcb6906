//! Colliders (§5): triangle meshes with a rigid transform, built-in shapes
//! and OBJ loading.

use crate::{Error, Result};

/// The most colliders a simulation holds.
pub const MAX_COLLIDERS: u32 = 4096;
/// The most distinct collider meshes a simulation holds: each has one
/// distance cube map of 6 texture layers (2048 layers, a common device
/// limit, hold 341), shared by the rigid colliders of that mesh.
pub const MAX_COLLIDER_SHAPES: u32 = 341;
use glam::{Mat4, Quat, Vec2, Vec3};
use std::collections::HashMap;
use std::path::Path;

/// A triangle mesh in object space, with smooth vertex normals: one closed
/// surface or several (parts may touch and share edges). An open mesh is
/// accepted with a warning: the distance cube maps then see through its
/// holes.
#[derive(Clone, Debug, PartialEq)]
pub struct ColliderMesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Unit vertex normals (area-weighted).
    pub normals: Vec<Vec3>,
    /// Triangles, counter-clockwise seen from outside.
    pub indices: Vec<u32>,
}

/// One vertex of a collider mesh on the GPU. Mirrors `VsIn` in
/// `shaders/cubemap.wgsl` and `shaders/collider.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ColliderVertex {
    /// Object-space position.
    pub position: [f32; 3],
    /// Object-space unit normal.
    pub normal: [f32; 3],
}

impl ColliderMesh {
    /// Builds a mesh from positions and triangles, computing normals and
    /// checking it: `name` appears in errors.
    pub fn new(name: &str, positions: Vec<Vec3>, indices: Vec<u32>) -> Result<Self> {
        let bad = |reason: String| Error::InvalidMesh {
            mesh: name.to_string(),
            reason,
        };
        if indices.is_empty() || !indices.len().is_multiple_of(3) {
            return Err(bad(format!(
                "{} indices: needs at least one triangle (a multiple of 3)",
                indices.len()
            )));
        }
        if let Some(i) = positions.iter().position(|p| !p.is_finite()) {
            return Err(bad(format!("vertex {i} is not finite")));
        }
        if let Some(&i) = indices.iter().find(|&&i| i as usize >= positions.len()) {
            return Err(bad(format!("index {i} but only {} vertices", positions.len())));
        }
        let mut normals = vec![Vec3::ZERO; positions.len()];
        let mut area = 0.0;
        for t in indices.chunks_exact(3) {
            let [a, b, c] = [t[0], t[1], t[2]].map(|i| positions[i as usize]);
            let n = (b - a).cross(c - a);
            area += n.length() * 0.5;
            for &i in t {
                normals[i as usize] += n;
            }
        }
        if area <= 1e-12 {
            return Err(bad("every triangle is degenerate (zero area)".into()));
        }
        // Orient outward: a closed mesh wound inside-out has negative volume.
        let volume: f32 = indices
            .chunks_exact(3)
            .map(|t| positions[t[0] as usize].dot(positions[t[1] as usize].cross(positions[t[2] as usize])) / 6.0)
            .sum();
        let mut indices = indices;
        if volume < 0.0 {
            for t in indices.chunks_exact_mut(3) {
                t.swap(1, 2);
            }
            normals.iter_mut().for_each(|n| *n = -*n);
        }
        let mesh = Self {
            normals: normals.iter().map(|n| n.normalize_or(Vec3::Y)).collect(),
            positions,
            indices,
        };
        let open = mesh.open_edges();
        if open > 0 {
            log::warn!(
                "collider mesh {name}: {open} edges are shared by an odd number of triangles: the mesh is open, and the distance cube maps see through its holes"
            );
        }
        Ok(mesh)
    }

    /// Edges (after welding vertices at equal positions) shared by an odd
    /// number of triangles: 0 for a closed surface, also for closed parts
    /// that touch or share edges (4, 6, ... triangles at such an edge).
    pub fn open_edges(&self) -> usize {
        let key = |p: Vec3| (p.x.to_bits(), p.y.to_bits(), p.z.to_bits());
        let mut weld: HashMap<(u32, u32, u32), u32> = HashMap::new();
        let ids: Vec<u32> = self
            .positions
            .iter()
            .map(|&p| {
                let n = weld.len() as u32;
                *weld.entry(key(p)).or_insert(n)
            })
            .collect();
        let mut edges: HashMap<(u32, u32), i32> = HashMap::new();
        for t in self.indices.chunks_exact(3) {
            for k in 0..3 {
                let (a, b) = (ids[t[k] as usize], ids[t[(k + 1) % 3] as usize]);
                if a != b {
                    *edges.entry((a.min(b), a.max(b))).or_default() += 1;
                }
            }
        }
        edges.values().filter(|&&c| c % 2 != 0).count()
    }

    /// Signed distance (object space, negative inside) of `p` to the mesh:
    /// the distance to the nearest triangle, inside when a ray from `p`
    /// crosses the surface an odd number of times. Brute force, for tests
    /// and benchmarks.
    pub fn signed_distance(&self, p: Vec3) -> f32 {
        let mut nearest = f32::INFINITY;
        let mut crossings = 0;
        // An oblique ray: it meets no edge or vertex of axis-aligned meshes.
        let dir = Vec3::new(0.5773, 0.3119, 0.7591).normalize();
        for t in self.indices.chunks_exact(3) {
            let [a, b, c] = [t[0], t[1], t[2]].map(|i| self.positions[i as usize]);
            nearest = nearest.min(point_triangle_distance(p, a, b, c));
            if ray_hits_triangle(p, dir, a, b, c) {
                crossings += 1;
            }
        }
        if crossings % 2 == 1 {
            -nearest
        } else {
            nearest
        }
    }

    /// GPU vertices.
    pub fn vertices(&self) -> Vec<ColliderVertex> {
        self.positions
            .iter()
            .zip(&self.normals)
            .map(|(p, n)| ColliderVertex {
                position: p.to_array(),
                normal: n.to_array(),
            })
            .collect()
    }

    /// Object-space bounding cube: centre and half edge (5 % margin so the
    /// surface never touches the cube's faces).
    pub fn bounding_cube(&self) -> (Vec3, f32) {
        let (lo, hi) = self
            .positions
            .iter()
            .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), &p| {
                (lo.min(p), hi.max(p))
            });
        ((lo + hi) * 0.5, ((hi - lo) * 0.5).max_element().max(1e-3) * 1.05)
    }

    /// Object-space bounding sphere around the cube centre: centre, radius.
    pub fn bounding_sphere(&self) -> (Vec3, f32) {
        let (c, _) = self.bounding_cube();
        let r = self.positions.iter().map(|p| p.distance(c)).fold(0.0, f32::max);
        (c, r)
    }

    /// A UV sphere of `segments` rings that holds the sphere of `radius`:
    /// its vertices are moved out until its faces touch the sphere from
    /// outside, so what the collision pushes out of the mesh is out of the
    /// sphere too.
    pub fn sphere(radius: f32, segments: u32) -> Result<Self> {
        check_dims("sphere", &[radius])?;
        let (mut p, idx) = uv_sphere(radius, segments);
        circumscribe(&mut p, &idx, |q| q.length() - radius);
        Self::new("sphere", p, idx)
    }

    /// A box with half extents `half`.
    pub fn cuboid(half: Vec3) -> Result<Self> {
        check_dims("box", &half.to_array())?;
        let mut p = Vec::new();
        let mut idx = Vec::new();
        for axis in 0..3 {
            for sign in [-1.0f32, 1.0] {
                let n = Vec3::AXES[axis] * sign;
                let u = Vec3::AXES[(axis + 1) % 3];
                let v = Vec3::AXES[(axis + 2) % 3];
                let (u, v) = if sign > 0.0 { (u, v) } else { (v, u) };
                let base = p.len() as u32;
                for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                    p.push((n + u * a + v * b) * half);
                }
                idx.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
            }
        }
        Self::new("box", p, idx)
    }

    /// A capsule along y: cylinder of `half_length` either side of the
    /// centre, capped by hemispheres of `radius`; the mesh holds it.
    pub fn capsule(radius: f32, half_length: f32, segments: u32) -> Result<Self> {
        check_dims("capsule", &[radius, half_length + radius])?;
        // An odd ring count: no ring on the equator, whose two nearest
        // rings become the cylinder's ends.
        let (mut p, idx) = uv_sphere(radius, segments.max(3) | 1);
        let l = half_length.max(0.0);
        for q in &mut p {
            q.y += l * q.y.signum();
        }
        circumscribe(&mut p, &idx, |q| {
            Vec3::new(q.x, q.y - q.y.clamp(-l, l), q.z).length() - radius
        });
        Self::new("capsule", p, idx)
    }

    /// A torus around y: ring radius `major`, tube radius `minor`
    /// (non-convex); the mesh holds it.
    pub fn torus(major: f32, minor: f32, segments: u32) -> Result<Self> {
        check_dims("torus", &[major, minor])?;
        if minor >= major {
            return Err(Error::invalid(
                "torus",
                format!("tube radius {minor} must be below ring radius {major}"),
            ));
        }
        let (n, m) = (segments.max(3) * 2, segments.max(3));
        let mut p = Vec::new();
        for i in 0..n {
            let a = std::f32::consts::TAU * i as f32 / n as f32;
            for j in 0..m {
                let b = std::f32::consts::TAU * j as f32 / m as f32;
                let r = major + minor * b.cos();
                p.push(Vec3::new(r * a.cos(), minor * b.sin(), r * a.sin()));
            }
        }
        let id = |i: u32, j: u32| (i % n) * m + j % m;
        let mut idx = Vec::new();
        for i in 0..n {
            for j in 0..m {
                idx.extend([
                    id(i, j),
                    id(i, j + 1),
                    id(i + 1, j),
                    id(i, j + 1),
                    id(i + 1, j + 1),
                    id(i + 1, j),
                ]);
            }
        }
        circumscribe(&mut p, &idx, |q| {
            Vec2::new(Vec2::new(q.x, q.z).length() - major, q.y).length() - minor
        });
        Self::new("torus", p, idx)
    }

    /// Loads a Wavefront OBJ (`v` and `f` lines; polygons are fanned,
    /// negative indices allowed, texture and normal indices ignored).
    pub fn from_obj(path: &Path) -> Result<Self> {
        let text = crate::error::read_text(path)?;
        Self::parse_obj(&text, &path.display().to_string())
    }

    /// Parses Wavefront OBJ text like [`ColliderMesh::from_obj`]; `name`
    /// names the mesh in errors.
    pub fn parse_obj(text: &str, name: &str) -> Result<Self> {
        let mut positions = Vec::new();
        let mut indices = Vec::new();
        for (n, line) in text.lines().enumerate() {
            let bad = |what: String| Error::InvalidMesh {
                mesh: name.to_string(),
                reason: format!("line {}: {what}", n + 1),
            };
            let mut it = line.split_whitespace();
            match it.next() {
                Some("v") => {
                    let v: Vec<f32> = it
                        .take(3)
                        .map(|s| s.parse::<f32>())
                        .collect::<Result<_, _>>()
                        .map_err(|e| bad(format!("bad vertex: {e}")))?;
                    if v.len() != 3 {
                        return Err(bad("a vertex needs x y z".into()));
                    }
                    positions.push(Vec3::new(v[0], v[1], v[2]));
                }
                Some("f") => {
                    let mut face = Vec::new();
                    for tok in it {
                        let i: i64 = tok
                            .split('/')
                            .next()
                            .unwrap_or("")
                            .parse()
                            .map_err(|e| bad(format!("bad face index {tok:?}: {e}")))?;
                        let k = if i < 0 { positions.len() as i64 + i } else { i - 1 };
                        if k < 0 || k >= positions.len() as i64 {
                            return Err(bad(format!(
                                "face index {i} out of range ({} vertices so far)",
                                positions.len()
                            )));
                        }
                        face.push(k as u32);
                    }
                    if face.len() < 3 {
                        return Err(bad("a face needs at least 3 vertices".into()));
                    }
                    for k in 1..face.len() - 1 {
                        indices.extend([face[0], face[k], face[k + 1]]);
                    }
                }
                _ => {}
            }
        }
        Self::new(name, positions, indices)
    }
}

/// Distance from `p` to triangle `abc` (Ericson, Real-Time Collision Detection, 5.1.5).
fn point_triangle_distance(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> f32 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return p.distance(a);
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return p.distance(b);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return p.distance(a + ab * (d1 / (d1 - d3)));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return p.distance(c);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return p.distance(a + ac * (d2 / (d2 - d6)));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return p.distance(b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))));
    }
    let denom = 1.0 / (va + vb + vc);
    p.distance(a + ab * (vb * denom) + ac * (vc * denom))
}

/// Whether the ray `o + t d`, t > 0, crosses triangle `abc` (Möller-Trumbore).
fn ray_hits_triangle(o: Vec3, d: Vec3, a: Vec3, b: Vec3, c: Vec3) -> bool {
    let (e1, e2) = (b - a, c - a);
    let h = d.cross(e2);
    let det = e1.dot(h);
    if det.abs() < 1e-12 {
        return false;
    }
    let f = 1.0 / det;
    let s = o - a;
    let u = f * s.dot(h);
    if !(0.0..=1.0).contains(&u) {
        return false;
    }
    let q = s.cross(e1);
    let v = f * d.dot(q);
    if v < 0.0 || u + v > 1.0 {
        return false;
    }
    f * e2.dot(q) > 0.0
}

/// A UV sphere's positions and triangles: `segments` rings of twice as
/// many segments, its vertices on the sphere (its faces inside it).
fn uv_sphere(radius: f32, segments: u32) -> (Vec<Vec3>, Vec<u32>) {
    let (rings, seg) = (segments.max(3), segments.max(3) * 2);
    let mut p = vec![Vec3::Y * radius];
    for i in 1..rings {
        let th = std::f32::consts::PI * i as f32 / rings as f32;
        for j in 0..seg {
            let ph = std::f32::consts::TAU * j as f32 / seg as f32;
            p.push(Vec3::new(th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin()) * radius);
        }
    }
    p.push(-Vec3::Y * radius);
    let mut idx = Vec::new();
    let ring = |i: u32, j: u32| 1 + (i - 1) * seg + j % seg;
    let bottom = p.len() as u32 - 1;
    for j in 0..seg {
        idx.extend([0, ring(1, j + 1), ring(1, j)]);
        idx.extend([bottom, ring(rings - 1, j), ring(rings - 1, j + 1)]);
    }
    for i in 1..rings - 1 {
        for j in 0..seg {
            let (a, b, c, d) = (ring(i, j), ring(i, j + 1), ring(i + 1, j), ring(i + 1, j + 1));
            idx.extend([a, b, c, b, d, c]);
        }
    }
    (p, idx)
}

/// Moves the vertices of a mesh approximating the exact shape of signed
/// distance `sdf` out along their normals until none of its faces cuts
/// into the shape (tested at each face's centre, edge midpoints and the
/// points between them and the corners): the mesh then holds the shape,
/// so what the collision pushes out of the mesh is out of the shape too.
/// A UV sphere's faces otherwise cut r pi^2 / (4 n^2) into it (4.8 mm at
/// 16 rings and 0.5 m).
fn circumscribe(p: &mut [Vec3], idx: &[u32], sdf: impl Fn(Vec3) -> f32) {
    for _ in 0..16 {
        let mut normals = vec![Vec3::ZERO; p.len()];
        let mut depth = 0.0f32;
        for t in idx.chunks_exact(3) {
            let [a, b, c] = [t[0], t[1], t[2]].map(|i| p[i as usize]);
            let n = (b - a).cross(c - a);
            for &i in t {
                normals[i as usize] += n;
            }
            let centre = (a + b + c) / 3.0;
            let samples = [
                centre,
                (a + b) * 0.5,
                (b + c) * 0.5,
                (c + a) * 0.5,
                (centre + a) * 0.5,
                (centre + b) * 0.5,
                (centre + c) * 0.5,
            ];
            depth = samples.iter().fold(depth, |d, &q| d.max(-sdf(q)));
        }
        if depth <= 1e-6 {
            return;
        }
        // Each vertex far enough along its normal that each face about it
        // moves out by `depth` at least (by the least cosine between the
        // vertex's normal and its faces').
        let mut least = vec![1.0f32; p.len()];
        for t in idx.chunks_exact(3) {
            let [a, b, c] = [t[0], t[1], t[2]].map(|i| p[i as usize]);
            let n = (b - a).cross(c - a).normalize_or_zero();
            for &i in t {
                let v = normals[i as usize].normalize_or_zero();
                least[i as usize] = least[i as usize].min(n.dot(v).abs().max(0.5));
            }
        }
        for ((q, n), c) in p.iter_mut().zip(&normals).zip(&least) {
            let n = n.normalize_or_zero();
            // Outward: the winding may be either way.
            let out = if sdf(*q + n * 1e-3) >= sdf(*q - n * 1e-3) {
                n
            } else {
                -n
            };
            *q += out * (depth * 1.02 / c);
        }
    }
}

fn check_dims(shape: &'static str, dims: &[f32]) -> Result<()> {
    if dims.iter().all(|d| d.is_finite() && *d > 0.0) {
        Ok(())
    } else {
        Err(Error::invalid(
            shape,
            format!("dimensions {dims:?} must be finite and > 0"),
        ))
    }
}

/// A rigid transform with uniform scale: world = translation + rotation * (scale * object).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidTransform {
    /// Rotation (unit quaternion).
    pub rotation: Quat,
    /// Translation.
    pub translation: Vec3,
    /// Uniform scale (> 0).
    pub scale: f32,
}

impl Default for RigidTransform {
    fn default() -> Self {
        Self {
            rotation: Quat::IDENTITY,
            translation: Vec3::ZERO,
            scale: 1.0,
        }
    }
}

impl RigidTransform {
    /// A pure translation.
    pub fn at(translation: Vec3) -> Self {
        Self {
            translation,
            ..Default::default()
        }
    }

    /// Rejects NaN or infinite parts, a non-unit rotation and a scale <= 0.
    pub fn validate(&self) -> Result<()> {
        let ok = self.rotation.is_finite()
            && (self.rotation.length() - 1.0).abs() < 1e-3
            && self.translation.is_finite()
            && self.scale.is_finite()
            && self.scale > 0.0;
        if ok {
            Ok(())
        } else {
            Err(Error::invalid(
                "collider transform",
                format!("{self:?} (needs finite values, a unit rotation and scale > 0)"),
            ))
        }
    }

    /// The transform of a host's world-from-object matrix: rotation,
    /// translation and one uniform scale. A matrix with NaN, shear,
    /// perspective or unequal scales is an error (the distance cube maps
    /// are rigid).
    pub fn from_matrix(m: Mat4) -> Result<Self> {
        let fail = |why: &str| Err(Error::invalid("collider transform", format!("{why}: {m:?}")));
        if !m.is_finite() {
            return fail("not finite");
        }
        if m.row(3).abs_diff_eq(glam::Vec4::W, 1e-5) {
            let (scale, rotation, translation) = m.to_scale_rotation_translation();
            let s = scale.x;
            if s > 0.0 && (scale - Vec3::splat(s)).abs().max_element() <= 1e-3 * s {
                let t = Self {
                    rotation: rotation.normalize(),
                    translation,
                    scale: s,
                };
                // Shear survives the decomposition: the rebuilt matrix differs.
                if t.matrix().abs_diff_eq(m, 1e-3 * s.max(1.0)) {
                    t.validate()?;
                    return Ok(t);
                }
                return fail("shear is not a rigid transform");
            }
            return fail("needs one positive uniform scale");
        }
        fail("perspective is not a rigid transform")
    }

    /// World from object.
    pub fn matrix(&self) -> Mat4 {
        Mat4::from_scale_rotation_translation(Vec3::splat(self.scale), self.rotation, self.translation)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::rng::{pcg, rand01, test_seed};

    /// Random points on each built-in shape's exact surface lie inside its
    /// mesh (or on it), and the mesh is no fatter than its facets need.
    #[test]
    fn built_in_meshes_hold_their_exact_shapes() {
        let seed = test_seed("built-in meshes");
        let mut h = seed;
        let mut r = move || {
            h = pcg(h);
            rand01(h)
        };
        let (radius, l, major, minor) = (0.2 + r(), 0.1 + r(), 0.5 + r(), 0.1 + 0.3 * r());
        // How far a 12-ring mesh's faces reach into its shape: r pi^2 / 4n^2
        // of a tube of radius r, and the torus's ring of 24 chords.
        let chords = |r: f32| r * std::f32::consts::PI.powi(2) / (4.0 * 144.0);
        let ring = (major + minor) * (1.0 - (std::f32::consts::PI / 24.0).cos());
        type Surface = Box<dyn Fn(Vec3) -> Vec3>;
        let shapes: [(ColliderMesh, Surface, f32); 3] = [
            (
                ColliderMesh::sphere(radius, 12).unwrap(),
                Box::new(move |d| d * radius),
                chords(radius),
            ),
            (
                ColliderMesh::capsule(radius, l, 12).unwrap(),
                Box::new(move |d: Vec3| d * radius + Vec3::Y * l * d.y.signum()),
                chords(radius),
            ),
            (
                ColliderMesh::torus(major, minor, 12).unwrap(),
                // Angles about the ring and the tube from the direction.
                Box::new(move |d: Vec3| {
                    let (a, b) = (std::f32::consts::PI * d.x, std::f32::consts::PI * d.y);
                    Vec3::new(a.cos(), 0.0, a.sin()) * (major + minor * b.cos()) + Vec3::Y * minor * b.sin()
                }),
                // A face at the outer equator: both chords' depths.
                chords(minor) + ring,
            ),
        ];
        for (k, (mesh, surface, facets)) in shapes.iter().enumerate() {
            let mut outside = 0.0f32;
            for _ in 0..400 {
                let d = loop {
                    let d = Vec3::new(r(), r(), r()) * 2.0 - 1.0;
                    if (1e-3..=1.0).contains(&d.length_squared()) {
                        break d.normalize();
                    }
                };
                let q = surface(d);
                let s = mesh.signed_distance(q);
                assert!(s <= 1e-5, "shape {k}: {q} is {s} m outside its mesh");
                outside = outside.max(-s);
            }
            assert!(
                outside <= 2.5 * *facets,
                "shape {k}: the mesh reaches {outside} m past the shape (facets {facets})"
            );
        }
    }
}
