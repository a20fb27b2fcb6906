// Paper §6: undeformed clumps as instanced quads. The vertex stage pulls the
// clump from the clump buffer, applies the wind to the upper vertices and lights
// the vertex (two-sided); the fragment stage multiplies with the clump texture,
// whose alpha drives alpha-to-coverage (§6.2).
// Includes: layout.wgsl, wind.wgsl, pose.wgsl.

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<storage, read> clumps: array<Clump>;
@group(0) @binding(2) var grass_textures: texture_2d_array<f32>;
@group(0) @binding(3) var grass_sampler: sampler;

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

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> VsOut {
    let c = clumps[ii];
    let q = clump_wind_corners(c, frame.wind);
    let corner = array<u32, 6>(0u, 1u, 2u, 2u, 1u, 3u)[vi];
    let p = q[corner];
    let n = normalize(cross(q[1] - q[0], q[2] - q[0]));
    let top = f32(corner >> 1u);
    var out: VsOut;
    out.clip = frame.view_proj * vec4<f32>(p, 1.0);
    out.uv = vec2<f32>(f32(corner & 1u), 1.0 - top);
    out.layer = clump_texture(c);
    out.light = light_vertex(p, n, top);
    out.fog = exp(-frame.fog.x * length(frame.camera_pos.xyz - p));
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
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
