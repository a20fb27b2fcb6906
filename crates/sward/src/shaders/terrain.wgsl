// Terrain: the heightfield mesh, lit per fragment from the same sun, sky,
// volumes and shadow map as the grass. Its albedo follows the layout (look.wgsl): grass
// floor where the extent map grows grass, textured soil where it does not.
#import layout.wgsl
#import lighting.wgsl
#import look.wgsl

@group(0) @binding(0) var<uniform> frame: Frame;

struct VsIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) extent: f32,
}

struct VsOut {
    // Invariant: the depth pass and the colour pass (depth test at equal
    // depth, render::terrain) must compute the same depth.
    @builtin(position) @invariant clip: vec4<f32>,
    @location(0) normal: vec3<f32>,
    @location(1) extent: f32,
    @location(2) world: vec3<f32>,
    // look.wgsl ground_low, per vertex: it varies over metres.
    @location(3) low: vec2<f32>,
}

@vertex
fn vs_main(v: VsIn) -> VsOut {
    var out: VsOut;
    out.clip = frame.view_proj * vec4<f32>(v.position, 1.0);
    out.normal = v.normal;
    out.extent = v.extent;
    out.world = v.position;
    out.low = ground_low(v.position.xz);
    return out;
}

// The depth pass: the terrain's depth before the grass (an occluder for the
// culling and the grass's depth test), no colour.
// No discard in either stage: the depth test runs before the fragment stage
// (the colour pass comes after the grass, behind most of it).
@fragment
fn fs_depth(in: VsOut) -> @location(0) vec4<f32> {
    return vec4<f32>(0.0);
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    if frame.bare_ground == 1u {
        // Debug view: every visible terrain pixel, to measure the gaps.
        return vec4<f32>(1.0, 0.0, 1.0, 1.0);
    }
    var base: vec3<f32>;
    if frame.floor_color.w == 1.0 {
        base = ground_albedo(in.world.xz, in.extent, in.low);
    } else {
        // The flat blend of before (look.ground off).
        base = mix(vec3<f32>(0.23, 0.17, 0.11), vec3<f32>(0.10, 0.17, 0.05), smoothstep(0.05, 0.6, in.extent));
    }
    let n = normalize(in.normal);
    let light = light_surface(in.world + n * 0.05, n);
    let fog = exp(-frame.fog_density * length(frame.camera_pos.xyz - in.world));
    return vec4<f32>(mix(frame.sky_horizon.rgb, view_albedo(base) * light, fog), 1.0);
}
