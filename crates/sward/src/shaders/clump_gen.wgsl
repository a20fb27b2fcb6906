// Shared by the generation kernels (§4): their parameters and the
// attributes of a candidate clump from its hash and layout texel.
// Rust: sward::field::generate (GenParams, cpu::attributes).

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
    _pad: u32,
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
