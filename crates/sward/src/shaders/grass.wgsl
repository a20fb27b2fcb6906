// Paper §6: undeformed clumps as instanced quads. The vertex stage pulls the
// clump from the clump buffer, applies the wind to the upper vertices and lights
// the vertex (two-sided); the fragment stage multiplies with the clump texture,
// whose alpha drives alpha-to-coverage (§6.2).
// With GPU culling the instance index goes through the list the cull kernel
// compacted; the distance LOD scales the quad about its root (lod.wgsl).
#import layout.wgsl
#import wind.wgsl
#import pose.wgsl
#import lod.wgsl
#import lighting.wgsl
#import grass_shading.wgsl

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<storage, read> clumps: array<Clump>;
@group(0) @binding(2) var grass_textures: texture_2d_array<f32>;
@group(0) @binding(3) var grass_sampler: sampler;
@group(0) @binding(4) var<storage, read> visible: array<u32>;

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> VsOut {
    let ci = select(ii, visible[ii], frame.culled_list == 1u);
    let c = clumps[ci];
    var out: VsOut;
    if c.slot != NO_SLOT && frame.refined_drawn == 1u {
        // Deformed: drawn by the refined-mesh pass instead.
        out.clip = vec4<f32>(0.0, 0.0, -1.0, 1.0);
        return out;
    }
    var q = clump_wind_corners(c, frame.wind);
    if frame.lod_on == 1u {
        let s = lod_scale(ci, distance(frame.camera_pos.xyz, c.position), frame.lod);
        if s <= 0.0 {
            out.clip = vec4<f32>(0.0, 0.0, -1.0, 1.0);
            return out;
        }
        q = scale_corners(q, c.position, s);
    }
    let corner = array<u32, 6>(0u, 1u, 2u, 2u, 1u, 3u)[vi];
    let p = q[corner];
    let n = normalize(cross(q[1] - q[0], q[2] - q[0]));
    let top = f32(corner >> 1u);
    out.clip = frame.view_proj * vec4<f32>(p, 1.0);
    out.uv = vec2<f32>(f32(corner & 1u), 1.0 - top);
    out.layer = clump_texture(c);
    out.light = light_vertex(p, n, top);
    out.fog = exp(-frame.fog_density * length(frame.camera_pos.xyz - p));
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    return shade_grass(in);
}
