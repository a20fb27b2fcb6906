// Sky background: a full-screen triangle at the far plane shaded by the view
// ray, horizon to zenith, with a sun disc; drawn after the terrain.
#import layout.wgsl

@group(0) @binding(0) var<uniform> frame: Frame;

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) ndc: vec2<f32>,
}

@vertex
fn vs_main(@builtin(vertex_index) vi: u32) -> VsOut {
    let xy = vec2<f32>(f32((vi << 1u) & 2u), f32(vi & 2u)) * 2.0 - 1.0;
    var out: VsOut;
    // At the far plane: drawn after the terrain, only where it is not.
    out.clip = vec4<f32>(xy, 1.0, 1.0);
    out.ndc = xy;
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let far = frame.inv_view_proj * vec4<f32>(in.ndc, 1.0, 1.0);
    let dir = normalize(far.xyz / far.w - frame.camera_pos.xyz);
    let up = clamp(dir.y, 0.0, 1.0);
    var color = mix(frame.sky_horizon.rgb, frame.sky_zenith.rgb, pow(up, 0.6));
    let sun = max(dot(dir, frame.sun_dir.xyz), 0.0);
    color += frame.sun_color.rgb * (pow(sun, 800.0) * 4.0 + pow(sun, 12.0) * 0.15);
    return vec4<f32>(color, 1.0);
}
