// Paper §6: undeformed clumps as instanced quads. The vertex stage pulls the
// clump from the clump buffer, applies the wind to the upper vertices and lights
// the vertex (two-sided); the fragment stage multiplies with the clump texture,
// whose alpha drives alpha-to-coverage (§6.2).
// With GPU culling the instance index goes through the list the cull kernel
// compacted; the distance LOD scales the quad about its root (lod.wgsl).
// Near the eye a clump may be drawn as frame.crossed_quads quads at equal
// angles about its root (six vertices each), so it is not flat from above.
#import layout.wgsl
#import wind.wgsl
#import pose.wgsl
#import lod.wgsl
#import lighting.wgsl
#import look.wgsl
#import grass_shading.wgsl

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<storage, read> clumps: array<Clump>;
@group(0) @binding(2) var grass_textures: texture_2d_array<f32>;
@group(0) @binding(3) var grass_sampler: sampler;
@group(0) @binding(4) var<storage, read> visible: array<u32>;

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> VsOut {
    let ci = select(ii, visible[ii], frame.culled_list == 1u);
    var c = clumps[ci];
    var out: VsOut;
    if c.slot != NO_SLOT && frame.refined_drawn == 1u {
        // Deformed: drawn by the refined-mesh pass instead.
        out.clip = vec4<f32>(0.0, 0.0, -1.0, 1.0);
        return out;
    }
    let quad = vi / 6u;
    var width = 1.0;
    if quad > 0u {
        // Extra crossed quad: turned about the root, another image, and
        // narrowed to nothing over the last fifth of the distance.
        let d = distance(frame.camera_pos.xyz, c.position);
        width = 1.0 - smoothstep(0.8 * frame.crossed_distance, frame.crossed_distance, d);
        if width <= 0.0 {
            out.clip = vec4<f32>(0.0, 0.0, -1.0, 1.0);
            return out;
        }
        c.yaw += f32(quad) * (TAU * 0.5) / f32(frame.crossed_quads);
        c.info = (c.info & ~0xffu) | ((clump_texture(c) + quad * 3u) % frame.texture_layers);
    }
    var q = clump_wind_corners(c, frame.wind);
    if width < 1.0 {
        q = narrow_corners(q, width);
    }
    if frame.lod_on == 1u {
        let s = lod_scale(ci, distance(frame.camera_pos.xyz, c.position), frame.lod);
        if s <= 0.0 {
            out.clip = vec4<f32>(0.0, 0.0, -1.0, 1.0);
            return out;
        }
        q = scale_corners(q, c.position, s);
    }
    let corner = array<u32, 6>(0u, 1u, 2u, 2u, 1u, 3u)[vi % 6u];
    let p = q[corner];
    let n = normalize(cross(q[1] - q[0], q[2] - q[0]));
    let top = f32(corner >> 1u);
    out.clip = frame.view_proj * vec4<f32>(p, 1.0);
    out.uv = vec2<f32>(f32(corner & 1u), 1.0 - top);
    out.layer = clump_texture(c);
    out.variety = clump_variety(c);
    out.light = light_vertex(p, n, top);
    out.fog = exp(-frame.fog_density * length(frame.camera_pos.xyz - p));
    return out;
}

// The quad narrowed about its vertical centre line by `width` (0 to 1).
fn narrow_corners(q: array<vec3<f32>, 4>, width: f32) -> array<vec3<f32>, 4> {
    let bottom = 0.5 * (q[0] + q[1]);
    let top = 0.5 * (q[2] + q[3]);
    return array<vec3<f32>, 4>(
        mix(bottom, q[0], width),
        mix(bottom, q[1], width),
        mix(top, q[2], width),
        mix(top, q[3], width),
    );
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    return shade_grass(in);
}
