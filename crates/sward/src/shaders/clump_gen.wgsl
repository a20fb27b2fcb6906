// Shared by the generation kernels (§4): their parameters, the attributes
// of a candidate clump from its hash and layout texel, and the loop that
// tests a tile's candidates and writes the survivors in candidate order.
// Rust: sward::field::generate (GenParams, accepts, cpu::attributes).
//
// A kernel that imports this module declares `params`, `tile_offsets`,
// `tile_counts` and `clumps` (bindings 0, 4, 5, 6) and defines
// `tile_candidate_count(slot) -> u32` and `tile_candidate(slot, j) -> Candidate`,
// the j-th candidate of the tile in octree-ordered slot `slot`.

// Rust: sward::field::generate::GenParams.
struct GenParams {
    world_min: vec2<f32>,
    world_size: vec2<f32>,
    tiles: vec2<u32>,
    height_res: vec2<u32>,
    layout_res: vec2<u32>,
    cells: vec2<u32>,
    clump_size: vec2<f32>,
    seed: u32,
    max_lean: f32,
    texture_count: u32,
    mode: u32,
    slot_base: u32,
    // 1: a ground mesh's map coordinates repeat; 0: they clamp.
    map_repeat: u32,
}

fn unorm8(v: u32, shift: u32) -> f32 {
    return f32((v >> shift) & 0xffu) / 255.0;
}

// Yaw, size, lean (in the direction map's frame) and info word of a
// candidate: the extent scales the height, the direction map sets the lean,
// the messiness scales every random part.
struct ClumpAttributes {
    yaw: f32,
    size: u32,
    lean: vec2<f32>,
    info: u32,
}

// lay: x extent | messiness << 8 | mow cap << 16; y direction r | g << 8 | b << 16.
fn clump_attributes(h: u32, lay: vec2<u32>, p: GenParams) -> ClumpAttributes {
    let extent = unorm8(lay.x, 0u);
    let messiness = unorm8(lay.x, 8u);
    let dir = vec3<f32>(unorm8(lay.y, 0u), unorm8(lay.y, 8u), unorm8(lay.y, 16u)) * 2.0 - 1.0;
    var a: ClumpAttributes;
    a.yaw = (rand01(pcg(h + 3u)) - 0.5) * TAU * (0.25 + 0.75 * messiness);
    let w = p.clump_size.x * (1.0 + (rand01(pcg(h + 4u)) - 0.5) * (0.1 + 0.5 * messiness));
    var ht = p.clump_size.y * (0.55 + 0.45 * extent)
        * (1.0 + (rand01(pcg(h + 5u)) - 0.5) * (0.1 + 0.6 * messiness));
    // A mowed texel caps the height (scene::edits); the width shrinks by
    // the square root of the height's ratio, so a cut clump is a smaller,
    // flatter tuft rather than a squashed card.
    var w_cut = w;
    let mow = lay.x >> 16u;
    if mow != 0u {
        let cut = min(ht, f32(mow - 1u) * MOW_STEP);
        w_cut = w * sqrt(cut / max(ht, 1e-6));
        ht = cut;
    }
    a.size = pack2x16float(vec2<f32>(w_cut, ht));
    var lean = dir.xz / max(dir.y, 0.25)
        + (vec2<f32>(rand01(pcg(h + 6u)), rand01(pcg(h + 7u))) - 0.5) * (0.8 * messiness);
    let len = length(lean);
    if len > p.max_lean {
        lean = lean * (p.max_lean / len);
    }
    a.lean = lean;
    let layer = pcg(h + 8u) % p.texture_count;
    let phase = pcg(h + 9u) >> 24u;
    a.info = layer | (phase << 8u);
    return a;
}

// A candidate clump and whether it survives.
struct Candidate {
    accepted: bool,
    clump: Clump,
}

// Whether a candidate whose first random hash is `h` survives the extent
// (the layout word's low byte): rand01(h) < extent / 255 in integers, so the
// CPU counts a tile exactly. Rust: generate::accepts.
fn accepts(h: u32, layout_word: u32) -> bool {
    return (h >> 8u) * 255u < (layout_word & 0xffu) << 24u;
}

// Candidates a workgroup tests at once.
const GROUP: u32 = 64u;
var<workgroup> scan: array<u32, GROUP>;

// Inclusive Hillis-Steele scan of the accept flags of a workgroup's
// candidates: x the flags up to and including this one, y all of them.
// Every invocation must call it (it holds barriers).
fn accepted_rank(lid: u32, flag: u32) -> vec2<u32> {
    scan[lid] = flag;
    workgroupBarrier();
    for (var step = 1u; step < GROUP; step <<= 1u) {
        var add = 0u;
        if lid >= step {
            add = scan[lid - step];
        }
        workgroupBarrier();
        scan[lid] += add;
        workgroupBarrier();
    }
    let rank = vec2<u32>(scan[lid], scan[GROUP - 1u]);
    workgroupBarrier();
    return rank;
}

// One workgroup's tile: its candidates GROUP at a time; mode 0 stores how
// many survive, mode 1 writes the survivors from the slot's offset (the
// counts' prefix sum), in candidate order, as the CPU port does.
fn emit_tile_clumps(slot: u32, lid: u32) {
    let n = tile_candidate_count(slot);
    var written = 0u;
    for (var base = 0u; base < n; base += GROUP) {
        let j = base + lid;
        var cand: Candidate;
        var flag = 0u;
        if j < n {
            cand = tile_candidate(slot, j);
            flag = select(0u, 1u, cand.accepted);
        }
        let rank = accepted_rank(lid, flag);
        if params.mode == 1u && flag == 1u {
            clumps[tile_offsets[slot] + written + rank.x - 1u] = cand.clump;
        }
        written += rank.y;
    }
    if params.mode == 0u && lid == 0u {
        tile_counts[slot] = written;
    }
}
