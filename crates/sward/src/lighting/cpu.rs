//! CPU port of `shaders/bake.wgsl`: AO and L1 irradiance SH of one voxel.

use super::env::{env_texel, EnvMap};
use super::sh::{fibonacci_dir, ShRgb};
use super::BakeParams;
pub use crate::base::geom::{farthest_hit, hits_meshes, Occluders};
use crate::scene::Terrain;
use glam::Vec3;

fn sky_around(p: &BakeParams) -> bool {
    p.sky_centre[3] != 0.0
}

/// Under an around sky the heightfield is no occluder.
fn hits_terrain(p: &BakeParams, terrain: &Terrain, o: Vec3, d: Vec3) -> bool {
    if sky_around(p) {
        return false;
    }
    let mut t = 0.05f32;
    let lo = terrain.origin;
    let hi = terrain.origin + terrain.size;
    for _ in 0..512 {
        let q = o + d * t;
        if q.x < lo.x || q.z < lo.y || q.x > hi.x || q.z > hi.y || t > p.max_distance {
            // Beyond the terrain the ground goes on: a descending ray meets it.
            return d.y < 0.0;
        }
        let h = terrain.height(glam::Vec2::new(q.x, q.z));
        if q.y < h {
            return true;
        }
        t += ((q.y - h) * 0.5).clamp(0.05, 2.0);
    }
    false
}

/// Up at `q`: world up, or away from the centre the sky surrounds.
/// Mirrors `sky_up` in `shaders/sky_frame.wgsl`.
pub fn sky_up(p: &BakeParams, q: Vec3) -> Vec3 {
    let r = q - Vec3::from_slice(&p.sky_centre[..3]);
    if !sky_around(p) || r.length_squared() < 1e-12 {
        return Vec3::Y;
    }
    r.normalize()
}

/// `d` turned by the rotation that takes `up` to world up along their
/// great circle (the environment's zenith overhead). Mirrors
/// `to_sky_frame` in `shaders/sky_frame.wgsl`.
pub fn to_sky_frame(d: Vec3, up: Vec3) -> Vec3 {
    turn_about_up(d, up, 1.0)
}

/// The inverse of [`to_sky_frame`]: world up turned to `up`. Mirrors
/// `from_sky_frame` in `shaders/sky_frame.wgsl`.
pub fn from_sky_frame(d: Vec3, up: Vec3) -> Vec3 {
    turn_about_up(d, up, -1.0)
}

/// Rodrigues about `up` x Y by the angle between them, times `sign`.
fn turn_about_up(d: Vec3, up: Vec3, sign: f32) -> Vec3 {
    let (c, s) = (up.y, (up.x * up.x + up.z * up.z).sqrt());
    if s < 1e-6 {
        // Up is world up or straight down: no axis; half a turn about x.
        return if c > 0.0 { d } else { Vec3::new(d.x, -d.y, -d.z) };
    }
    let k = Vec3::new(-up.z, 0.0, up.x) / s;
    d * c + k.cross(d) * (s * sign) + k * k.dot(d) * (1.0 - c)
}

/// World position of voxel `v` as the bake samples it: one under the
/// ground (the heightfield, or under an around sky the ground mesh's
/// outermost surface out from the centre) samples just above it.
pub fn voxel_position(p: &BakeParams, terrain: &Terrain, occ: &Occluders, v: [u32; 3]) -> Vec3 {
    let res = Vec3::new(p.res[0] as f32, p.res[1] as f32, p.res[2] as f32);
    let mut q = Vec3::from_slice(&p.volume_min[..3])
        + (Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32) + 0.5) / res * Vec3::from_slice(&p.volume_size[..3]);
    if !sky_around(p) {
        q.y = q.y.max(terrain.height(glam::Vec2::new(q.x, q.z)) + p.surface_offset);
        return q;
    }
    let (up, o) = (sky_up(p, q), Vec3::from_slice(&p.sky_centre[..3]));
    let out = farthest_hit(occ, p.ground_meshes[0] as usize, o, up) + p.surface_offset;
    if (q - o).dot(up) < out {
        q = o + up * out;
    }
    q
}

/// AO and irradiance SH of voxel `v`.
pub fn bake_voxel(p: &BakeParams, terrain: &Terrain, env: &EnvMap, occ: &Occluders, v: [u32; 3]) -> (f32, ShRgb) {
    let pos = voxel_position(p, terrain, occ, v);
    let up = sky_up(p, pos);
    let n = p.res[3];
    let weight = 4.0 * std::f32::consts::PI / n as f32;
    let (mut open_w, mut all_w) = (0.0f32, 0.0f32);
    let mut sh = ShRgb::default();
    for i in 0..n {
        let d = fibonacci_dir(i, n);
        let open = !hits_terrain(p, terrain, pos, d) && !hits_meshes(occ, pos, d);
        let rise = d.dot(up);
        if rise > 0.0 {
            all_w += rise;
            if open {
                open_w += rise;
            }
        }
        if open {
            let e = to_sky_frame(d, up);
            sh.add(d, env.texels[env_texel(e, env.width, env.height) as usize], weight);
        }
    }
    (open_w / all_w.max(1e-6), sh)
}

/// Sun rays per voxel (a narrow cone), as `SUN_RAYS` in `shaders/bake.wgsl`.
pub const SUN_RAYS: u32 = 8;

/// Fraction of the sun cone's rays from voxel `v` that reach the sky.
pub fn sun_visibility(p: &BakeParams, terrain: &Terrain, occ: &Occluders, v: [u32; 3]) -> f32 {
    let pos = voxel_position(p, terrain, occ, v);
    let sun = Vec3::from_slice(&p.sun_dir[..3]);
    (0..SUN_RAYS)
        .filter(|&k| {
            let d = (sun + 0.06 * fibonacci_dir(k, SUN_RAYS)).normalize();
            !hits_terrain(p, terrain, pos, d) && !hits_meshes(occ, pos, d)
        })
        .count() as f32
        / SUN_RAYS as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sky_frame_puts_up_overhead_and_keeps_angles() {
        let ups = [
            Vec3::Y,
            Vec3::NEG_Y,
            Vec3::X,
            Vec3::new(0.3, -0.9, 0.2).normalize(),
            Vec3::new(1e-4, -1.0, 0.0).normalize(),
            Vec3::new(-0.5, 0.1, 0.8).normalize(),
        ];
        let others = [Vec3::Z, Vec3::new(0.6, 0.0, -0.8), Vec3::new(0.2, 0.7, 0.3).normalize()];
        for up in ups {
            assert!(
                to_sky_frame(up, up).distance(Vec3::Y) < 1e-4,
                "up {up} goes to {}",
                to_sky_frame(up, up)
            );
            for d in others {
                let e = to_sky_frame(d, up);
                assert!((e.length() - 1.0).abs() < 1e-5, "up {up}: |{e}|");
                // A rotation: the angle to up is the angle to the zenith.
                assert!((e.y - d.dot(up)).abs() < 1e-5, "up {up}, d {d}: {e}");
            }
            // Orientation kept (a rotation, not a mirror).
            let (a, b) = (to_sky_frame(others[0], up), to_sky_frame(others[1], up));
            let c = to_sky_frame(others[0].cross(others[1]), up);
            assert!(a.cross(b).distance(c) < 1e-4, "up {up}: mirrored");
        }
    }
}
