// Paper §6: undeformed clumps as instanced quads. The vertex stage pulls the
// clump from the clump buffer, applies the wind to the upper vertices and lights
// the vertex (two-sided); the fragment stage multiplies with the clump texture,
// whose alpha drives alpha-to-coverage (§6.2).
// With GPU culling the instance index goes through the list the cull kernel
// compacted; the distance LOD scales the quad about its root (lod.wgsl).
// Near the eye a clump may be drawn as frame.crossed_quads quads at equal
// angles about its root, so it is not flat from above. With trimmed
// billboards (frame.trim) each quad is its image's outline polygon
// (render::outline), a fan of OUTLINE_VERTICES - 2 triangles.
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
// Trimmed billboards: OUTLINE_VERTICES uv points per clump image, two per vec4.
@group(0) @binding(5) var<storage, read> outlines: array<vec4<f32>>;
// Lasting trails, one per clump (pose.wgsl): a trampled card stays bent.
@group(0) @binding(6) var<storage, read> trails: array<vec2<u32>>;

// Vertices per quad (the index list, render::grass::clump_indices, makes
// the triangles): four corners, or the trimmed outline's vertices.
fn vertices_per_quad() -> u32 {
    return select(4u, OUTLINE_VERTICES, frame.trim == 1u);
}

// Texture coordinate (u right, v down) of vertex k of a quad: a corner, or
// vertex k of the clump image's outline when the outline holds there
// (`outline_holds`; else the outline's vertices fall on the corners).
fn quad_uv(k: u32, layer: u32, trimmed: bool) -> vec2<f32> {
    if frame.trim == 0u {
        return vec2<f32>(f32(k & 1u), 1.0 - f32(k >> 1u));
    }
    if !trimmed {
        let full = array<vec2<f32>, 4>(vec2<f32>(0.0, 0.0), vec2<f32>(0.0, 1.0), vec2<f32>(1.0, 1.0), vec2<f32>(1.0, 0.0));
        return full[min(k, 3u)];
    }
    let pair = outlines[layer * (OUTLINE_VERTICES / 2u) + k / 2u];
    return select(pair.xy, pair.zw, (k & 1u) == 1u);
}

// Whether the GPU's mip level over quad q (from the screen-space Jacobian
// of its texture mapping) stays below TRIM_MAX_LOD, with one level of
// margin for perspective across the quad: only then does the outline,
// built from levels 0..=TRIM_MAX_LOD, contain every texel it samples.
fn outline_holds(q: array<vec3<f32>, 4>) -> bool {
    if frame.viewport.x <= 0.0 {
        return false;
    }
    let c0 = frame.view_proj * vec4<f32>(q[0], 1.0);
    let c1 = frame.view_proj * vec4<f32>(q[1], 1.0);
    let c2 = frame.view_proj * vec4<f32>(q[2], 1.0);
    if min(c0.w, min(c1.w, c2.w)) <= 1e-4 {
        return false;
    }
    let half = 0.5 * frame.viewport;
    let s0 = c0.xy / c0.w * half;
    // Pixels per unit of u and of v.
    let eu = c1.xy / c1.w * half - s0;
    let ev = c2.xy / c2.w * half - s0;
    let det = abs(eu.x * ev.y - eu.y * ev.x);
    if det < 1e-6 {
        return false;
    }
    let texels = f32(textureDimensions(grass_textures).x);
    let rho = texels * max(length(vec2<f32>(ev.y, eu.y)), length(vec2<f32>(ev.x, eu.x))) / det;
    return log2(rho) + 1.0 <= f32(TRIM_MAX_LOD);
}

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
    let per_quad = vertices_per_quad();
    let quad = vi / per_quad;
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
        c = clump_turned(c, f32(quad) * (TAU * 0.5) / f32(frame.crossed_quads));
        c.info = (c.info & ~0xffu) | ((clump_texture(c) + quad * 3u) % frame.texture_layers);
    }
    var q = clump_posed_corners(c, frame.wind, trails[ci], frame.sim_clock, frame.trail_duration);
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
    let layer = clump_texture(c);
    let uv = quad_uv(vi % per_quad, layer, frame.trim == 1u && outline_holds(q));
    // The quad is a parallelogram: the texture maps onto it affinely, so
    // any triangulation samples the same texels.
    let height01 = 1.0 - uv.y;
    let p = mix(mix(q[0], q[1], uv.x), mix(q[2], q[3], uv.x), height01);
    let n = normalize(cross(q[1] - q[0], q[2] - q[0]));
    out.clip = frame.view_proj * vec4<f32>(p, 1.0);
    out.uv = uv;
    out.layer = layer;
    out.variety = clump_variety(c);
    out.light = light_vertex(p, n, height01);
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
