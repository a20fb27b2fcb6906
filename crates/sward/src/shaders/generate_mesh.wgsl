// Paper §4 on a ground mesh: the clumps of one tile per workgroup, placed
// over the tile's triangles by area. Triangle i holds the candidates
// floor(A_<i * density) .. floor(A_<=i * density) of the whole mesh (A the
// running area), each at a random point of it; the extent map, read at the
// point through the mesh's map coordinates, decides which survive. A clump
// stands along the normal interpolated from its triangle's corners; the
// direction map's lean is in the map tangent frame there; none grows on
// the parts of it that do not see the sky (MeshTriangle::covered). mode 0
// counts, mode 1 writes, in candidate order, as generate.wgsl does. CPU
// port: sward::field::mesh::cpu.
#import layout.wgsl
#import clump_gen.wgsl

// A triangle of the (subdivided) ground mesh. Rust: sward::field::mesh::MeshTriangle.
struct MeshTriangle {
    a: vec3<f32>,
    // Index of its first candidate in the whole mesh (the random key).
    first: u32,
    b: vec3<f32>,
    // Its candidates.
    count: u32,
    c: vec3<f32>,
    // Index of its first candidate within its tile.
    tile_first: u32,
    // Unit normal at a: interpolated with those at b and c, the up vector
    // of its clumps.
    normal_a: vec3<f32>,
    // Bit k: sub-triangle k (sub_triangle) is covered, grows nothing.
    covered: u32,
    normal_b: vec3<f32>,
    _pad0: u32,
    normal_c: vec3<f32>,
    _pad1: u32,
    // Unit tangent along the direction map's x axis, in the triangle's plane.
    tangent: vec3<f32>,
    _pad2: u32,
    // Layout-map coordinates of a, b, c in 1/MAP_SUBTEXELS texels.
    map_a: vec2<i32>,
    map_b: vec2<i32>,
    map_c: vec2<i32>,
    _pad3: vec2<u32>,
}

// A clump's up vector and map tangent at barycentric weights w (of b and
// c): the corner normals interpolated, the tangent projected onto the
// plane it is normal to. Rust: field::mesh::cpu::surface_frame.
struct SurfaceFrame {
    normal: vec3<f32>,
    tangent: vec3<f32>,
}

fn surface_frame(t: MeshTriangle, w: vec2<f32>) -> SurfaceFrame {
    var f: SurfaceFrame;
    f.normal = normalize(t.normal_a * (1.0 - w.x - w.y) + t.normal_b * w.x + t.normal_c * w.y);
    let projected = t.tangent - f.normal * dot(t.tangent, f.normal);
    if length(projected) > 1e-4 {
        f.tangent = normalize(projected);
    } else {
        f.tangent = surface_tangent(f.normal);
    }
    return f;
}


@group(0) @binding(0) var<uniform> params: GenParams;
@group(0) @binding(1) var<storage, read> triangles: array<MeshTriangle>;
// x: extent | messiness << 8 | mow cap << 16; y: direction r | g << 8 | b << 16.
@group(0) @binding(2) var<storage, read> layout_maps: array<vec2<u32>>;
// Tile index of each octree-ordered tile slot.
@group(0) @binding(3) var<storage, read> tile_order: array<u32>;
@group(0) @binding(4) var<storage, read> tile_offsets: array<u32>;
@group(0) @binding(5) var<storage, read_write> tile_counts: array<u32>;
@group(0) @binding(6) var<storage, read_write> clumps: array<Clump>;
// First triangle and triangle count of each tile (by tile index).
@group(0) @binding(7) var<storage, read> tile_triangles: array<vec2<u32>>;

// The triangle of tile-local candidate j: the last of the tile's
// triangles whose first candidate is at most j.
fn triangle_of(range: vec2<u32>, j: u32) -> u32 {
    var lo = range.x;
    var hi = range.x + range.y - 1u;
    while lo < hi {
        let mid = (lo + hi + 1u) / 2u;
        if triangles[mid].tile_first <= j {
            lo = mid;
        } else {
            hi = mid - 1u;
        }
    }
    return lo;
}

// Which of 16 sub-triangles (two levels of midpoint splits: corner a, b, c,
// then the middle one) holds the point of integer barycentric weights
// (u, v) of b and c, u + v < BARY_STEPS. Rust: field::mesh::sub_triangle.
fn sub_triangle(u0: u32, v0: u32) -> u32 {
    var u = u0;
    var v = v0;
    var index = 0u;
    let half = BARY_STEPS / 2u;
    for (var level = 0u; level < 2u; level++) {
        var r = 3u;
        if u >= half {
            r = 1u;
            u = 2u * (u - half);
            v = 2u * v;
        } else if v >= half {
            r = 2u;
            u = 2u * u;
            v = 2u * (v - half);
        } else if u + v < half {
            r = 0u;
            u = 2u * u;
            v = 2u * v;
        } else {
            u = BARY_STEPS - 1u - 2u * u;
            v = BARY_STEPS - 1u - 2u * v;
        }
        index = index * 4u + r;
    }
    return index;
}

fn candidate(t: MeshTriangle, k: u32) -> Candidate {
    let h = pcg(params.seed ^ pcg(t.first + k));
    // A point of the triangle from two 12-bit numbers, folded into it; in
    // integers, so the texel under it is the CPU's exactly.
    var u = pcg(h + 1u) >> 20u;
    var v = pcg(h + 2u) >> 20u;
    if u + v > BARY_STEPS - 1u {
        u = BARY_STEPS - 1u - u;
        v = BARY_STEPS - 1u - v;
    }
    let m = t.map_a * i32(BARY_STEPS) + (t.map_b - t.map_a) * i32(u) + (t.map_c - t.map_a) * i32(v);
    var texel = vec2<u32>(max(m / i32(BARY_STEPS * MAP_SUBTEXELS), vec2<i32>(0)));
    if params.map_repeat == 1u {
        texel = texel % params.layout_res;
    } else {
        texel = min(texel, params.layout_res - 1u);
    }
    let lay = layout_maps[texel.y * params.layout_res.x + texel.x];

    var out: Candidate;
    out.accepted = accepts(pcg(h), lay.x)
        && ((t.covered >> sub_triangle(u, v)) & 1u) == 0u;
    let w = (vec2<f32>(f32(u), f32(v)) + 0.5) / f32(BARY_STEPS);
    out.clump.position = t.a + (t.b - t.a) * w.x + (t.c - t.a) * w.y;
    let a = clump_attributes(h, lay, params);
    let f = surface_frame(t, w);
    // The lean from the map's frame (tangent, cross(tangent, normal)) into
    // the clump's (surface_tangent): the same vector on the surface.
    let lean = f.tangent * a.lean.x + cross(f.tangent, f.normal) * a.lean.y;
    let st = surface_tangent(f.normal);
    out.clump.orientation = pack_orientation(f.normal, a.yaw);
    out.clump.size = a.size;
    out.clump.lean = pack2x16float(vec2<f32>(dot(lean, st), dot(lean, cross(st, f.normal))));
    out.clump.info = a.info;
    out.clump.slot = NO_SLOT;
    return out;
}

fn tile_candidate_count(slot: u32) -> u32 {
    let range = tile_triangles[tile_order[slot]];
    if range.y == 0u {
        return 0u;
    }
    let last = triangles[range.x + range.y - 1u];
    return last.tile_first + last.count;
}

fn tile_candidate(slot: u32, j: u32) -> Candidate {
    let t = triangles[triangle_of(tile_triangles[tile_order[slot]], j)];
    return candidate(t, j - t.tile_first);
}

@compute @workgroup_size(64)
fn main(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    emit_tile_clumps(params.slot_base + wg.x, lid);
}
