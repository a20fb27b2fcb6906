// Draws the renderer's resolved frame onto the window: one triangle that
// covers the screen, the frame sampled bilinearly (it may be smaller or
// larger than the window). The frame's alpha holds grass coverage, not
// opacity, so the output is opaque.

// 1 when the window's format is not sRGB: then the shader encodes.
override encode_srgb: bool = false;

@group(0) @binding(0) var frame_texture: texture_2d<f32>;
@group(0) @binding(1) var frame_sampler: sampler;

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
}

@vertex
fn vs_main(@builtin(vertex_index) vi: u32) -> VsOut {
    // Vertices (-1, -1), (3, -1), (-1, 3): the triangle covers the screen.
    let xy = vec2<f32>(f32((vi << 1u) & 2u), f32(vi & 2u)) * 2.0 - 1.0;
    var out: VsOut;
    out.clip = vec4<f32>(xy, 0.0, 1.0);
    out.uv = vec2<f32>(xy.x, -xy.y) * 0.5 + 0.5;
    return out;
}

fn srgb_encode(c: vec3<f32>) -> vec3<f32> {
    let lo = c * 12.92;
    let hi = 1.055 * pow(c, vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(hi, lo, c <= vec3<f32>(0.0031308));
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    // Sampling the sRGB frame gives linear colour.
    let c = textureSample(frame_texture, frame_sampler, in.uv).rgb;
    return vec4<f32>(select(c, srgb_encode(c), encode_srgb), 1.0);
}
