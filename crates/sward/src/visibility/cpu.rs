//! CPU port of `cull_clumps.wgsl` and `cull_refined.wgsl`, the reference of
//! the GPU-versus-CPU tests.

use super::gpu_types::{stage, tile_state, CullCounters, CullParams, TileRecord};
use super::hiz::cpu::Level;
use super::lod;
use crate::field::clump::unpack2x16float;
use crate::field::trail::Trail;
use crate::render::FrameUniform;
use crate::sim::gpu_types::SlotInfo;
use crate::Clump;
use glam::{Mat4, Vec3, Vec4};

const NO_SLOT: u32 = u32::MAX;

/// What the clump cull kernel produces.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CullResult {
    /// `tile_state` per tile.
    pub tile_state: Vec<u32>,
    /// Drawn clump indices, ascending (the GPU's order is not fixed).
    pub visible: Vec<u32>,
    /// Counters.
    pub counters: CullCounters,
}

fn planes(p: &CullParams) -> [Vec4; 6] {
    p.planes.map(Vec4::from_array)
}

/// `sphere_in_planes`.
pub fn sphere_in_planes(planes: &[Vec4; 6], c: Vec3, r: f32) -> bool {
    planes.iter().all(|p| p.truncate().dot(c) + p.w >= -r)
}

/// `box_in_planes`.
pub fn box_in_planes(planes: &[Vec4; 6], lo: Vec3, hi: Vec3) -> bool {
    planes.iter().all(|p| {
        let n = p.truncate();
        n.dot(Vec3::select(n.cmpge(Vec3::ZERO), hi, lo)) + p.w >= 0.0
    })
}

fn ceil_log2(n: u32) -> u32 {
    if n <= 1 {
        0
    } else {
        32 - (n - 1).leading_zeros()
    }
}

/// `box_occluded`: whether the box lies behind the pyramid's occluders
/// (`reverse_z`: the view-projection maps near to 1; the pyramid is standard).
pub fn box_occluded(view_proj: Mat4, reverse_z: bool, hiz: &[Level], lo: Vec3, hi: Vec3) -> bool {
    let mut rmin = glam::Vec2::splat(1e30);
    let mut rmax = glam::Vec2::splat(-1e30);
    let mut zmin = 1.0f32;
    for i in 0..8u32 {
        let p = Vec3::select(glam::BVec3::new(i & 1 != 0, i & 2 != 0, i & 4 != 0), hi, lo);
        let clip = view_proj * p.extend(1.0);
        if clip.w <= 1e-5 {
            return false;
        }
        let ndc = clip.truncate() / clip.w;
        rmin = rmin.min(ndc.truncate());
        rmax = rmax.max(ndc.truncate());
        zmin = zmin.min(if reverse_z { 1.0 - ndc.z } else { ndc.z });
    }
    if zmin <= 0.0 {
        return false;
    }
    let size = glam::Vec2::new(hiz[0].width as f32, hiz[0].height as f32);
    let a = (glam::Vec2::new(rmin.x * 0.5 + 0.5, 0.5 - rmax.y * 0.5) * size)
        .clamp(glam::Vec2::ZERO, size - 1.0)
        .as_uvec2();
    let b = (glam::Vec2::new(rmax.x * 0.5 + 0.5, 0.5 - rmin.y * 0.5) * size)
        .clamp(glam::Vec2::ZERO, size - 1.0)
        .as_uvec2();
    let level = ceil_log2((b.x - a.x).max(b.y - a.y) + 1).min(hiz.len() as u32 - 1);
    let l = &hiz[level as usize];
    let top = glam::UVec2::new(l.width - 1, l.height - 1);
    let (la, lb) = ((a >> level).min(top), (b >> level).min(top));
    let mut zmax = 0.0f32;
    for y in la.y..=lb.y {
        for x in la.x..=lb.x {
            zmax = zmax.max(l.at(x, y));
        }
    }
    zmin > zmax
}

/// Why a clump is not drawn (`REASON_*`), `None` = drawn.
fn clump_reason(
    frame: &FrameUniform,
    p: &CullParams,
    (clumps, trails): (&[Clump], &[Trail]),
    ci: u32,
) -> Option<usize> {
    let c = &clumps[ci as usize];
    if c.slot != NO_SLOT && frame.refined_drawn == 1 {
        return Some(0);
    }
    let trail = trails[ci as usize];
    let mut q = c.posed_corners(&frame.wind, trail, frame.sim_clock, frame.trail_duration);
    let eye = Vec3::from_slice(&frame.camera_pos[..3]);
    let root = c.root();
    if p.stages & stage::LOD != 0 {
        let s = lod::scale(frame.lod, ci, eye.distance(root));
        if s <= 0.0 {
            return Some(1);
        }
        q = q.map(|v| root + (v - root) * s);
    }
    let center = 0.5 * (q[0] + q[3]);
    if p.stages & stage::CLUMP_FRUSTUM != 0 {
        let r = (q[0] - center).length().max((q[1] - center).length()) + p.margin;
        if !sphere_in_planes(&planes(p), center, r) {
            return Some(2);
        }
    }
    // A clump with crossed quads is never seen only edge-on.
    let crossed = frame.crossed_quads > 1 && eye.distance(root) < frame.crossed_distance;
    if p.stages & stage::EDGE_ON != 0 && !crossed {
        let n = (q[1] - q[0]).cross(q[2] - q[0]);
        let v = center - eye;
        if n.dot(v).abs() < p.edge_cos * n.length() * v.length() {
            return Some(3);
        }
    }
    None
}

/// `cull_clumps.wgsl` over every tile.
/// `clumps` and their lasting `trails` as [`crate::Field::read_clumps`] and
/// [`crate::Field::read_trails`] give them.
pub fn cull_clumps(
    frame: &FrameUniform,
    p: &CullParams,
    tiles: &[TileRecord],
    clumps: (&[Clump], &[Trail]),
    hiz: &[Level],
) -> CullResult {
    let mut out = CullResult::default();
    let c = &mut out.counters;
    let vp = frame.view_proj();
    for t in tiles {
        if t.first == crate::shaders::constants::VACANT_TILE {
            // Not written by the kernel: a vacant slot keeps its last state.
            out.tile_state.push(tile_state::CULLED_FRUSTUM);
            continue;
        }
        let (lo, hi) = (Vec3::from_array(t.bounds_min), Vec3::from_array(t.bounds_max));
        let state = if p.stages & stage::TILE_FRUSTUM != 0 && !box_in_planes(&planes(p), lo, hi) {
            c.tiles_frustum += 1;
            tile_state::CULLED_FRUSTUM
        } else if p.stages & stage::OCCLUSION != 0 && box_occluded(vp, p.reverse_z != 0, hiz, lo, hi) {
            c.tiles_occluded += 1;
            tile_state::OCCLUDED
        } else {
            c.tiles_visible += 1;
            c.clumps_tested += t.count;
            tile_state::VISIBLE
        };
        out.tile_state.push(state);
        if state != tile_state::VISIBLE {
            continue;
        }
        for ci in t.first..t.first + t.count {
            match clump_reason(frame, p, clumps, ci) {
                None => {
                    c.clumps_drawn += 1;
                    out.visible.push(ci);
                }
                Some(0) => c.clumps_deformed += 1,
                Some(1) => c.clumps_distance += 1,
                Some(2) => c.clumps_frustum += 1,
                Some(_) => c.clumps_edge_on += 1,
            }
        }
    }
    out.visible.sort_unstable();
    out
}

/// `cull_refined.wgsl` for a frame seen through `view_proj`: the drawn
/// slots of each level of detail, ascending, and the counters it adds.
pub fn cull_refined(
    p: &CullParams,
    view_proj: glam::Mat4,
    clumps: &[Clump],
    slots: &[SlotInfo],
) -> (Vec<Vec<u32>>, CullCounters) {
    use crate::render::refined_lod;
    let mut c = CullCounters::default();
    let mut drawn = vec![Vec::new(); refined_lod::LEVELS as usize];
    let g = p.refined_grid;
    let (rows, cols, samples) = (g & 0xff, (g >> 8) & 0xff, g >> 16);
    let frustum = p.stages & (stage::CLUMP_FRUSTUM | stage::TILE_FRUSTUM) != 0;
    for (slot, info) in slots.iter().enumerate().take(p.capacity as usize) {
        if info.clump == NO_SLOT {
            continue;
        }
        c.refined_tested += 1;
        let clump = &clumps[info.clump as usize];
        let size = unpack2x16float(clump.size);
        let reach = 1.5 * size.y + 0.7 * size.x + p.margin;
        if frustum && !sphere_in_planes(&planes(p), clump.root(), reach) {
            c.refined_culled += 1;
            continue;
        }
        c.refined_drawn += 1;
        let pixels = refined_lod::pixels(view_proj, clump.root(), size.y, p.viewport_height);
        let level = refined_lod::level_for(pixels, p.refined_segment_px, rows, cols, samples);
        drawn[level as usize].push(slot as u32);
    }
    (drawn, c)
}
