// Grass queries (issue 18): the deformed clumps of each octree leaf, one
// invocation per refined-mesh pool slot. A held slot's clump is found in
// the leaves' first-clump table by binary search (the last leaf whose
// range starts at or before it: an empty leaf shares its start with the
// next), and the leaf's count goes up by one.
// CPU port: sward::sim::deformed::cpu::count.
#import layout.wgsl
#import collision.wgsl

struct CountParams {
    pool_capacity: u32,
    leaves: u32,
    _pad0: u32,
    _pad1: u32,
}

@group(0) @binding(0) var<uniform> params: CountParams;
@group(0) @binding(1) var<storage, read> slot_info: array<SlotInfo>;
@group(0) @binding(2) var<storage, read> leaf_first: array<u32>;
@group(0) @binding(3) var<storage, read_write> counts: array<atomic<u32>>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= params.pool_capacity || params.leaves == 0u {
        return;
    }
    let clump = slot_info[id.x].clump;
    if clump == NO_SLOT || clump < leaf_first[0] {
        return;
    }
    var lo = 0u;
    var hi = params.leaves;
    // Invariant: leaf_first[lo] <= clump, and every leaf from hi on starts after it.
    while hi - lo > 1u {
        let mid = (lo + hi) / 2u;
        if leaf_first[mid] <= clump {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    atomicAdd(&counts[lo], 1u);
}
