// Shading shared by the quad pass and the refined-mesh pass (§6): per-vertex
// two-sided light, the clump texture's colour and alpha in the fragment stage.
// Expects `frame`, `grass_textures` and `grass_sampler` bindings.

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) @interpolate(flat) layer: u32,
    @location(2) light: vec3<f32>,
    @location(3) fog: f32,
}

// Placeholder lighting until the AO / irradiance volumes arrive: sun and sky
// ambient, two-sided, with a little light through the blades from behind, and
// darker toward the base of the clump where the blades shade each other.
fn light_vertex(p: vec3<f32>, n_front: vec3<f32>, height01: f32) -> vec3<f32> {
    let to_eye = frame.camera_pos.xyz - p;
    let n = select(-n_front, n_front, dot(n_front, to_eye) >= 0.0);
    let l = frame.sun_dir.xyz;
    let front = max(dot(n, l), 0.0);
    let back = max(-dot(n, l), 0.0) * 0.45;
    let occlusion = mix(0.35, 1.0, height01);
    return (frame.ambient.rgb + frame.sun_color.rgb * (front + back)) * occlusion;
}

fn shade_grass(in: VsOut) -> vec4<f32> {
    let texel = textureSample(grass_textures, grass_sampler, in.uv, in.layer);
    var alpha = texel.a;
    if frame.flags.x == 0u {
        // Without alpha-to-coverage: alpha test at one half.
        if alpha < 0.5 {
            discard;
        }
        alpha = 1.0;
    }
    let color = mix(frame.sky_horizon.rgb, texel.rgb * in.light, in.fog);
    return vec4<f32>(color, alpha);
}
