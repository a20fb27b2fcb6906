// Distance LOD: the meadow's density falls off smoothly with
// distance. Each clump has a fixed dither threshold; as the kept fraction
// drops below it the clump shrinks to nothing over a band instead of popping,
// and the survivors grow so the expected covered area holds.
// Used by the cull kernel and the quad vertex stage, so both agree.
// Rust mirror: sward::visibility::lod.


// Dither threshold of clump `index` in [0, 1).
fn lod_threshold(index: u32) -> f32 {
    return rand01(pcg(index ^ 0x5bd1e995u));
}

// Kept fraction of the clumps at distance d (1 near, lod.z beyond lod.y).
// lod: x fade start, y fade end (metres), z density beyond the end, w cut-off distance.
fn lod_density(d: f32, lod: vec4<f32>) -> f32 {
    return mix(1.0, lod.z, smoothstep(lod.x, lod.y, d));
}

// Expected squared presence over the thresholds at kept fraction f: the
// presence ramps from 1 to 0 over the band below k = f (1 + band).
fn lod_coverage(f: f32) -> f32 {
    let b = LOD_FADE_BAND;
    let k = f * (1.0 + b);
    let lower = clamp(k - b, 0.0, 1.0);
    let upper = min(k, 1.0);
    let a = k - lower;
    let c = k - upper;
    return lower + (a * a * a - c * c * c) / (3.0 * b * b);
}

// Size factor of clump `index` at distance d; 0 = not drawn. The survivors
// grow so that the expected covered area (size squared) stays the same.
fn lod_scale(index: u32, d: f32, lod: vec4<f32>) -> f32 {
    let density = lod_density(d, lod);
    // The last fifth before the cut-off fades everything out.
    let keep = density * (1.0 - smoothstep(lod.w * 0.8, lod.w, d));
    let presence = clamp((keep * (1.0 + LOD_FADE_BAND) - lod_threshold(index)) / LOD_FADE_BAND, 0.0, 1.0);
    return presence * inverseSqrt(lod_coverage(density));
}

// The quad scaled about its root.
fn scale_corners(q: array<vec3<f32>, 4>, root: vec3<f32>, s: f32) -> array<vec3<f32>, 4> {
    var out = q;
    for (var i = 0u; i < 4u; i++) {
        out[i] = root + (q[i] - root) * s;
    }
    return out;
}
