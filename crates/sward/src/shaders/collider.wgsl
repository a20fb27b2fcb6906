// Colliders drawn as lit meshes (object-space vertices, rigid transform).
// Includes: layout.wgsl, collision.wgsl.

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<storage, read> colliders: array<Collider>;

struct VsIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
}

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal: vec3<f32>,
    @location(1) world: vec3<f32>,
}

@vertex
fn vs_main(v: VsIn, @builtin(instance_index) j: u32) -> VsOut {
    let m = colliders[j].world_from_object;
    var out: VsOut;
    out.world = (m * vec4<f32>(v.position, 1.0)).xyz;
    out.normal = (m * vec4<f32>(v.normal, 0.0)).xyz;
    out.clip = frame.view_proj * vec4<f32>(out.world, 1.0);
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let n = normalize(in.normal);
    let base = vec3<f32>(0.55, 0.35, 0.25);
    let light = frame.ambient.rgb * (0.7 + 0.3 * n.y) + frame.sun_color.rgb * max(dot(n, frame.sun_dir.xyz), 0.0);
    let fog = exp(-frame.fog.x * length(frame.camera_pos.xyz - in.world));
    return vec4<f32>(mix(frame.sky_horizon.rgb, base * light, fog), 1.0);
}
