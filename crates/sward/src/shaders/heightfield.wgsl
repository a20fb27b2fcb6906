// Bilinear heightfield lookup shared by the passes that read the terrain
// (generation, lighting bake). Each kernel declares
// `var<storage, read> heights: array<f32>`.
// Rust mirror: sward::scene::Terrain::height.

fn heightfield_at(p: vec2<f32>, origin: vec2<f32>, size: vec2<f32>, res: vec2<u32>) -> f32 {
    let uv = clamp((p - origin) / size, vec2<f32>(0.0), vec2<f32>(1.0)) * vec2<f32>(res - 1u);
    let i = min(vec2<u32>(floor(uv)), res - 2u);
    let f = uv - vec2<f32>(i);
    let k = i.y * res.x + i.x;
    let h00 = heights[k];
    let h10 = heights[k + 1u];
    let h01 = heights[k + res.x];
    let h11 = heights[k + res.x + 1u];
    return mix(mix(h00, h10, f.x), mix(h01, h11, f.x), f.y);
}
