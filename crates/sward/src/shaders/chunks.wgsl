// Work chunks of the collision and recover passes: (first clump, count <= 64)
// per workgroup, from the coarse phase's ranges. Expects `params: SimParams`
// and `chunks: array<vec2<u32>>`. Rust: sward::sim::passes::chunks.

// The clump of this invocation, or NO_SLOT when it has none.
fn chunk_clump(wg: vec3<u32>, groups: vec3<u32>, lid: u32) -> u32 {
    let chunk_id = wg.y * groups.x + wg.x;
    if chunk_id >= params.chunk_count {
        return NO_SLOT;
    }
    let chunk = chunks[chunk_id];
    if lid >= chunk.y {
        return NO_SLOT;
    }
    return chunk.x + lid;
}
