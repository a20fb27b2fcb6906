// Test kernel: the sky light of lighting.wgsl's `sky_sample` (the frame's
// ambient model, environment and sky centre) for given points, normals and
// ambient occlusion, to compare with sward::lighting::sh::ShRgb::in_sky_frame,
// and its `flat_ambient` (two results per case).
#import layout.wgsl
#import lighting.wgsl

@group(0) @binding(0) var<uniform> frame: Frame;
// Per case: the point (w: its AO) and the normal.
@group(0) @binding(1) var<storage, read> cases: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read_write> result: array<vec4<f32>>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if 2u * i >= arrayLength(&cases) {
        return;
    }
    let p = cases[2u * i];
    var s: VolumeSample;
    s.sh_r = vec4<f32>(0.0);
    s.sh_g = vec4<f32>(0.0);
    s.sh_b = vec4<f32>(0.0);
    s.ao = p.w;
    s.sun = 1.0;
    let n = cases[2u * i + 1u].xyz;
    result[2u * i] = vec4<f32>(sh_irradiance(sky_sample(s, p.xyz), n), 0.0);
    result[2u * i + 1u] = vec4<f32>(flat_ambient(p.xyz, n), 0.0);
}
