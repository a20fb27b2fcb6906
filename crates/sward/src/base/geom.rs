//! Small geometry shared by the CPU references: boxes, ray-triangle tests.

use glam::Vec3;

/// Möller–Trumbore ray-triangle intersection, both faces:
/// `(t, w1, w2)` with `t >= 0` and the barycentric weights of `b` and `c`.
/// The same arithmetic as `triangle_distance` in `shaders/bake.wgsl`.
pub fn ray_triangle(o: Vec3, d: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Option<(f32, f32, f32)> {
    let (e1, e2) = (b - a, c - a);
    let p = d.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-10 {
        return None;
    }
    let s = o - a;
    let w1 = s.dot(p) / det;
    let q = s.cross(e1);
    let w2 = d.dot(q) / det;
    let t = e2.dot(q) / det;
    (w1 >= 0.0 && w2 >= 0.0 && w1 + w2 <= 1.0 && t >= 0.0).then_some((t, w1, w2))
}

/// An axis-aligned box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Smallest corner.
    pub min: Vec3,
    /// Largest corner.
    pub max: Vec3,
}

impl Aabb {
    /// The empty box (union identity).
    pub const EMPTY: Aabb = Aabb {
        min: Vec3::splat(f32::INFINITY),
        max: Vec3::splat(f32::NEG_INFINITY),
    };

    /// Smallest box holding the points (EMPTY for none).
    pub fn of_points(points: &[Vec3]) -> Aabb {
        points.iter().fold(Aabb::EMPTY, |b, &p| Aabb {
            min: b.min.min(p),
            max: b.max.max(p),
        })
    }

    /// Smallest box holding both.
    pub fn union(&self, o: &Aabb) -> Aabb {
        Aabb {
            min: self.min.min(o.min),
            max: self.max.max(o.max),
        }
    }

    /// Centre point.
    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }

    /// Whether `o` lies inside (borders included).
    pub fn contains(&self, o: &Aabb) -> bool {
        self.min.cmple(o.min).all() && self.max.cmpge(o.max).all()
    }

    /// Whether the point lies inside (borders included).
    pub fn contains_point(&self, p: Vec3) -> bool {
        self.min.cmple(p).all() && self.max.cmpge(p).all()
    }
}

/// Static geometry as the bake sees it: world triangles and per-mesh
/// bounding spheres with their triangle ranges.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Occluders {
    /// Triangle corners, three per triangle.
    pub triangles: Vec<Vec3>,
    /// (centre, radius) per mesh.
    pub spheres: Vec<(Vec3, f32)>,
    /// (first triangle, count) per mesh.
    pub ranges: Vec<(u32, u32)>,
}

/// Whether the ray from `o` along `d` may meet the sphere (`centre`,
/// `radius`): it starts inside or the sphere lies ahead and within reach.
fn may_meet_sphere(centre: Vec3, radius: f32, o: Vec3, d: Vec3) -> bool {
    let oc = o - centre;
    let b = oc.dot(d);
    let cc = oc.dot(oc) - radius * radius;
    !(cc > 0.0 && (b > 0.0 || b * b < cc))
}

/// The meshes from `first` on that the ray may meet, as their triangles.
fn triangles_near<'a>(occ: &'a Occluders, first: usize, o: Vec3, d: Vec3) -> impl Iterator<Item = &'a [Vec3]> + 'a {
    occ.spheres
        .iter()
        .zip(&occ.ranges)
        .skip(first)
        .filter(move |(&(c, r), _)| may_meet_sphere(c, r, o, d))
        .flat_map(move |(_, &(first, count))| {
            (first..first + count).map(move |k| &occ.triangles[3 * k as usize..3 * k as usize + 3])
        })
}

/// Whether the ray from `o` along `d` hits a static mesh.
pub fn hits_meshes(occ: &Occluders, o: Vec3, d: Vec3) -> bool {
    triangles_near(occ, 0, o, d).any(|t| ray_triangle(o, d, t[0], t[1], t[2]).is_some_and(|(t, _, _)| t > 1e-4))
}

/// The farthest the ray from `o` along `d` meets the meshes from `first`
/// on (0 when it meets none). Mirrors `farthest_ground` in
/// `shaders/bake.wgsl`.
pub fn farthest_hit(occ: &Occluders, first: usize, o: Vec3, d: Vec3) -> f32 {
    triangles_near(occ, first, o, d)
        .filter_map(|t| ray_triangle(o, d, t[0], t[1], t[2]))
        .fold(0.0, |far, (t, _, _)| far.max(t))
}
