// Card ceiling: the memory bandwidth a compute kernel reaches,
// copying a buffer 16 bytes per thread. Rust mirror: the identity
// (gpu::ceilings::cpu_copy).

@group(0) @binding(0) var<storage, read> src: array<vec4<u32>>;
@group(0) @binding(1) var<storage, read_write> dst: array<vec4<u32>>;

@compute @workgroup_size(256)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = id.x + id.y * groups.x * 256u;
    if i < arrayLength(&src) {
        dst[i] = src[i];
    }
}
