// Paper §6: deformed clumps drawn with their refined meshes, one instance
// per pool slot (unused slots emit nothing), lit and shaded like the quads.
// Includes: layout.wgsl, wind.wgsl, collision.wgsl, grass_shading.wgsl.

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<storage, read> clumps: array<Clump>;
@group(0) @binding(2) var grass_textures: texture_2d_array<f32>;
@group(0) @binding(3) var grass_sampler: sampler;
@group(0) @binding(4) var<uniform> params: SimParams;
@group(0) @binding(5) var<storage, read> slot_info: array<SlotInfo>;
@group(0) @binding(6) var<storage, read> slot_vertices: array<vec4<f32>>;

fn vertex_at(slot: u32, r: u32, c: u32) -> vec3<f32> {
    return slot_vertices[refined_index(slot, r, c, params.rows, params.cols)].xyz;
}

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, @builtin(instance_index) slot: u32) -> VsOut {
    var out: VsOut;
    let info = slot_info[slot];
    if info.clump == NO_SLOT {
        out.clip = vec4<f32>(0.0, 0.0, -1.0, 1.0);
        return out;
    }
    let rows = params.rows;
    let cols = params.cols;
    let cell = vi / 6u;
    let corner = array<u32, 6>(0u, 1u, 2u, 2u, 1u, 3u)[vi % 6u];
    let r = cell / (cols - 1u) + (corner >> 1u);
    let c = cell % (cols - 1u) + (corner & 1u);
    let p = vertex_at(slot, r, c);
    // Normal from the neighbouring grid vertices.
    let du = vertex_at(slot, r, min(c + 1u, cols - 1u)) - vertex_at(slot, r, max(c, 1u) - 1u);
    let dv = vertex_at(slot, min(r + 1u, rows - 1u), c) - vertex_at(slot, max(r, 1u) - 1u, c);
    let n = normalize(cross(du, dv) + vec3<f32>(0.0, 1e-6, 0.0));
    let clump = clumps[info.clump];
    out.clip = frame.view_proj * vec4<f32>(p, 1.0);
    out.uv = vec2<f32>(f32(c) / f32(cols - 1u), 1.0 - f32(r) / f32(rows - 1u));
    out.layer = clump_texture(clump);
    // Self-occlusion follows the vertex's height in the grass layer, so
    // stamped-down blades darken like the base of a clump.
    let height01 = clamp((p.y - clump.position.y) / unpack2x16float(clump.size).y, 0.0, 1.0);
    out.light = light_vertex(p, n, height01);
    out.fog = exp(-frame.fog.x * length(frame.camera_pos.xyz - p));
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    return shade_grass(in);
}
