// Test kernel: evaluates the wind pose of clumps, so tests can compare the
// shared WGSL wind and pose functions with their Rust mirrors.
#import layout.wgsl
#import wind.wgsl
#import pose.wgsl

@group(0) @binding(0) var<uniform> wind: Wind;
@group(0) @binding(1) var<storage, read> clumps: array<Clump>;
@group(0) @binding(2) var<storage, read_write> corners: array<vec4<f32>>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i >= arrayLength(&clumps) {
        return;
    }
    let q = clump_wind_corners(clumps[i], wind);
    for (var k = 0u; k < 4u; k++) {
        corners[4u * i + k] = vec4<f32>(q[k], 0.0);
    }
}
