// Colliders and static meshes drawn as lit meshes (object-space vertices,
// one instance record each), lit from the same volumes as the grass.
#import layout.wgsl
#import lighting.wgsl

// Rust: sward::render::colliders::MeshInstance.
struct MeshInstance {
    world_from_object: mat4x4<f32>,
    color: vec4<f32>,
}

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<storage, read> instances: array<MeshInstance>;

struct VsIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
}

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) light: vec3<f32>,
    @location(2) @interpolate(flat) color: vec3<f32>,
}

@vertex
fn vs_main(v: VsIn, @builtin(instance_index) j: u32) -> VsOut {
    let inst = instances[j];
    var out: VsOut;
    out.world = (inst.world_from_object * vec4<f32>(v.position, 1.0)).xyz;
    let n = normalize((inst.world_from_object * vec4<f32>(v.normal, 0.0)).xyz);
    out.clip = frame.view_proj * vec4<f32>(out.world, 1.0);
    out.light = light_surface(out.world + n * 0.05, n);
    out.color = inst.color.rgb;
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let fog = exp(-frame.fog_density * length(frame.camera_pos.xyz - in.world));
    return vec4<f32>(mix(frame.sky_horizon.rgb, view_albedo(in.color) * in.light, fog), 1.0);
}
