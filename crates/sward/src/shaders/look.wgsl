// The look beyond the paper's shading (scene `[look]`): a low-frequency
// colour field of lush and dry patches, a per-clump hue and brightness
// jitter, and the ground under and between the clumps (grass floor where
// the extent map grows grass, textured soil where it does not). Shared by
// the quad, refined-mesh and terrain passes. Expects `frame`.

fn lattice_hash(i: vec2<i32>) -> f32 {
    return rand01(pcg(bitcast<u32>(i.x) ^ pcg(bitcast<u32>(i.y) + 0x9e3779b9u)));
}

// Smooth value noise in [0, 1] with unit lattice spacing.
fn value_noise(p: vec2<f32>) -> f32 {
    let i = vec2<i32>(floor(p));
    let f = fract(p);
    let u = f * f * (3.0 - 2.0 * f);
    let a = lattice_hash(i);
    let b = lattice_hash(i + vec2<i32>(1, 0));
    let c = lattice_hash(i + vec2<i32>(0, 1));
    let d = lattice_hash(i + vec2<i32>(1, 1));
    return mix(mix(a, b, u.x), mix(c, d, u.x), u.y);
}

// Dryness of the colour field at ground point xz: 0 lush, up to
// frame.variety.y in the dry patches (about frame.variety.x metres across).
fn patch_dryness(xz: vec2<f32>) -> f32 {
    if frame.variety.x <= 0.0 {
        return 0.0;
    }
    let q = xz / frame.variety.x;
    let n = 0.65 * value_noise(q) + 0.35 * value_noise(q * 2.3 + vec2<f32>(17.0, 5.0));
    return smoothstep(0.42, 0.72, n) * frame.variety.y;
}

// Per clump: (dryness, hue jitter -1..1 scaled, brightness factor), from a
// hash of its root, so the clump layout needs no extra bits.
fn clump_variety(c: Clump) -> vec3<f32> {
    let h = pcg(bitcast<u32>(c.position.x) ^ pcg(bitcast<u32>(c.position.z)));
    let hue = (rand01(h) * 2.0 - 1.0) * frame.variety.z;
    let bright = 1.0 + (rand01(pcg(h)) * 2.0 - 1.0) * frame.variety.w;
    return vec3<f32>(patch_dryness(c.position.xz), hue, bright);
}

// Straw of the same luminance as `albedo`.
fn straw(albedo: vec3<f32>) -> vec3<f32> {
    return dot(albedo, vec3<f32>(0.3, 0.59, 0.11)) * vec3<f32>(1.45, 1.05, 0.42);
}

// A clump image's albedo with the clump's variety: warmer or cooler hue,
// then toward straw by the dryness, then brighter or darker.
fn vary_albedo(albedo: vec3<f32>, v: vec3<f32>) -> vec3<f32> {
    let a = albedo * vec3<f32>(1.0 + 0.3 * v.y, 1.0, 1.0 - 0.4 * v.y);
    return mix(a, straw(a), v.x) * v.z;
}

// The ground's low-frequency terms at xz, smooth enough to interpolate
// from the terrain's vertices: (coarse brightness noise, patch dryness).
fn ground_low(xz: vec2<f32>) -> vec2<f32> {
    return vec2<f32>(value_noise(xz * 0.23 + vec2<f32>(3.0, 71.0)), patch_dryness(xz));
}

// Albedo of the ground at xz where the extent map is `extent`, with the
// low-frequency terms `low` (ground_low): grass floor (the clumps' root
// colour, tinted by the colour field) blended into textured soil across
// the extent's gradient, the edge wandering with noise.
fn ground_albedo(xz: vec2<f32>, extent: f32, low: vec2<f32>) -> vec3<f32> {
    let fine = value_noise(xz * 7.3);
    let mid = value_noise(xz * 1.7 + vec2<f32>(31.0, 11.0));
    let t = smoothstep(0.08, 0.5, extent + (mid - 0.5) * 0.3);
    // Each side only where it shows: most of the ground is under grass.
    var turf = vec3<f32>(0.0);
    if t > 0.0 {
        turf = frame.floor_color.rgb * (0.7 + 0.45 * low.x + 0.25 * fine);
        turf = mix(turf, straw(turf) * 1.3, low.y);
    }
    var soil = vec3<f32>(0.0);
    if t < 1.0 {
        soil = frame.soil_color.rgb * (0.72 + 0.3 * mid + 0.22 * fine);
        // Pebbles: a few lighter stones in 12 cm cells.
        let cell = floor(xz / 0.12);
        let h = pcg(bitcast<u32>(i32(cell.x)) ^ pcg(bitcast<u32>(i32(cell.y)) + 77u));
        let centre = (cell + 0.25 + 0.5 * vec2<f32>(rand01(h), rand01(pcg(h)))) * 0.12;
        let stone = select(0.0, 1.0 - smoothstep(0.015, 0.03, distance(xz, centre)), rand01(pcg(h + 1u)) < 0.12);
        soil = mix(soil, soil * 1.5 + vec3<f32>(0.02), stone * 0.6);
    }
    return mix(soil, turf, t);
}
