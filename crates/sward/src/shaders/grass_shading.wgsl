// Shading shared by the quad pass and the refined-mesh pass (§6): per-vertex
// two-sided light, the clump texture's colour and alpha in the fragment stage.
// Expects `frame`, `grass_textures` and `grass_sampler` bindings and look.wgsl.

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) @interpolate(flat) layer: u32,
    @location(2) light: vec3<f32>,
    @location(3) fog: f32,
    // The clump's colour variety (look.wgsl clump_variety).
    @location(4) @interpolate(flat) variety: vec3<f32>,
}

// Per-vertex light of a grass vertex (two-sided, see lighting.wgsl).
fn light_vertex(p: vec3<f32>, n_front: vec3<f32>, height01: f32) -> vec3<f32> {
    return light_grass(p, n_front, height01);
}

fn shade_grass(in: VsOut) -> vec4<f32> {
    let texel = textureSample(grass_textures, grass_sampler, in.uv, in.layer);
    // With alpha-to-coverage, alpha becomes a ramp one pixel wide about the
    // cut-off (one half, which the coverage-keeping mipmaps hold): a pixel
    // inside a blade covers all its samples and one outside none, so only
    // the blade's edge dithers. The texels' own soft alpha gave most covered
    // pixels part of their samples, which costs the 4x MSAA target 2.4x the
    // grass time of an alpha test (H100, docs/PERFORMANCE.md).
    let ramp = max(fwidth(texel.a), 1e-4);
    var alpha = texel.a;
    if frame.alpha_to_coverage == 1u {
        alpha = clamp((texel.a - 0.5) / ramp + 0.5, 0.0, 1.0);
    }
    if frame.alpha_to_coverage == 0u {
        // Without alpha-to-coverage: alpha test at one half.
        if alpha < 0.5 {
            discard;
        }
        alpha = 1.0;
    }
    let albedo = vary_albedo(texel.rgb, in.variety);
    let color = mix(frame.sky_horizon.rgb, view_albedo(albedo) * in.light, in.fog);
    return vec4<f32>(encode_output(color), alpha);
}

// Linear radiance as the target stores it (see `Frame.encode_srgb`).
fn encode_output(linear: vec3<f32>) -> vec3<f32> {
    if frame.encode_srgb == 0u {
        return linear;
    }
    let c = clamp(linear, vec3<f32>(0.0), vec3<f32>(1.0));
    return select(1.055 * pow(c, vec3<f32>(1.0 / 2.4)) - 0.055, c * 12.92, c <= vec3<f32>(0.0031308));
}
