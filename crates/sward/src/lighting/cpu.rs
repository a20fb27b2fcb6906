//! CPU port of `shaders/bake.wgsl`: AO and L1 irradiance SH of one voxel.

use super::env::{env_texel, EnvMap};
use super::sh::{fibonacci_dir, ShRgb};
use super::BakeParams;
pub use crate::base::geom::{hits_meshes, Occluders};
use crate::scene::Terrain;
use glam::Vec3;

fn hits_terrain(t_: &Terrain, p: Vec3, d: Vec3, max_distance: f32) -> bool {
    let mut t = 0.05f32;
    let lo = t_.origin;
    let hi = t_.origin + t_.size;
    for _ in 0..512 {
        let q = p + d * t;
        if q.x < lo.x || q.z < lo.y || q.x > hi.x || q.z > hi.y || t > max_distance {
            // Beyond the terrain the ground goes on: a descending ray meets it.
            return d.y < 0.0;
        }
        let h = t_.height(glam::Vec2::new(q.x, q.z));
        if q.y < h {
            return true;
        }
        t += ((q.y - h) * 0.5).clamp(0.05, 2.0);
    }
    false
}

/// World position of voxel `v` as the bake samples it.
pub fn voxel_position(p: &BakeParams, terrain: &Terrain, v: [u32; 3]) -> Vec3 {
    let res = Vec3::new(p.res[0] as f32, p.res[1] as f32, p.res[2] as f32);
    let mut q = Vec3::from_slice(&p.volume_min[..3])
        + (Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32) + 0.5) / res * Vec3::from_slice(&p.volume_size[..3]);
    q.y = q.y.max(terrain.height(glam::Vec2::new(q.x, q.z)) + p.surface_offset);
    q
}

/// AO and irradiance SH of voxel `v`.
pub fn bake_voxel(p: &BakeParams, terrain: &Terrain, env: &EnvMap, occ: &Occluders, v: [u32; 3]) -> (f32, ShRgb) {
    let pos = voxel_position(p, terrain, v);
    let n = p.res[3];
    let weight = 4.0 * std::f32::consts::PI / n as f32;
    let (mut open_w, mut all_w) = (0.0f32, 0.0f32);
    let mut sh = ShRgb::default();
    for i in 0..n {
        let d = fibonacci_dir(i, n);
        let open = !hits_terrain(terrain, pos, d, p.max_distance) && !hits_meshes(occ, pos, d);
        if d.y > 0.0 {
            all_w += d.y;
            if open {
                open_w += d.y;
            }
        }
        if open {
            sh.add(d, env.texels[env_texel(d, env.width, env.height) as usize], weight);
        }
    }
    (open_w / all_w.max(1e-6), sh)
}

/// Sun rays per voxel (a narrow cone), as `SUN_RAYS` in `shaders/bake.wgsl`.
pub const SUN_RAYS: u32 = 8;

/// Fraction of the sun cone's rays from voxel `v` that reach the sky.
pub fn sun_visibility(p: &BakeParams, terrain: &Terrain, occ: &Occluders, v: [u32; 3]) -> f32 {
    let pos = voxel_position(p, terrain, v);
    let sun = Vec3::from_slice(&p.sun_dir[..3]);
    (0..SUN_RAYS)
        .filter(|&k| {
            let d = (sun + 0.06 * fibonacci_dir(k, SUN_RAYS)).normalize();
            !hits_terrain(terrain, pos, d, p.max_distance) && !hits_meshes(occ, pos, d)
        })
        .count() as f32
        / SUN_RAYS as f32
}
