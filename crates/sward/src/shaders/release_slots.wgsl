// Runtime edits (issue 18): before a tile is generated again in its slot,
// the refined meshes its clumps hold go back to the pool, so no slot is
// left owned by a clump that no longer exists. One invocation per pool
// slot; a slot is released when its clump lies in a tile slot whose bit is
// set in `released` (clump index / clumps per tile slot).
// CPU port: sward::sim::release::cpu::release.
#import layout.wgsl
#import collision.wgsl

struct ReleaseParams {
    // Clumps per tile slot of the field.
    tile_capacity: u32,
    // Slots in the pool.
    pool_capacity: u32,
    _pad0: u32,
    _pad1: u32,
}

@group(0) @binding(0) var<uniform> params: ReleaseParams;
@group(0) @binding(1) var<storage, read> released: array<u32>;
@group(0) @binding(2) var<storage, read_write> slot_info: array<SlotInfo>;
@group(0) @binding(3) var<storage, read_write> free_slots: array<u32>;
@group(0) @binding(4) var<storage, read_write> counters: PoolCounters;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let slot = id.x;
    if slot >= params.pool_capacity {
        return;
    }
    let clump = slot_info[slot].clump;
    if clump == NO_SLOT {
        return;
    }
    let tile = clump / params.tile_capacity;
    if (released[tile / 32u] & (1u << (tile % 32u))) == 0u {
        return;
    }
    slot_info[slot].clump = NO_SLOT;
    let top = atomicAdd(&counters.free_count, 1);
    free_slots[u32(top)] = slot;
}
