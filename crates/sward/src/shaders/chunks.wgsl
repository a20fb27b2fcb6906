// Work lists of the collision and recover passes, from the coarse phase's
// ranges: per workgroup a header of 4 words (first clump, count <= 64,
// offset and length of its collider list in this array), then the lists.
// Expects `params: SimParams` and `chunks: array<u32>`.
// Rust: sward::sim::passes::work_list.

fn chunk_id(wg: vec3<u32>, groups: vec3<u32>) -> u32 {
    return wg.y * groups.x + wg.x;
}

// The clump of this invocation, or NO_SLOT when it has none.
fn chunk_clump(wg: vec3<u32>, groups: vec3<u32>, lid: u32) -> u32 {
    let id = chunk_id(wg, groups);
    if id >= params.chunk_count {
        return NO_SLOT;
    }
    if lid >= chunks[id * 4u + 1u] {
        return NO_SLOT;
    }
    return chunks[id * 4u] + lid;
}

// The chunk's collider list: (offset in `chunks`, length). Only called
// for an invocation chunk_clump gave a clump, so the chunk exists.
fn chunk_colliders(wg: vec3<u32>, groups: vec3<u32>) -> vec2<u32> {
    let id = chunk_id(wg, groups);
    return vec2<u32>(chunks[id * 4u + 2u], chunks[id * 4u + 3u]);
}
