//! Trimmed billboards: each clump image's quad is replaced by a convex
//! polygon of at most [`OUTLINE_VERTICES`] vertices around every texel
//! that can be visible, so the GPU stops shading the transparent corners.
//!
//! "Can be visible" is conservative: a texel of any mip level up to
//! [`TRIM_MAX_LOD`] with alpha above zero, grown by one texel of its level
//! for the bilinear filter's reach. The quad pass draws the polygon only
//! where its own estimate of the mip level stays below that bound (near
//! clumps, where the pixels are) and the full quad elsewhere.

use glam::Vec2;

/// Vertices of an outline; shorter ones repeat their last vertex.
pub const OUTLINE_VERTICES: usize = crate::shaders::constants::OUTLINE_VERTICES as usize;

/// Finest mip levels an outline contains (the quad pass mirrors it as
/// `TRIM_MAX_LOD` in `constants.wgsl`).
pub use crate::shaders::constants::TRIM_MAX_LOD;

/// A convex polygon in texture coordinates (u right, v down), counter-
/// clockwise in that frame, as a fan from its first vertex.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outline(pub [Vec2; OUTLINE_VERTICES]);

impl Outline {
    /// The whole image.
    pub const FULL: Self = Self([
        Vec2::new(0.0, 0.0),
        Vec2::new(0.0, 1.0),
        Vec2::new(1.0, 1.0),
        Vec2::new(1.0, 0.0),
        Vec2::new(1.0, 0.0),
        Vec2::new(1.0, 0.0),
        Vec2::new(1.0, 0.0),
        Vec2::new(1.0, 0.0),
    ]);

    /// The outline of one image from its mip chain (RGBA8 levels, level 0
    /// `size` px square): every texel with alpha > 0 of levels
    /// 0..=`max_lod`, grown by one texel of its level.
    pub fn of_mips(levels: &[Vec<u8>], size: u32, max_lod: u32) -> Self {
        let mut points = Vec::new();
        for (l, level) in levels.iter().enumerate().take(max_lod as usize + 1) {
            let s = (size >> l).max(1);
            row_extremes(level, s, &mut points);
        }
        if points.is_empty() {
            // Fully transparent: nothing to draw; a degenerate fan.
            return Self([Vec2::ZERO; OUTLINE_VERTICES]);
        }
        let hull = convex_hull(points);
        Self::from_polygon(&reduce(hull, OUTLINE_VERTICES))
    }

    fn from_polygon(p: &[Vec2]) -> Self {
        if p.len() > OUTLINE_VERTICES || p.len() < 3 {
            return Self::FULL;
        }
        let mut v = [*p.last().unwrap(); OUTLINE_VERTICES];
        v[..p.len()].copy_from_slice(p);
        Self(v)
    }

    /// Area in texture space (the full image is 1).
    pub fn area(&self) -> f32 {
        let p = &self.0;
        let mut a = 0.0;
        for i in 0..OUTLINE_VERTICES {
            let (u, v) = (p[i], p[(i + 1) % OUTLINE_VERTICES]);
            a += u.perp_dot(v);
        }
        0.5 * a.abs()
    }

    /// Whether uv lies inside (or on) the polygon, `eps` of slack.
    pub fn contains(&self, uv: Vec2, eps: f32) -> bool {
        let p = &self.0;
        (0..OUTLINE_VERTICES).all(|i| {
            let (a, b) = (p[i], p[(i + 1) % OUTLINE_VERTICES]);
            let e = b - a;
            // Repeated vertices give zero-length edges: no constraint.
            e.length_squared() < 1e-12 || e.perp_dot(uv - a) >= -eps * e.length()
        })
    }

    /// As the quad pass reads it: four `vec4`s of two vertices each.
    pub fn gpu(&self) -> [[f32; 4]; OUTLINE_VERTICES / 2] {
        std::array::from_fn(|i| {
            let (a, b) = (self.0[2 * i], self.0[2 * i + 1]);
            [a.x, a.y, b.x, b.y]
        })
    }
}

/// For each row of a level (`s` texels square), the corners of the first
/// and last texel with alpha > 0, grown by one texel and clamped to the image.
fn row_extremes(level: &[u8], s: u32, out: &mut Vec<Vec2>) {
    let texel = 1.0 / s as f32;
    for y in 0..s {
        let row = &level[(y * s * 4) as usize..((y + 1) * s * 4) as usize];
        let alpha = |x: u32| row[(x * 4 + 3) as usize] > 0;
        let (Some(first), Some(last)) = ((0..s).find(|&x| alpha(x)), (0..s).rev().find(|&x| alpha(x))) else {
            continue;
        };
        let (y0, y1) = (((y as f32 - 1.0) * texel).max(0.0), ((y as f32 + 2.0) * texel).min(1.0));
        let (x0, x1) = (
            ((first as f32 - 1.0) * texel).max(0.0),
            ((last as f32 + 2.0) * texel).min(1.0),
        );
        out.extend([
            Vec2::new(x0, y0),
            Vec2::new(x0, y1),
            Vec2::new(x1, y0),
            Vec2::new(x1, y1),
        ]);
    }
}

/// Andrew's monotone chain; counter-clockwise in (u, v), no collinear points.
fn convex_hull(mut p: Vec<Vec2>) -> Vec<Vec2> {
    p.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let cross = |o: Vec2, a: Vec2, b: Vec2| (a - o).perp_dot(b - o);
    let mut hull: Vec<Vec2> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &Vec2>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &q in iter {
            while hull.len() >= start + 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0 {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    hull
}

/// Shrinks a convex polygon to at most `k` vertices that still contain it:
/// repeatedly drops the edge whose two neighbours, extended to meet, add
/// the least area, keeping the meeting point inside the unit square.
fn reduce(mut p: Vec<Vec2>, k: usize) -> Vec<Vec2> {
    while p.len() > k {
        let n = p.len();
        let mut best: Option<(f32, usize, Vec2)> = None;
        for i in 0..n {
            let (a, b, c, d) = (p[(i + n - 1) % n], p[i], p[(i + 1) % n], p[(i + 2) % n]);
            let Some(x) = extend_to_meet(a, b, c, d) else { continue };
            let inside = (-1e-6..=1.0 + 1e-6).contains(&x.x) && (-1e-6..=1.0 + 1e-6).contains(&x.y);
            let added = 0.5 * (x - b).perp_dot(c - b).abs();
            if inside && best.is_none_or(|(area, _, _)| added < area) {
                best = Some((added, i, x.clamp(Vec2::ZERO, Vec2::ONE)));
            }
        }
        let Some((_, i, x)) = best else {
            return vec![Vec2::ZERO, Vec2::Y, Vec2::ONE, Vec2::X];
        };
        // b = p[i] and c = p[i + 1] become x.
        p[i] = x;
        p.remove((i + 1) % n);
    }
    p
}

/// Where the ray a->b (beyond b) meets the ray d->c (beyond c), if the two
/// edges converge there.
fn extend_to_meet(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> Option<Vec2> {
    let (r, s) = (b - a, c - d);
    let denom = r.perp_dot(s);
    if denom.abs() < 1e-12 {
        return None;
    }
    // b + t r = c + u s, t >= 0 and u >= 0.
    let t = (c - b).perp_dot(s) / denom;
    let u = (c - b).perp_dot(r) / denom;
    (t >= 0.0 && u >= 0.0).then_some(b + r * t)
}

/// Whether the GPU's mip level over quad `q` (corners bottom-left,
/// bottom-right, top-left, top-right) stays below [`TRIM_MAX_LOD`] with a
/// level of margin, so the outline holds there: the screen-space Jacobian
/// of the quad's texture mapping in a `viewport` (pixels) for images of
/// `texels` px. Mirrors `outline_holds` in `shaders/grass.wgsl`.
pub fn outline_holds(q: &[glam::Vec3; 4], view_proj: glam::Mat4, viewport: Vec2, texels: f32) -> bool {
    if viewport.x <= 0.0 {
        return false;
    }
    let clip = |p: glam::Vec3| view_proj * p.extend(1.0);
    let (c0, c1, c2) = (clip(q[0]), clip(q[1]), clip(q[2]));
    if c0.w.min(c1.w).min(c2.w) <= 1e-4 {
        return false;
    }
    let half = 0.5 * viewport;
    let screen = |c: glam::Vec4| Vec2::new(c.x, c.y) / c.w * half;
    let s0 = screen(c0);
    let (eu, ev) = (screen(c1) - s0, screen(c2) - s0);
    let det = eu.perp_dot(ev).abs();
    if det < 1e-6 {
        return false;
    }
    let rho = texels * Vec2::new(ev.y, eu.y).length().max(Vec2::new(ev.x, eu.x).length()) / det;
    rho.log2() + 1.0 <= TRIM_MAX_LOD as f32
}
