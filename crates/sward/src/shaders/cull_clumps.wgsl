// GPU-driven visibility of the undeformed clumps (paper §6 culls
// per tile). One workgroup per tile: the tile is tested against the frustum
// and the hierarchical depth of the occluders; the clumps of a visible tile
// are tested one per thread (deformed, distance LOD, frustum with their
// wind pose, edge-on) and the survivors compacted into the instance list of
// one indirect draw. Rust mirror: visibility::cpu.
#import layout.wgsl
#import wind.wgsl
#import pose.wgsl
#import lod.wgsl
#import cull.wgsl

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<uniform> cull: CullParams;
@group(0) @binding(2) var<storage, read> tiles: array<TileRecord>;
@group(0) @binding(3) var<storage, read> clumps: array<Clump>;
@group(0) @binding(4) var hiz: texture_2d<f32>;
@group(0) @binding(5) var<storage, read_write> visible: array<u32>;
@group(0) @binding(6) var<storage, read_write> args: DrawArgs;
@group(0) @binding(7) var<storage, read_write> counters: CullCounters;
@group(0) @binding(8) var<storage, read_write> tile_state: array<u32>;
// Tiles nearest first (or in buffer order): workgroups start roughly in
// order, so the instance list comes out roughly front to back and the depth
// test rejects more hidden grass before it is shaded.
@group(0) @binding(9) var<storage, read> tile_order: array<u32>;
// Lasting trails (pose.wgsl): a clump is culled as it is drawn.
@group(0) @binding(10) var<storage, read> trails: array<vec2<u32>>;

const WG: u32 = 256u;
// Cull reasons; REASON_KEEP = drawn.
const REASON_DEFORMED: u32 = 0u;
const REASON_DISTANCE: u32 = 1u;
const REASON_FRUSTUM: u32 = 2u;
const REASON_EDGE_ON: u32 = 3u;
const REASON_KEEP: u32 = 4u;

var<workgroup> wg_count: u32;
var<workgroup> wg_keep: atomic<u32>;
var<workgroup> wg_base: u32;
var<workgroup> wg_reasons: array<atomic<u32>, 4>;

fn ceil_log2(n: u32) -> u32 {
    if n <= 1u {
        return 0u;
    }
    return 32u - countLeadingZeros(n - 1u);
}

// Whether the box lies behind the occluders: its nearest depth is farther
// than the farthest occluder depth over the pixels it covers. Depths are
// compared in the standard convention (0 near), whatever the host's.
fn box_occluded(lo: vec3<f32>, hi: vec3<f32>) -> bool {
    var rmin = vec2<f32>(1e30);
    var rmax = vec2<f32>(-1e30);
    var zmin = 1.0;
    for (var i = 0u; i < 8u; i++) {
        let p = select(lo, hi, vec3<bool>((i & 1u) != 0u, (i & 2u) != 0u, (i & 4u) != 0u));
        let clip = frame.view_proj * vec4<f32>(p, 1.0);
        if clip.w <= 1e-5 {
            return false;
        }
        let ndc = clip.xyz / clip.w;
        rmin = min(rmin, ndc.xy);
        rmax = max(rmax, ndc.xy);
        zmin = min(zmin, select(ndc.z, 1.0 - ndc.z, cull.reverse_z != 0u));
    }
    if zmin <= 0.0 {
        return false;
    }
    let size = vec2<f32>(cull.hiz_size);
    // NDC y points up, texture rows down.
    let a = vec2<u32>(clamp(vec2<f32>(rmin.x * 0.5 + 0.5, 0.5 - rmax.y * 0.5) * size, vec2<f32>(0.0), size - 1.0));
    let b = vec2<u32>(clamp(vec2<f32>(rmax.x * 0.5 + 0.5, 0.5 - rmin.y * 0.5) * size, vec2<f32>(0.0), size - 1.0));
    // The level where the rectangle spans at most 2 x 2 texels.
    let level = min(ceil_log2(max(b.x - a.x, b.y - a.y) + 1u), cull.hiz_levels - 1u);
    // An i32 level: naga's GLSL output of a u32 one, textureSize(sampler2D,
    // uint), does not compile on wgpu's GL backend.
    let top = textureDimensions(hiz, i32(level)) - 1u;
    let la = min(a >> vec2<u32>(level), top);
    let lb = min(b >> vec2<u32>(level), top);
    var zmax = 0.0;
    for (var y = la.y; y <= lb.y; y++) {
        for (var x = la.x; x <= lb.x; x++) {
            zmax = max(zmax, textureLoad(hiz, vec2<u32>(x, y), i32(level)).x);
        }
    }
    return zmin > zmax;
}

fn tile_visibility(t: TileRecord) -> u32 {
    if (cull.stages & CULL_TILE_FRUSTUM) != 0u && !box_in_planes(cull.planes, t.bounds_min, t.bounds_max) {
        return TILE_CULLED_FRUSTUM;
    }
    if (cull.stages & CULL_OCCLUSION) != 0u && box_occluded(t.bounds_min, t.bounds_max) {
        return TILE_OCCLUDED;
    }
    return TILE_VISIBLE;
}

fn clump_reason(ci: u32) -> u32 {
    let c = clumps[ci];
    if c.slot != NO_SLOT && frame.refined_drawn == 1u {
        return REASON_DEFORMED;
    }
    var q = clump_posed_corners(c, frame.wind, trails[ci], frame.sim_clock, frame.trail_duration);
    let eye = frame.camera_pos.xyz;
    if (cull.stages & CULL_LOD) != 0u {
        let s = lod_scale(ci, distance(eye, c.position), frame.lod);
        if s <= 0.0 {
            return REASON_DISTANCE;
        }
        q = scale_corners(q, c.position, s);
    }
    // The quad is a parallelogram: its diagonals share the midpoint.
    let center = 0.5 * (q[0] + q[3]);
    if (cull.stages & CULL_CLUMP_FRUSTUM) != 0u {
        let r = max(length(q[0] - center), length(q[1] - center)) + cull.margin;
        if !sphere_in_planes(cull.planes, center, r) {
            return REASON_FRUSTUM;
        }
    }
    // A clump with crossed quads is never seen only edge-on.
    let crossed = frame.crossed_quads > 1u && distance(eye, c.position) < frame.crossed_distance;
    if (cull.stages & CULL_EDGE_ON) != 0u && !crossed {
        let n = cross(q[1] - q[0], q[2] - q[0]);
        let v = center - eye;
        if abs(dot(n, v)) < cull.edge_cos * length(n) * length(v) {
            return REASON_EDGE_ON;
        }
    }
    return REASON_KEEP;
}

@compute @workgroup_size(256)
fn main(
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
) {
    let wi = wid.x + wid.y * groups.x;
    var ti = 0u;
    if wi < cull.tile_count {
        ti = tile_order[wi];
    }
    if lid == 0u {
        var n = 0u;
        if wi < cull.tile_count && tiles[ti].first != VACANT_TILE {
            let t = tiles[ti];
            let s = tile_visibility(t);
            tile_state[ti] = s;
            if s == TILE_VISIBLE {
                n = t.count;
                atomicAdd(&counters.tiles_visible, 1u);
                atomicAdd(&counters.clumps_tested, t.count);
            } else if s == TILE_OCCLUDED {
                atomicAdd(&counters.tiles_occluded, 1u);
            } else {
                atomicAdd(&counters.tiles_frustum, 1u);
            }
        }
        wg_count = n;
        for (var r = 0u; r < 4u; r++) {
            atomicStore(&wg_reasons[r], 0u);
        }
    }
    let n = workgroupUniformLoad(&wg_count);
    if n == 0u {
        return;
    }
    let first = tiles[ti].first;
    for (var base = 0u; base < n; base += WG) {
        if lid == 0u {
            atomicStore(&wg_keep, 0u);
        }
        workgroupBarrier();
        let i = base + lid;
        var keep = false;
        var local = 0u;
        if i < n {
            let reason = clump_reason(first + i);
            if reason == REASON_KEEP {
                keep = true;
                local = atomicAdd(&wg_keep, 1u);
            } else {
                atomicAdd(&wg_reasons[reason], 1u);
            }
        }
        workgroupBarrier();
        if lid == 0u {
            let k = atomicLoad(&wg_keep);
            wg_base = atomicAdd(&args.instance_count, k);
            atomicAdd(&counters.clumps_drawn, k);
        }
        let at = workgroupUniformLoad(&wg_base);
        if keep {
            visible[at + local] = first + i;
        }
    }
    workgroupBarrier();
    if lid == 0u {
        atomicAdd(&counters.clumps_deformed, atomicLoad(&wg_reasons[REASON_DEFORMED]));
        atomicAdd(&counters.clumps_distance, atomicLoad(&wg_reasons[REASON_DISTANCE]));
        atomicAdd(&counters.clumps_frustum, atomicLoad(&wg_reasons[REASON_FRUSTUM]));
        atomicAdd(&counters.clumps_edge_on, atomicLoad(&wg_reasons[REASON_EDGE_ON]));
    }
}
