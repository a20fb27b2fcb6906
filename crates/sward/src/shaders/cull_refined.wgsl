// GPU-driven visibility of the deformed clumps: every used slot of
// the refined-mesh pool whose clump can reach into the view frustum is
// appended to the instance list of its level of detail (refined_lod.wgsl):
// list l holds slots from l * capacity on, drawn by the l-th indexed draw.
// Rust mirror: visibility::cpu::cull_refined.
#import layout.wgsl
#import collision.wgsl
#import cull.wgsl
#import refined_lod.wgsl

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<uniform> cull: CullParams;
@group(0) @binding(2) var<storage, read> clumps: array<Clump>;
@group(0) @binding(3) var<storage, read> slot_info: array<SlotInfo>;
@group(0) @binding(4) var<storage, read_write> visible_slots: array<u32>;
@group(0) @binding(5) var<storage, read_write> args: array<IndexedArgs, REFINED_LEVELS>;
@group(0) @binding(6) var<storage, read_write> counters: CullCounters;

// How far a deformed clump's refined vertices can be from its root: the
// blade's length (springs keep it) plus its half width.
fn refined_reach(c: Clump) -> f32 {
    let size = unpack2x16float(c.size);
    return 1.5 * size.y + 0.7 * size.x;
}

@compute @workgroup_size(256)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let slot = id.x;
    if slot >= cull.capacity {
        return;
    }
    let owner = slot_info[slot].clump;
    if owner == NO_SLOT {
        return;
    }
    atomicAdd(&counters.refined_tested, 1u);
    let c = clumps[owner];
    let frustum = (cull.stages & (CULL_CLUMP_FRUSTUM | CULL_TILE_FRUSTUM)) != 0u;
    if frustum && !sphere_in_planes(cull.planes, c.position, refined_reach(c) + cull.margin) {
        atomicAdd(&counters.refined_culled, 1u);
        return;
    }
    atomicAdd(&counters.refined_drawn, 1u);
    let g = cull.refined_grid;
    let height = unpack2x16float(c.size).y;
    let pixels = refined_pixels(frame.view_proj, c.position, height, cull.viewport_height);
    let level = refined_level(pixels, cull.refined_segment_px, g & 0xffu, (g >> 8u) & 0xffu, g >> 16u);
    visible_slots[level * cull.capacity + atomicAdd(&args[level].instance_count, 1u)] = slot;
}
