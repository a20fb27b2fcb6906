// Terrain: the heightfield mesh, lit by the same sun and sky as the grass.
// Ground under the grass is greener; clearings (extent 0) show soil.
// Lit per vertex from the same volumes as the grass.
#import layout.wgsl
#import lighting.wgsl

@group(0) @binding(0) var<uniform> frame: Frame;

struct VsIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) extent: f32,
}

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal: vec3<f32>,
    @location(1) extent: f32,
    @location(2) world: vec3<f32>,
    @location(3) light: vec3<f32>,
}

@vertex
fn vs_main(v: VsIn) -> VsOut {
    var out: VsOut;
    out.clip = frame.view_proj * vec4<f32>(v.position, 1.0);
    out.normal = v.normal;
    out.extent = v.extent;
    out.world = v.position;
    out.light = light_surface(v.position + v.normal * 0.05, normalize(v.normal));
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let soil = vec3<f32>(0.23, 0.17, 0.11);
    let turf = vec3<f32>(0.10, 0.17, 0.05);
    let base = mix(soil, turf, smoothstep(0.05, 0.6, in.extent));
    let light = in.light;
    let fog = exp(-frame.fog_density * length(frame.camera_pos.xyz - in.world));
    return vec4<f32>(mix(frame.sky_horizon.rgb, view_albedo(base) * light, fog), 1.0);
}
