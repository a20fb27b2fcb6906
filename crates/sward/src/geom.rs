//! Small geometry shared by the CPU references.

use glam::Vec3;

/// Möller–Trumbore ray-triangle intersection, both faces:
/// `(t, w1, w2)` with `t >= 0` and the barycentric weights of `b` and `c`.
/// The same arithmetic as `hits_triangle` in `shaders/bake.wgsl`.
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
