//! Lasting trails (issue 30): the compact deformation state of a clump that
//! left contact. The paper keeps a deformed clump's refined mesh in the
//! slot pool until it has recovered (§5.5, §7), so the pool bounds every
//! trail. Here the pool holds only clumps in contact: when one leaves
//! contact (or gets no slot), its pose is kept in 8 bytes beside the clump
//! (the bent card's up direction and the simulation clock at that moment)
//! and drawn through the card path as a bent card, recovering over the
//! recover time by eq. (8)'s time-based form. Mirrors the trail functions
//! of `shaders/pose.wgsl`.

use glam::{Vec2, Vec3};

/// One clump's trail. Mirrors `vec2<u32>` of the trail buffer.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Trail {
    /// The bent card's up edge ([`pack_dir`]): its direction, octahedral,
    /// 12 bits an axis, and its length as a share of the card's, 8 bits.
    pub dir: u32,
    /// Bits of the simulation clock (s, f32) when the trail was made; 0: none.
    pub since: u32,
}

fn sign_not_zero(v: Vec2) -> Vec2 {
    Vec2::new(if v.x >= 0.0 { 1.0 } else { -1.0 }, if v.y >= 0.0 { 1.0 } else { -1.0 })
}

fn oct_fold(p: Vec2) -> Vec2 {
    (Vec2::ONE - Vec2::new(p.y, p.x).abs()) * sign_not_zero(p)
}

/// `pack_trail_dir`: a unit vector, octahedral about +y, 12 bits an axis,
/// and `share` in [0, 1] in the top 8 bits.
pub fn pack_dir(d: Vec3, share: f32) -> u32 {
    let mut p = Vec2::new(d.x, d.z) / (d.x.abs() + d.y.abs() + d.z.abs());
    if d.y < 0.0 {
        p = oct_fold(p);
    }
    let q = |x: f32| ((x * 0.5 + 0.5).clamp(0.0, 1.0) * 4095.0).round() as u32;
    q(p.x) | q(p.y) << 12 | ((share.clamp(0.0, 1.0) * 255.0).round() as u32) << 24
}

/// `trail_share`: the share of [`pack_dir`].
pub fn unpack_share(w: u32) -> f32 {
    (w >> 24) as f32 / 255.0
}

/// `trail_dir`: the unit vector of [`pack_dir`].
pub fn unpack_dir(w: u32) -> Vec3 {
    let p = Vec2::new((w & 0xfff) as f32, ((w >> 12) & 0xfff) as f32) / 4095.0 * 2.0 - Vec2::ONE;
    let mut v = Vec3::new(p.x, 1.0 - p.x.abs() - p.y.abs(), p.y);
    if v.y < 0.0 {
        let q = oct_fold(Vec2::new(v.x, v.z));
        v.x = q.x;
        v.z = q.y;
    }
    v.normalize()
}

impl Trail {
    /// No trail: the clump stands in its wind pose.
    pub const NONE: Trail = Trail { dir: 0, since: 0 };

    /// A trail whose card's up edge points along `dir`, `share` of the
    /// card's length, made at simulation clock `clock` (> 0).
    pub fn new(dir: Vec3, share: f32, clock: f32) -> Self {
        Self {
            dir: pack_dir(dir, share),
            since: clock.max(1e-30).to_bits(),
        }
    }

    /// `trail_weight`: the share of the bent pose at `clock`, eq. (8) in
    /// its time-based form, t^3 with t the recover time left (1 when made,
    /// 0 after `duration` seconds); 0 without a trail or a duration.
    pub fn weight(&self, clock: f32, duration: f32) -> f32 {
        if self.since == 0 || duration <= 0.0 {
            return 0.0;
        }
        let t = (1.0 - (clock - f32::from_bits(self.since)) / duration).clamp(0.0, 1.0);
        t * t * t
    }
}

/// `trail_up`: the up edge of a card of wind-posed up edge `rest`, blended
/// toward the trail's edge `bent` by `w`.
pub fn bent_up(rest: Vec3, bent: Vec3, w: f32) -> Vec3 {
    rest.lerp(bent, w)
}

/// `refined_trail_dir` / `mesh_trail_dir`: the bent card's up edge of a
/// refined mesh (`rows` x `cols`, row 0 on the ground) of a clump standing
/// along `up`, `height` tall: from its root row to its top row; a blade
/// pressed nearly onto its root lies flat toward the side its free
/// vertices lean to instead of standing up.
/// The second value is the length of the card's up edge as a share of the
/// card's (`height` plus its sink below the root): the mesh's root row to
/// its top row, so the card ends where the pushed blade does.
pub fn mesh_dir(vertices: &[Vec3], (rows, cols): (u32, u32), up: Vec3, height: f32) -> (Vec3, f32) {
    let (n, cols) = ((rows * cols) as usize, cols as usize);
    let sum = |r: std::ops::Range<usize>| vertices[r].iter().copied().sum::<Vec3>();
    let bottom = sum(0..cols) / cols as f32;
    let top = sum(n - cols..n) / cols as f32;
    let free = sum(cols..n) / (n - cols) as f32;
    let card = (height * (1.0 + crate::shaders::constants::ROOT_SINK)).max(1e-6);
    let d = top - bottom;
    let share = d.length() / card;
    if share > 0.25 {
        return (d / d.length(), share);
    }
    let rise = (d.dot(up) / card).clamp(0.0, 1.0);
    let flat = |v: Vec3| v - up * v.dot(up);
    let mut side = flat(free - bottom);
    if side.length() < 1e-4 * height {
        side = flat(d);
    }
    if side.length() < 1e-4 * height {
        side = crate::field::clump::surface_tangent(up);
    }
    (
        (side.normalize() * (1.0 - rise * rise).sqrt() + up * rise).normalize(),
        share,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn directions_survive_packing_within_a_thousandth() {
        let mut s = 12345u32;
        for _ in 0..2000 {
            let mut r = || {
                s = s.wrapping_mul(747796405).wrapping_add(2891336453);
                (s >> 8) as f32 / 16777216.0 * 2.0 - 1.0
            };
            let d = Vec3::new(r(), r(), r()).normalize_or(Vec3::Y);
            let back = unpack_dir(pack_dir(d, 0.5));
            assert!(back.distance(d) < 2e-3, "{d} -> {back}");
            assert!((unpack_share(pack_dir(d, 0.3)) - 0.3).abs() < 2e-3);
        }
    }

    #[test]
    fn a_blade_pressed_straight_down_lies_flat() {
        // 5 x 3, every free vertex pushed onto the root row.
        let mut v = vec![Vec3::ZERO; 15];
        for (k, p) in v.iter_mut().enumerate() {
            *p = Vec3::new((k % 3) as f32 * 0.1, if k < 3 { 0.0 } else { 0.01 }, 0.0);
        }
        let (d, share) = mesh_dir(&v, (5, 3), Vec3::Y, 0.5);
        assert!(d.y.abs() < 0.05 && share < 0.1, "{d} {share}");
        let upright: Vec<Vec3> = (0..15)
            .map(|k| Vec3::new((k % 3) as f32 * 0.1, (k / 3) as f32 * 0.125, 0.0))
            .collect();
        let (d, share) = mesh_dir(&upright, (5, 3), Vec3::Y, 0.5);
        assert!(d.y > 0.999 && share > 0.85, "{d} {share}");
    }

    #[test]
    fn a_trail_fades_over_the_recover_time() {
        let t = Trail::new(Vec3::X, 1.0, 100.0);
        assert_eq!(t.weight(100.0, 3600.0), 1.0);
        assert!((t.weight(1900.0, 3600.0) - 0.125).abs() < 1e-6);
        assert_eq!(t.weight(3700.0, 3600.0), 0.0);
        assert_eq!(Trail::NONE.weight(5.0, 10.0), 0.0);
        let rest = Vec3::new(0.0, 0.5, 0.0);
        assert!((bent_up(rest, Vec3::new(0.4, 0.0, 0.0), 1.0) - Vec3::new(0.4, 0.0, 0.0)).length() < 1e-6);
        assert_eq!(bent_up(rest, Vec3::X, 0.0), rest);
    }
}
