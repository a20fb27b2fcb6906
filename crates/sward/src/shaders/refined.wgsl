// Paper §6: deformed clumps drawn with their refined meshes, one instance
// per pool slot (unused slots emit nothing), lit and shaded like the quads.
// One pipeline per level of detail (LEVEL, refined_lod.wgsl): an indexed
// draw over the level's grid of (segments + 1)^2 vertices, its instances
// the level's part of the GPU-culled slot list.
#import layout.wgsl
#import wind.wgsl
#import collision.wgsl
#import lighting.wgsl
#import look.wgsl
#import grass_shading.wgsl
#import refined_lod.wgsl

// The level of detail this pipeline draws.
override LEVEL: u32 = 0u;

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<storage, read> clumps: array<Clump>;
@group(0) @binding(2) var grass_textures: texture_2d_array<f32>;
@group(0) @binding(3) var grass_sampler: sampler;
@group(0) @binding(4) var<uniform> params: SimParams;
@group(0) @binding(5) var<storage, read> slot_info: array<SlotInfo>;
@group(0) @binding(6) var<storage, read> slot_vertices: array<vec4<f32>>;
// Slots that passed GPU culling (used when frame.culled_list is 1).
@group(0) @binding(7) var<storage, read> visible_slots: array<u32>;

fn vertex_at(slot: u32, r: i32, c: i32) -> vec3<f32> {
    let rr = u32(clamp(r, 0, i32(params.rows) - 1));
    let cc = u32(clamp(c, 0, i32(params.cols) - 1));
    return slot_vertices[refined_index(slot, rr, cc, params.rows, params.cols)].xyz;
}

// Catmull-Rom weights and their derivatives at t in [0, 1].
fn cr_weights(t: f32) -> array<vec2<f32>, 4> {
    let t2 = t * t;
    let t3 = t2 * t;
    return array<vec2<f32>, 4>(
        vec2<f32>(-t3 + 2.0 * t2 - t, -3.0 * t2 + 4.0 * t - 1.0) * 0.5,
        vec2<f32>(3.0 * t3 - 5.0 * t2 + 2.0, 9.0 * t2 - 10.0 * t) * 0.5,
        vec2<f32>(-3.0 * t3 + 4.0 * t2 + t, -9.0 * t2 + 8.0 * t + 1.0) * 0.5,
        vec2<f32>(t3 - t2, 3.0 * t2 - 2.0 * t) * 0.5,
    );
}

struct PatchPoint {
    p: vec3<f32>,
    du: vec3<f32>,
    dv: vec3<f32>,
}

// Paper §8 (future work): the refined grid drawn as a Catmull-Rom patch
// through its vertices, at grid coordinates (v along the rows, u along the
// columns), so bent clumps look curved rather than faceted.
fn patch_point(slot: u32, v: f32, u: f32) -> PatchPoint {
    let i = min(i32(floor(v)), i32(params.rows) - 2);
    let j = min(i32(floor(u)), i32(params.cols) - 2);
    let wv = cr_weights(v - f32(i));
    let wu = cr_weights(u - f32(j));
    var out: PatchPoint;
    out.p = vec3<f32>(0.0);
    out.du = vec3<f32>(0.0);
    out.dv = vec3<f32>(0.0);
    for (var a = 0; a < 4; a++) {
        for (var b = 0; b < 4; b++) {
            let x = vertex_at(slot, i - 1 + a, j - 1 + b);
            out.p += x * (wv[a].x * wu[b].x);
            out.du += x * (wv[a].x * wu[b].y);
            out.dv += x * (wv[a].y * wu[b].x);
        }
    }
    return out;
}

// The patch at a grid vertex (integer v, u): Catmull-Rom passes through
// the vertex, and its derivatives there are the central differences of
// the clamped neighbours, so five fetches give what patch_point's sixteen do.
fn knot_point(slot: u32, v: f32, u: f32) -> PatchPoint {
    let i = i32(v);
    let j = i32(u);
    var out: PatchPoint;
    out.p = vertex_at(slot, i, j);
    out.du = (vertex_at(slot, i, j + 1) - vertex_at(slot, i, j - 1)) * 0.5;
    out.dv = (vertex_at(slot, i + 1, j) - vertex_at(slot, i - 1, j)) * 0.5;
    return out;
}

// VsOut of grass_shading.wgsl plus the refined-grid coordinates, for the
// wireframe view.
struct RefinedOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) @interpolate(flat) layer: u32,
    @location(2) light: vec3<f32>,
    @location(3) fog: f32,
    // (column, row) in the refined grid: integers on its edges.
    @location(4) grid: vec2<f32>,
    @location(5) @interpolate(flat) variety: vec3<f32>,
}

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> RefinedOut {
    var out: RefinedOut;
    let slot = select(ii, visible_slots[LEVEL * params.capacity + ii], frame.culled_list == 1u);
    let info = slot_info[slot];
    if info.clump == NO_SLOT {
        out.clip = vec4<f32>(0.0, 0.0, -1.0, 1.0);
        return out;
    }
    // refined_samples: patch samples per grid cell side of the full level
    // (1 = the faceted grid of the paper).
    let segments = refined_level_grid(LEVEL, params.rows, params.cols, max(frame.refined_samples, 1u));
    let v = f32(vi / (segments.y + 1u)) * f32(params.rows - 1u) / f32(segments.x);
    let u = f32(vi % (segments.y + 1u)) * f32(params.cols - 1u) / f32(segments.y);
    var pp: PatchPoint;
    if fract(v) == 0.0 && fract(u) == 0.0 {
        pp = knot_point(slot, v, u);
    } else {
        pp = patch_point(slot, v, u);
    }
    let n = normalize(cross(pp.du, pp.dv) + vec3<f32>(0.0, 1e-6, 0.0));
    let clump = clumps[info.clump];
    out.clip = frame.view_proj * vec4<f32>(pp.p, 1.0);
    out.uv = vec2<f32>(u / f32(params.cols - 1u), 1.0 - v / f32(params.rows - 1u));
    out.grid = vec2<f32>(u, v);
    out.layer = clump_texture(clump);
    out.variety = clump_variety(clump);
    // Self-occlusion follows the vertex's height in the grass layer, so
    // stamped-down blades darken like the base of a clump.
    let height01 = clamp(dot(pp.p - clump.position, clump_up(clump)) / unpack2x16float(clump.size).y, 0.0, 1.0);
    out.light = light_vertex(pp.p, n, height01);
    out.fog = exp(-frame.fog_density * length(frame.camera_pos.xyz - pp.p));
    return out;
}

@fragment
fn fs_main(in: RefinedOut) -> @location(0) vec4<f32> {
    // Wireframe view (frame.wireframe): the grid's cell edges, about 1.5 px
    // wide at any distance; the cells' insides are left out.
    let edge = abs(fract(in.grid + 0.5) - 0.5) / max(fwidth(in.grid), vec2<f32>(1e-6));
    if frame.wireframe == 1u {
        if min(edge.x, edge.y) > 0.75 {
            discard;
        }
        return vec4<f32>(1.0, 0.85, 0.1, 1.0);
    }
    var g: VsOut;
    g.clip = in.clip;
    g.uv = in.uv;
    g.layer = in.layer;
    g.light = in.light;
    g.fog = in.fog;
    g.variety = in.variety;
    return shade_grass(g);
}
