// Paper §6.1: bake of the ambient-occlusion and irradiance volumes. One
// thread per voxel casts `directions` rays (a Fibonacci sphere) against the
// heightfield (ray marching) and the static meshes (ray-triangle tests).
// AO is the cosine-weighted unoccluded fraction of the hemisphere about the
// voxel's up (world up, or away from the centre a planet's sky surrounds);
// irradiance is the visible environment radiance, its zenith turned to that
// up, projected into L1 spherical harmonics, so it can be evaluated for a
// normal and its negation.
// It also stores the sun's visibility (8 rays in a narrow cone), so the
// direct sun is shadowed by terrain and static meshes at voxel resolution.
// Output: four planes of Rgba16Float texels (SH red, green, blue; AO and
// sun visibility).
// CPU port: sward::lighting::cpu::bake_voxel.
#import heightfield.wgsl
#import sky_frame.wgsl

// Rust: sward::lighting::BakeParams.
struct BakeParams {
    volume_min: vec4<f32>,
    volume_size: vec4<f32>,
    // xyz voxels, w directions.
    res: vec4<u32>,
    terrain_origin: vec2<f32>,
    terrain_size: vec2<f32>,
    height_res: vec2<u32>,
    env_res: vec2<u32>,
    mesh_count: u32,
    row_texels: u32,
    max_distance: f32,
    surface_offset: f32,
    // xyz: unit vector toward the sun.
    sun_dir: vec4<f32>,
    // xyz: the centre the sky surrounds; w: 1 then (a planet), 0 for world
    // up with the heightfield as ground.
    sky_centre: vec4<f32>,
    // x: the first mesh range that is a chunk of the ground mesh.
    ground_meshes: vec4<u32>,
}

@group(0) @binding(0) var<uniform> bake: BakeParams;
@group(0) @binding(1) var<storage, read> heights: array<f32>;

fn height_sample(i: vec2<u32>, res: vec2<u32>) -> f32 {
    return heights[i.y * res.x + i.x];
}
@group(0) @binding(2) var<storage, read> env: array<vec4<f32>>;
// Three vec4 corners per triangle, world space.
@group(0) @binding(3) var<storage, read> triangles: array<vec4<f32>>;
// Per static mesh: bounding sphere (centre, radius) and (first triangle, count).
@group(0) @binding(4) var<storage, read> mesh_spheres: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read> mesh_ranges: array<vec2<u32>>;
@group(0) @binding(6) var<storage, read_write> planes: array<vec2<u32>>;

const PI: f32 = 3.14159265359;
const SUN_RAYS: u32 = 8u;

fn fibonacci_dir(i: u32, n: u32) -> vec3<f32> {
    let y = 1.0 - (2.0 * f32(i) + 1.0) / f32(n);
    let r = sqrt(max(1.0 - y * y, 0.0));
    let phi = 2.3999632 * f32(i);
    return vec3<f32>(r * cos(phi), y, r * sin(phi));
}

fn env_radiance(d: vec3<f32>) -> vec3<f32> {
    let w = bake.env_res.x;
    let h = bake.env_res.y;
    let u = 0.5 + atan2(d.z, d.x) / (2.0 * PI);
    let v = acos(clamp(d.y, -1.0, 1.0)) / PI;
    let x = min(u32(u * f32(w)), w - 1u);
    let y = min(u32(v * f32(h)), h - 1u);
    return env[y * w + x].xyz;
}

fn terrain_at(p: vec2<f32>) -> f32 {
    return heightfield_at(p, bake.terrain_origin, bake.terrain_size, bake.height_res);
}

fn hits_terrain(p: vec3<f32>, d: vec3<f32>) -> bool {
    if sky_around() {
        return false;
    }
    var t = 0.05;
    let lo = bake.terrain_origin;
    let hi = bake.terrain_origin + bake.terrain_size;
    for (var i = 0u; i < 512u; i++) {
        let q = p + d * t;
        if q.x < lo.x || q.z < lo.y || q.x > hi.x || q.z > hi.y || t > bake.max_distance {
            // Beyond the terrain the ground goes on: a descending ray meets it.
            return d.y < 0.0;
        }
        let h = terrain_at(q.xz);
        if q.y < h {
            return true;
        }
        t += clamp((q.y - h) * 0.5, 0.05, 2.0);
    }
    return false;
}

// Möller-Trumbore, both faces: the ray's distance to the triangle, or -1
// when it misses. CPU: sward::base::geom::ray_triangle.
fn triangle_distance(o: vec3<f32>, d: vec3<f32>, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> f32 {
    let e1 = b - a;
    let e2 = c - a;
    let pv = cross(d, e2);
    let det = dot(e1, pv);
    if abs(det) < 1e-10 {
        return -1.0;
    }
    let s = o - a;
    let u = dot(s, pv) / det;
    let qv = cross(s, e1);
    let v = dot(d, qv) / det;
    let t = dot(e2, qv) / det;
    return select(-1.0, t, u >= 0.0 && v >= 0.0 && u + v <= 1.0);
}

// Whether the ray may meet mesh m (its bounding sphere).
fn near_mesh(m: u32, o: vec3<f32>, d: vec3<f32>) -> bool {
    let s = mesh_spheres[m];
    let oc = o - s.xyz;
    let b = dot(oc, d);
    let c = dot(oc, oc) - s.w * s.w;
    return !(c > 0.0 && (b > 0.0 || b * b < c));
}

fn hits_meshes(o: vec3<f32>, d: vec3<f32>) -> bool {
    for (var m = 0u; m < bake.mesh_count; m++) {
        if !near_mesh(m, o, d) {
            continue;
        }
        let r = mesh_ranges[m];
        for (var k = r.x; k < r.x + r.y; k++) {
            if triangle_distance(o, d, triangles[3u * k].xyz, triangles[3u * k + 1u].xyz, triangles[3u * k + 2u].xyz) > 1e-4 {
                return true;
            }
        }
    }
    return false;
}

// The farthest the ray meets the ground mesh (0 when it does not).
fn farthest_ground(o: vec3<f32>, d: vec3<f32>) -> f32 {
    var far = 0.0;
    for (var m = bake.ground_meshes.x; m < bake.mesh_count; m++) {
        if !near_mesh(m, o, d) {
            continue;
        }
        let r = mesh_ranges[m];
        for (var k = r.x; k < r.x + r.y; k++) {
            far = max(far, triangle_distance(o, d, triangles[3u * k].xyz, triangles[3u * k + 1u].xyz, triangles[3u * k + 2u].xyz));
        }
    }
    return far;
}

fn sky_around() -> bool {
    return bake.sky_centre.w != 0.0;
}

// Where voxel v samples the lighting: a voxel under the ground takes the
// lighting just above it, so trilinear filtering near the surface does not
// darken the grass. Under an around sky "above" is out from the centre,
// past the ground mesh's outermost surface. CPU: cpu::voxel_position.
fn voxel_position(v: vec3<u32>) -> vec3<f32> {
    var p = bake.volume_min.xyz + (vec3<f32>(v) + 0.5) / vec3<f32>(bake.res.xyz) * bake.volume_size.xyz;
    if !sky_around() {
        p.y = max(p.y, terrain_at(p.xz) + bake.surface_offset);
        return p;
    }
    let up = sky_up(p, bake.sky_centre);
    let o = bake.sky_centre.xyz;
    let out = farthest_ground(o, up) + bake.surface_offset;
    if dot(p - o, up) < out {
        p = o + up * out;
    }
    return p;
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let voxel = gid.y * groups.x * 64u + gid.x;
    let res = bake.res.xyz;
    let count = res.x * res.y * res.z;
    if voxel >= count {
        return;
    }
    let v = vec3<u32>(voxel % res.x, (voxel / res.x) % res.y, voxel / (res.x * res.y));
    let p = voxel_position(v);
    let up = sky_up(p, bake.sky_centre);

    let n = bake.res.w;
    let weight = 4.0 * PI / f32(n);
    var sh_r = vec4<f32>(0.0);
    var sh_g = vec4<f32>(0.0);
    var sh_b = vec4<f32>(0.0);
    var ao_open = 0.0;
    var ao_all = 0.0;
    for (var i = 0u; i < n; i++) {
        let d = fibonacci_dir(i, n);
        let open = !hits_terrain(p, d) && !hits_meshes(p, d);
        let rise = dot(d, up);
        if rise > 0.0 {
            ao_all += rise;
            if open {
                ao_open += rise;
            }
        }
        if open {
            let l = env_radiance(to_sky_frame(d, up)) * weight;
            let basis = vec4<f32>(0.2820948, 0.4886025 * d.x, 0.4886025 * d.y, 0.4886025 * d.z);
            sh_r += basis * l.r;
            sh_g += basis * l.g;
            sh_b += basis * l.b;
        }
    }
    let ao = ao_open / max(ao_all, 1e-6);
    var sun = 0.0;
    for (var k = 0u; k < SUN_RAYS; k++) {
        let d = normalize(bake.sun_dir.xyz + 0.06 * fibonacci_dir(k, SUN_RAYS));
        if !hits_terrain(p, d) && !hits_meshes(p, d) {
            sun += 1.0 / f32(SUN_RAYS);
        }
    }
    let plane = res.z * res.y * bake.row_texels;
    let k = (v.z * res.y + v.y) * bake.row_texels + v.x;
    planes[k] = vec2<u32>(pack2x16float(sh_r.xy), pack2x16float(sh_r.zw));
    planes[plane + k] = vec2<u32>(pack2x16float(sh_g.xy), pack2x16float(sh_g.zw));
    planes[2u * plane + k] = vec2<u32>(pack2x16float(sh_b.xy), pack2x16float(sh_b.zw));
    planes[3u * plane + k] = vec2<u32>(pack2x16float(vec2<f32>(ao, sun)), 0u);
}
