// Test kernel: evaluates `sh_irradiance` of lighting.wgsl for given SH
// coefficients and normals, to compare with sward::lighting::sh.
#import layout.wgsl
#import lighting.wgsl

@group(0) @binding(0) var<uniform> frame: Frame;
// Per case: SH red, green, blue (4 coefficients each) and the normal.
@group(0) @binding(1) var<storage, read> cases: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read_write> result: array<vec4<f32>>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if 4u * i >= arrayLength(&cases) {
        return;
    }
    var s: VolumeSample;
    s.sh_r = cases[4u * i];
    s.sh_g = cases[4u * i + 1u];
    s.sh_b = cases[4u * i + 2u];
    s.ao = 1.0;
    s.sun = 1.0;
    result[i] = vec4<f32>(sh_irradiance(s, cases[4u * i + 3u].xyz), 0.0);
}
