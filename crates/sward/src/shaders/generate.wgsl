// Paper §4: procedural generation of the clumps of one tile per workgroup.
// Candidates lie on one jittered grid over the terrain (density * area
// cells), split among the tiles; the extent map decides which survive,
// the direction map sets the lean, the messiness map scales the randomness.
// mode 0 counts the clumps of each tile; mode 1 writes them, in candidate
// order, at the tile's offset (from the counts), so the output is identical
// to the CPU reference sward::field::generate::cpu (clump_gen.wgsl's
// emit_tile_clumps, shared with generate_mesh.wgsl).
#import layout.wgsl
#import heightfield.wgsl
#import clump_gen.wgsl

@group(0) @binding(0) var<uniform> params: GenParams;
@group(0) @binding(1) var<storage, read> heights: array<f32>;

fn height_sample(i: vec2<u32>, res: vec2<u32>) -> f32 {
    return heights[i.y * res.x + i.x];
}
// x: extent | messiness << 8 | mow cap << 16; y: direction r | g << 8 | b << 16.
@group(0) @binding(2) var<storage, read> layout_maps: array<vec2<u32>>;
// Tile index (z * tiles.x + x) of each octree-ordered tile slot.
@group(0) @binding(3) var<storage, read> tile_order: array<u32>;
@group(0) @binding(4) var<storage, read> tile_offsets: array<u32>;
@group(0) @binding(5) var<storage, read_write> tile_counts: array<u32>;
@group(0) @binding(6) var<storage, read_write> clumps: array<Clump>;

fn terrain_height(p: vec2<f32>) -> f32 {
    return heightfield_at(p, params.world_min, params.world_size, params.height_res);
}

// One grid of candidate cells over the whole terrain, whatever the tiles:
// tile t holds the cells g with ceil(t C / T) <= g < ceil((t + 1) C / T)
// along each axis (C cells, T tiles), the cells whose lower edge lies in it.
fn first_cell(tile: vec2<u32>) -> vec2<u32> {
    return (tile * params.cells + params.tiles - 1u) / params.tiles;
}

fn candidate(g: vec2<u32>) -> Candidate {
    let cells = params.cells;
    // Integer texel lookup: the accept decision never depends on float rounding.
    let texel = g * params.layout_res / cells;
    let lay = layout_maps[texel.y * params.layout_res.x + texel.x];
    let messiness = unorm8(lay.x, 8u);

    // Rust: generate::cell_key (row-major, wrapping) and generate::accepts.
    let h = pcg(params.seed ^ pcg(g.y * cells.x + g.x));
    var out: Candidate;
    out.accepted = accepts(pcg(h), lay.x);

    let cell_size = params.world_size / vec2<f32>(cells);
    let jitter = (vec2<f32>(rand01(pcg(h + 1u)), rand01(pcg(h + 2u))) - 0.5) * (0.15 + 0.85 * messiness);
    let xz = params.world_min + (vec2<f32>(g) + 0.5 + jitter) * cell_size;
    let a = clump_attributes(h, lay, params);
    out.clump.position = vec3<f32>(xz.x, terrain_height(xz), xz.y);
    out.clump.orientation = pack_orientation(vec3<f32>(0.0, 1.0, 0.0), a.yaw);
    out.clump.size = a.size;
    out.clump.lean = pack2x16float(a.lean);
    out.clump.info = a.info;
    out.clump.slot = NO_SLOT;
    return out;
}

fn tile_of(slot: u32) -> vec2<u32> {
    let tile_index = tile_order[slot];
    return vec2<u32>(tile_index % params.tiles.x, tile_index / params.tiles.x);
}

fn tile_candidate_count(slot: u32) -> u32 {
    let tile = tile_of(slot);
    let span = first_cell(tile + 1u) - first_cell(tile);
    return span.x * span.y;
}

// The tile's cells in row-major order.
fn tile_candidate(slot: u32, j: u32) -> Candidate {
    let tile = tile_of(slot);
    let first = first_cell(tile);
    let span = first_cell(tile + 1u) - first;
    return candidate(first + vec2<u32>(j % span.x, j / span.x));
}

@compute @workgroup_size(64)
fn main(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    emit_tile_clumps(params.slot_base + wg.x, lid);
}
