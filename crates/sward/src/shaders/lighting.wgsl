// Paper §6.1 lighting, shared by every lit pass: the AO and irradiance
// volumes (group 1) sampled per vertex, two-sided for the grass (front,
// back and light through the blade, after Kharlamov et al.), plus the
// direct sun, shadowed by the baked sun visibility. Without volumes (frame.volumes_on == 0) a constant sky ambient
// stands in. Expects `frame` at group 0, binding 0.
// Rust mirror: sward::lighting::sh::ShRgb::irradiance.
#import sky_frame.wgsl

@group(1) @binding(0) var light_sh_r: texture_3d<f32>;
@group(1) @binding(1) var light_sh_g: texture_3d<f32>;
@group(1) @binding(2) var light_sh_b: texture_3d<f32>;
@group(1) @binding(3) var light_ao: texture_3d<f32>;
@group(1) @binding(4) var light_sampler: sampler;
// Sun shadow map of the colliders and static meshes (render::shadow).
@group(1) @binding(5) var sun_shadow_map: texture_depth_2d;
@group(1) @binding(6) var sun_shadow_sampler: sampler_comparison;

// Fraction of the sun reaching p past the colliders and static meshes:
// the shadow map with percentage-closer filtering over 3x3 texels (four
// bilinear comparisons half a texel off the centre); 1 outside the map or
// without one.
fn sun_shadow(p: vec3<f32>) -> f32 {
    if frame.shadow.x == 0.0 {
        return 1.0;
    }
    let c = frame.shadow_view_proj * vec4<f32>(p, 1.0);
    let ndc = c.xyz / c.w;
    let uv = vec2<f32>(0.5 + 0.5 * ndc.x, 0.5 - 0.5 * ndc.y);
    if any(uv < vec2<f32>(0.0)) || any(uv > vec2<f32>(1.0)) || ndc.z > 1.0 {
        return 1.0;
    }
    let depth = ndc.z - frame.shadow.z;
    let h = 0.5 * frame.shadow.y;
    var lit = 0.0;
    lit += textureSampleCompareLevel(sun_shadow_map, sun_shadow_sampler, uv + vec2<f32>(-h, -h), depth);
    lit += textureSampleCompareLevel(sun_shadow_map, sun_shadow_sampler, uv + vec2<f32>(h, -h), depth);
    lit += textureSampleCompareLevel(sun_shadow_map, sun_shadow_sampler, uv + vec2<f32>(-h, h), depth);
    lit += textureSampleCompareLevel(sun_shadow_map, sun_shadow_sampler, uv + vec2<f32>(h, h), depth);
    return 0.25 * lit;
}

// Sky light left at p (normal n) under the colliders: each contact sphere
// takes the cosine-weighted solid angle it subtends, (r / d)^2 cos.
fn contact_occlusion(p: vec3<f32>, n: vec3<f32>) -> f32 {
    var open = 1.0;
    for (var i = 0u; i < u32(frame.shadow.w); i++) {
        let s = frame.contacts[i];
        let d = s.xyz - p;
        let l2 = max(dot(d, d), 1e-6);
        let cosine = max(dot(n, d) * inverseSqrt(l2), 0.0);
        open *= 1.0 - clamp(s.w * s.w / l2, 0.0, 1.0) * cosine;
    }
    return open;
}

struct VolumeSample {
    sh_r: vec4<f32>,
    sh_g: vec4<f32>,
    sh_b: vec4<f32>,
    ao: f32,
    // Fraction of the sun visible (soft shadow at voxel resolution).
    sun: f32,
}

fn sample_volumes(p: vec3<f32>) -> VolumeSample {
    let uvw = (p - frame.volume_min.xyz) * frame.volume_inv_size.xyz;
    var s: VolumeSample;
    s.sh_r = textureSampleLevel(light_sh_r, light_sampler, uvw, 0.0);
    s.sh_g = textureSampleLevel(light_sh_g, light_sampler, uvw, 0.0);
    s.sh_b = textureSampleLevel(light_sh_b, light_sampler, uvw, 0.0);
    let ao_sun = textureSampleLevel(light_ao, light_sampler, uvw, 0.0);
    s.ao = ao_sun.r;
    s.sun = ao_sun.g;
    return s;
}

// The sky light's SH at a volume sample taken at p: the voxel's visible
// irradiance, or (frame.ambient_model 1, as §6.1 describes) the voxel's
// ambient occlusion times the whole environment's irradiance, its zenith
// turned overhead under a sky around a ground mesh (as the bake turns it).
// CPU: sward::lighting::sh::ShRgb::in_sky_frame (times the AO).
fn sky_sample(s: VolumeSample, p: vec3<f32>) -> VolumeSample {
    if frame.ambient_model == 0u {
        return s;
    }
    let up = sky_up(p, frame.sky_centre);
    var e = s;
    e.sh_r = environment_in_sky_frame(frame.environment_sh[0], up) * s.ao;
    e.sh_g = environment_in_sky_frame(frame.environment_sh[1], up) * s.ao;
    e.sh_b = environment_in_sky_frame(frame.environment_sh[2], up) * s.ao;
    return e;
}

// One channel's L1 SH of the environment seen from under the local up: the
// linear band is a vector, turned as the sky's frame turns into the world.
fn environment_in_sky_frame(c: vec4<f32>, up: vec3<f32>) -> vec4<f32> {
    return vec4<f32>(c.x, from_sky_frame(c.yzw, up));
}

// Irradiance of the L1 SH for unit normal n: E = pi c0 Y00 + 2pi/3 c1 . Y1(n).
fn sh_irradiance(s: VolumeSample, n: vec3<f32>) -> vec3<f32> {
    let b = vec4<f32>(0.2820948 * 3.14159265, 0.4886025 * 2.0943951 * n);
    return max(vec3<f32>(dot(s.sh_r, b), dot(s.sh_g, b), dot(s.sh_b, b)), vec3<f32>(0.0));
}

// Debug lighting views (frame.lighting_view): 1 draws the light on white
// surfaces, 2 the baked ambient occlusion alone (white without volumes).
fn view_albedo(albedo: vec3<f32>) -> vec3<f32> {
    return select(albedo, vec3<f32>(1.0), frame.lighting_view != 0u);
}

fn view_occlusion(p: vec3<f32>) -> vec3<f32> {
    if frame.volumes_on == 0.0 {
        return vec3<f32>(1.0);
    }
    return vec3<f32>(sample_volumes(p).ao);
}

// The constant sky ambient on a surface at p with normal n, brighter as n
// faces up (away from the centre of a sky around a ground mesh).
// CPU: the sky probe's test (tests/it/lighting.rs).
fn flat_ambient(p: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    return frame.ambient.rgb * (0.6 + 0.4 * dot(n, sky_up(p, frame.sky_centre)));
}

// Light reaching a surface with normal n, divided by pi (so albedo * light
// is the outgoing radiance of a Lambertian surface): sky from the volumes
// (or the constant ambient) plus the sun.
fn light_surface(p: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    if frame.lighting_view == 2u {
        return view_occlusion(p);
    }
    let sun = frame.sun_color.rgb * max(dot(n, frame.sun_dir.xyz), 0.0) * sun_shadow(p);
    let contact = contact_occlusion(p, n);
    if frame.volumes_on == 0.0 {
        return flat_ambient(p, n) * contact + sun;
    }
    let s = sky_sample(sample_volumes(p), p);
    return sh_irradiance(s, n) / 3.14159265 * contact + sun * s.sun;
}

// Self-occlusion of the grass layer: 1 - s (1 - h)^2 for the height h in the
// clump (0 at the root, 1 at the top) and strength s = frame.self_occlusion.
fn self_occlusion(height01: f32) -> f32 {
    let d = 1.0 - clamp(height01, 0.0, 1.0);
    return 1.0 - frame.self_occlusion * d * d;
}

// Two-sided light of a grass vertex: the side facing the eye gets its
// irradiance and sun; light from behind passes through with the
// translucency frame.translucency.
fn light_grass(p: vec3<f32>, n_any: vec3<f32>, height01: f32) -> vec3<f32> {
    if frame.lighting_view == 2u {
        return view_occlusion(p);
    }
    let n = select(-n_any, n_any, dot(n_any, frame.camera_pos.xyz - p) >= 0.0);
    let l = frame.sun_dir.xyz;
    let t = frame.translucency;
    var sun = frame.sun_color.rgb * (max(dot(n, l), 0.0) + t * max(-dot(n, l), 0.0)) * sun_shadow(p);
    var sky: vec3<f32>;
    if frame.volumes_on == 0.0 {
        sky = frame.ambient.rgb;
    } else {
        let s = sky_sample(sample_volumes(p), p);
        sky = (sh_irradiance(s, n) + t * sh_irradiance(s, -n)) / 3.14159265;
        sun *= s.sun;
    }
    // Blades take the sky from overhead (away from the centre of a sky
    // around a ground mesh): the contact spheres occlude it.
    sky *= contact_occlusion(p, sky_up(p, frame.sky_centre));
    return (sky + sun) * self_occlusion(height01);
}
