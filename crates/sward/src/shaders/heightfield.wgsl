// Bilinear heightfield lookup shared by the passes that read the terrain
// (generation and lighting bake from a storage array, the collision from a
// texture). Each kernel defines `fn height_sample(i: vec2<u32>, res:
// vec2<u32>) -> f32`, the sample at column i.x, row i.y.
// Rust mirror: sward::scene::Terrain::height.

fn heightfield_at(p: vec2<f32>, origin: vec2<f32>, size: vec2<f32>, res: vec2<u32>) -> f32 {
    let uv = clamp((p - origin) / size, vec2<f32>(0.0), vec2<f32>(1.0)) * vec2<f32>(res - 1u);
    let i = min(vec2<u32>(floor(uv)), res - 2u);
    let f = uv - vec2<f32>(i);
    let h00 = height_sample(i, res);
    let h10 = height_sample(i + vec2<u32>(1u, 0u), res);
    let h01 = height_sample(i + vec2<u32>(0u, 1u), res);
    let h11 = height_sample(i + vec2<u32>(1u, 1u), res);
    return mix(mix(h00, h10, f.x), mix(h01, h11, f.x), f.y);
}
