// Paper §5.5: recovery of deformed clumps of colliding and recovering octree
// nodes. Clumps not touched this frame lose recover time and blend toward
// their wind pose, eq. (8): v <- (1 - t^3) w + t^3 v. In the published mode
// v is the last frame's vertex, so the result depends on the frame rate; in
// the default mode v is the pose at the last contact, so the trajectory is a
// function of the time since contact alone. Spent clumps return their slot
// and are drawn as quads again. With lasting trails a clump leaves its slot
// at once, its pose kept as a trail (pose.wgsl) that recovers without one.
// CPU port: sward::sim::cpu::recover_clump.
#import layout.wgsl
#import wind.wgsl
#import pose.wgsl
#import collision.wgsl
#import chunks.wgsl
#import trail_mesh.wgsl

@group(0) @binding(0) var<uniform> params: SimParams;
@group(0) @binding(1) var<storage, read_write> clumps: array<Clump>;
@group(0) @binding(4) var<storage, read> chunks: array<u32>;
@group(0) @binding(5) var<storage, read_write> slot_info: array<SlotInfo>;
// Per slot its current vertices, then its vertices at the last contact
// (refined_index, contact_index): one buffer, so the pass keeps within
// WebGPU's eight storage buffers a stage.
@group(0) @binding(6) var<storage, read_write> slot_vertices: array<vec4<f32>>;
@group(0) @binding(7) var<storage, read_write> free_slots: array<u32>;
@group(0) @binding(8) var<storage, read_write> counters: PoolCounters;
@group(0) @binding(9) var<storage, read_write> trails: array<vec2<u32>>;

// Eq. (8): v <- (1 - t^3) w + t^3 v, from the pose v toward the wind pose w
// as the recover time t falls from 1 to 0.
fn eq8_recover(w: vec3<f32>, v: vec3<f32>, t: f32) -> vec3<f32> {
    return mix(w, v, t * t * t);
}

@compute @workgroup_size(64)
fn main(
    @builtin(workgroup_id) wg: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
) {
    let ci = chunk_clump(wg, groups, lid);
    if ci == NO_SLOT {
        return;
    }
    var c = clumps[ci];
    if c.slot == NO_SLOT || slot_info[c.slot].last_hit == params.frame {
        return;
    }
    if params.lasting_trails == 1u {
        let rows = params.rows;
        let cols = params.cols;
        var mesh: array<vec3<f32>, MAX_VERTS>;
        for (var k = 0u; k < rows * cols; k++) {
            mesh[k] = slot_vertices[c.slot * 2u * rows * cols + k].xyz;
        }
        trails[ci] = vec2<u32>(mesh_trail_dir(&mesh, c, rows, cols), trail_since(params.clock));
        let slot_top = atomicAdd(&counters.free_count, 1);
        free_slots[u32(slot_top)] = c.slot;
        slot_info[c.slot].clump = NO_SLOT;
        c.slot = NO_SLOT;
        clumps[ci] = c;
        return;
    }
    let t = max(slot_info[c.slot].recover - params.dt / params.recover_duration, 0.0);
    slot_info[c.slot].recover = t;
    let q = clump_wind_corners(c, params.wind);
    let rows = params.rows;
    let cols = params.cols;
    for (var r = 0u; r < rows; r++) {
        for (var k = 0u; k < cols; k++) {
            let i = refined_index(c.slot, r, k, rows, cols);
            let w = refined_wind_vertex(q, r, k, rows, cols);
            var v = slot_vertices[contact_index(c.slot, r, k, rows, cols)].xyz;
            if params.recover_mode == 1u {
                v = slot_vertices[i].xyz;
            }
            slot_vertices[i] = vec4<f32>(eq8_recover(w, v, t), 1.0);
        }
    }
    if t <= 0.0 {
        let top = atomicAdd(&counters.free_count, 1);
        free_slots[u32(top)] = c.slot;
        slot_info[c.slot].clump = NO_SLOT;
        c.slot = NO_SLOT;
    }
    set_recover_time(&c, t);
    clumps[ci] = c;
}
