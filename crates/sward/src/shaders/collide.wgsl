// Paper §5.2-5.4: the collision pass over the clumps of possibly colliding
// octree nodes. Bounding sphere of the wind-posed billboard against the
// colliders' spheres; on a hit, the refined mesh (from the slot pool, or
// initialised from the wind pose) is tested vertex by vertex against each
// overlapping collider's distance cube map, eq. (1)-(3), pushed out along
// the stored normal, eq. (4)-(5), then shaped by the spring network,
// eq. (6)-(7). Contact resets the recover time. A clump starts from the
// pose it is drawn in (its lasting trail's bent card, pose.wgsl); with
// lasting trails one that gets no slot keeps its pushed pose as a trail.
// CPU port: sward::sim::cpu::collide_clump.
#import layout.wgsl
#import wind.wgsl
#import pose.wgsl
#import collision.wgsl
#import distance_volume.wgsl
#import heightfield.wgsl
#import chunks.wgsl
#import trail_mesh.wgsl

@group(0) @binding(0) var<uniform> params: SimParams;
@group(0) @binding(1) var<storage, read_write> clumps: array<Clump>;
@group(0) @binding(2) var<storage, read> colliders: array<Collider>;
// The bits of (distance, normal xyz) as f32 (see sim::cubemap::FORMAT).
@group(0) @binding(3) var cube_maps: texture_2d_array<u32>;
// Per workgroup (first clump, count <= 64, its collider list), then the
// lists (see chunks.wgsl).
@group(0) @binding(4) var<storage, read> chunks: array<u32>;
@group(0) @binding(5) var<storage, read_write> slot_info: array<SlotInfo>;
// Per slot its current vertices, then its vertices at the last contact
// (refined_index, contact_index): one buffer, so the pass keeps within
// WebGPU's eight storage buffers a stage.
@group(0) @binding(6) var<storage, read_write> slot_vertices: array<vec4<f32>>;
@group(0) @binding(7) var<storage, read_write> free_slots: array<u32>;
@group(0) @binding(8) var<storage, read_write> counters: PoolCounters;
@group(0) @binding(9) var<storage, read_write> trails: array<vec2<u32>>;
// Every shape's signed distance volume, stacked along depth (sim::volume).
@group(0) @binding(10) var volumes: texture_3d<f32>;
// The terrain's heights (params.ground_*; sim::ground), when params.ground is 1.
@group(0) @binding(11) var ground_heights: texture_2d<f32>;
// The finer volumes of larger shapes (a collider's fine_volume), a slot of
// as many slices as the texture is wide each.
@group(0) @binding(12) var fine_volumes: texture_3d<f32>;

fn height_sample(i: vec2<u32>, res: vec2<u32>) -> f32 {
    return textureLoad(ground_heights, i, 0).x;
}

// p lifted to GROUND_CLEARANCE above the ground where it is below it (xyz),
// and how far below it was (w; at most 0: at or above). The ground is the
// heightfield under p (lifted straight up), or without one the plane
// through the clump's root across its up vector (lifted along up).
// CPU: sim::ground::ClumpGround::lift.
fn lift_above_ground(p: vec3<f32>, root: vec3<f32>, up: vec3<f32>) -> vec4<f32> {
    if params.ground == 1u {
        let h = heightfield_at(p.xz, params.ground_min, params.ground_size, params.ground_res);
        let below = h + GROUND_CLEARANCE - p.y;
        return vec4<f32>(p + vec3<f32>(0.0, max(below, 0.0), 0.0), below);
    }
    let below = GROUND_CLEARANCE - dot(p - root, up);
    return vec4<f32>(p + up * max(below, 0.0), below);
}

// Colliders tested against one clump: the first MAX_TOUCHING (by index)
// whose bounding sphere meets the clump's, taken from the colliders its
// octree leaf met (ascending, a superset). Rust: sim::cpu::MAX_TOUCHING.

struct Touching {
    count: u32,
    ids: array<u32, MAX_TOUCHING>,
}

// Baseline: the collider is its bounding sphere. Vertices land a skin
// outside it, so a pushed vertex is not found inside again by rounding.
fn push_out_of_sphere(p: vec3<f32>, s: vec4<f32>) -> vec4<f32> {
    let l = p - s.xyz;
    let d = length(l);
    if d >= s.w || d < 1e-6 {
        return vec4<f32>(p, 0.0);
    }
    return vec4<f32>(s.xyz + l * ((s.w + SPHERE_SKIN) / d), 1.0);
}

fn volume_voxel(i: vec3<u32>, fine: bool) -> f32 {
    if fine {
        return textureLoad(fine_volumes, i, 0).x;
    }
    return textureLoad(volumes, i, 0).x;
}

// The collider's signed distance (x) and its gradient (yzw), object units,
// trilinear in its volume at object point o; x = 1e30 outside the voxel
// centres' box (outside the shape, whose cube lies a voxel inside).
// Rust: sim::volume::cpu::DistanceVolume::sample.
fn volume_sample(o: vec3<f32>, col: Collider) -> vec4<f32> {
    let r = col.volume_resolution;
    let g = volume_coords(o, col.cube, r);
    if any(g < vec3<f32>(0.0)) || any(g > vec3<f32>(f32(r - 1u))) {
        return vec4<f32>(1e30, 0.0, 0.0, 0.0);
    }
    let i0 = min(vec3<u32>(floor(g)), vec3<u32>(r - 2u));
    let f = g - vec3<f32>(i0);
    let fine = col.fine_volume != 0u;
    // A slot of the volume texture is params.volume_resolution slices deep,
    // one of the fine texture as deep as that texture is wide.
    let first = select(col.map * params.volume_resolution, (col.fine_volume - 1u) * textureDimensions(fine_volumes).x, fine);
    let b = vec3<u32>(i0.x, i0.y, i0.z + first);
    let d000 = volume_voxel(b, fine);
    let d100 = volume_voxel(b + vec3<u32>(1u, 0u, 0u), fine);
    let d010 = volume_voxel(b + vec3<u32>(0u, 1u, 0u), fine);
    let d110 = volume_voxel(b + vec3<u32>(1u, 1u, 0u), fine);
    let d001 = volume_voxel(b + vec3<u32>(0u, 0u, 1u), fine);
    let d101 = volume_voxel(b + vec3<u32>(1u, 0u, 1u), fine);
    let d011 = volume_voxel(b + vec3<u32>(0u, 1u, 1u), fine);
    let d111 = volume_voxel(b + vec3<u32>(1u, 1u, 1u), fine);
    let value = mix(mix(mix(d000, d100, f.x), mix(d010, d110, f.x), f.y), mix(mix(d001, d101, f.x), mix(d011, d111, f.x), f.y), f.z);
    let gx = mix(mix(d100 - d000, d110 - d010, f.y), mix(d101 - d001, d111 - d011, f.y), f.z);
    let gy = mix(mix(d010 - d000, d110 - d100, f.x), mix(d011 - d001, d111 - d101, f.x), f.z);
    let gz = mix(mix(d001 - d000, d101 - d100, f.x), mix(d011 - d010, d111 - d110, f.x), f.y);
    let voxel = 2.0 * volume_half(col.cube.w, r) / f32(r);
    return vec4<f32>(value, vec3<f32>(gx, gy, gz) / voxel);
}

// Unit v, or up where v has no length.
fn direction_or_up(v: vec3<f32>) -> vec3<f32> {
    let l = length(v);
    return select(vec3<f32>(0.0, 1.0, 0.0), v / l, l > 0.0);
}

// Issue 31: a vertex inside the collider's distance volume moved out along
// the distance's gradient, Newton steps onto the surface and VOLUME_SKIN
// past it. Returns the position and whether it was inside.
// Rust: sim::cpu::push_out (DistanceVolume::push_out).
fn push_out_of_volume(p: vec3<f32>, col: Collider) -> vec4<f32> {
    var o = (col.object_from_world * vec4<f32>(p, 1.0)).xyz;
    var s = volume_sample(o, col);
    if s.x >= 0.0 {
        return vec4<f32>(p, 0.0);
    }
    // The volume measures object units; the uniform scale makes them metres.
    let skin = VOLUME_SKIN / length(col.world_from_object[0].xyz);
    for (var k = 0u; k < VOLUME_STEPS; k++) {
        o -= direction_or_up(s.yzw) * (s.x - skin);
        let next = volume_sample(o, col);
        if next.x >= 0.5 * skin {
            break;
        }
        s = next;
    }
    return vec4<f32>((col.world_from_object * vec4<f32>(o, 1.0)).xyz, 1.0);
}

// A pushed vertex the ground held inside the collider (the push went under
// the ground): moved along the ground, perpendicular to up, out of the
// volume by Newton steps on the distance's along-ground gradient. Left
// where it is when there is no way out along the ground (a collider
// resting on the grass pins it). Rust: sim::cpu::slide_out_of_volume.
fn slide_out_of_volume(p: vec3<f32>, col: Collider, up: vec3<f32>) -> vec3<f32> {
    var o = (col.object_from_world * vec4<f32>(p, 1.0)).xyz;
    let axis = direction_or_up((col.object_from_world * vec4<f32>(up, 0.0)).xyz);
    let skin = VOLUME_SKIN / length(col.world_from_object[0].xyz);
    var s = volume_sample(o, col);
    for (var k = 0u; k < VOLUME_STEPS && s.x < 0.5 * skin; k++) {
        let g = s.yzw - axis * dot(s.yzw, axis);
        let g2 = dot(g, g);
        if g2 < 0.01 {
            return p;
        }
        o -= g * ((s.x - skin) / g2);
        s = volume_sample(o, col);
    }
    if s.x < 0.0 {
        return p;
    }
    return (col.world_from_object * vec4<f32>(o, 1.0)).xyz;
}

// Eq. (1)-(5) for one vertex and one collider: returns the pushed-out
// position and whether the vertex was inside.
fn push_out(p: vec3<f32>, j: u32) -> vec4<f32> {
    let col = colliders[j];
    if params.collider_model == 1u {
        return push_out_of_sphere(p, col.sphere);
    }
    if params.collider_model == 2u {
        return push_out_of_volume(p, col);
    }
    let o = (col.object_from_world * vec4<f32>(p, 1.0)).xyz;
    let res = params.cube_resolution;
    var best = -1e30;
    var normal = vec3<f32>(0.0, 1.0, 0.0);
    for (var i = 0u; i < 6u; i++) {
        let f = eq1_to_face(i, o, col.cube);
        if abs(f.x) >= 1.0 || abs(f.y) >= 1.0 {
            return vec4<f32>(p, 0.0);
        }
        let texel = min(vec2<u32>(vec2<f32>(f.x * 0.5 + 0.5, 0.5 - f.y * 0.5) * f32(res)), vec2<u32>(res - 1u));
        let t = bitcast<vec4<f32>>(textureLoad(cube_maps, texel, col.map * 6u + i, 0));
        let d = eq2_face_depth(t.x, f.z);
        if d >= 0.0 {
            return vec4<f32>(p, 0.0);
        }
        // Eq. (3): inside, the distance is the largest (least negative) d_i.
        if d > best {
            best = d;
            normal = t.yzw;
        }
    }
    // Eq. (4)-(5): move out along the face's stored normal by |d(v)|. The
    // map measures d in object space; the collider's uniform scale makes it
    // world metres (Rust: sim::cpu::push_out).
    let scale = length(col.world_from_object[0].xyz);
    let n = normalize((col.world_from_object * vec4<f32>(normalize(normal), 0.0)).xyz);
    return vec4<f32>(eq4_5_push_out(p, best, scale, n), 1.0);
}

// Eq. (2): d_i, the depth of object-space face coordinate z behind the
// face's stored distance; the point is inside along the face's axis when < 0.
fn eq2_face_depth(stored: f32, z: f32) -> f32 {
    return stored - z;
}

// Eq. (4)-(5): p moved out along the world normal n by |d(v)|, d measured
// in object space and scaled to world metres.
fn eq4_5_push_out(p: vec3<f32>, d: f32, scale: f32, n: vec3<f32>) -> vec3<f32> {
    return p - d * scale * n;
}

// Pushes every free vertex out of every touching collider; a collider
// reaching below the ground cannot push blades under it, so vertices stay
// GROUND_CLEARANCE above the ground (lift_above_ground).
fn push_out_all(mesh: ptr<function, array<vec3<f32>, MAX_VERTS>>, touching: Touching, root: vec3<f32>, up: vec3<f32>) -> bool {
    var hit = false;
    let n = params.rows * params.cols;
    // Ground vertices (row 0) are fixed.
    for (var k = params.cols; k < n; k++) {
        for (var t = 0u; t < touching.count; t++) {
            let r = push_out((*mesh)[k], touching.ids[t]);
            // Only a pushed vertex is clamped (as the CPU port does): one the
            // springs left lower, outside every collider, stays where it is.
            if r.w > 0.0 {
                let lifted = lift_above_ground(r.xyz, root, up);
                var p = lifted.xyz;
                if lifted.w > 0.0 && params.collider_model == 2u {
                    p = slide_out_of_volume(p, colliders[touching.ids[t]], up);
                }
                (*mesh)[k] = p;
                hit = true;
            }
        }
    }
    return hit;
}

// Lifts every free vertex to GROUND_CLEARANCE above the ground: the springs
// may have pulled one no collider touched under it (a blade pressed flat
// drags its middle down). CPU: sim::cpu::keep_above_ground.
fn keep_above_ground(mesh: ptr<function, array<vec3<f32>, MAX_VERTS>>, root: vec3<f32>, up: vec3<f32>) {
    for (var k = params.cols; k < params.rows * params.cols; k++) {
        (*mesh)[k] = lift_above_ground((*mesh)[k], root, up).xyz;
    }
}

// Eq. (6)-(7): one spring between vertices a and b of rest length l0.
fn eq6_7_spring(mesh: ptr<function, array<vec3<f32>, MAX_VERTS>>, a: u32, b: u32, l0: f32) {
    let fixed_a = a < params.cols;
    let fixed_b = b < params.cols;
    if fixed_a && fixed_b {
        return;
    }
    let l = (*mesh)[a] - (*mesh)[b];
    let len = length(l);
    if len < 1e-8 {
        return;
    }
    let f = params.stiffness * (len - l0) * l / len;
    var r1 = 0.5;
    if fixed_a {
        r1 = 0.0;
    } else if fixed_b {
        r1 = 1.0;
    }
    (*mesh)[a] -= r1 * f;
    (*mesh)[b] += (1.0 - r1) * f;
}

// §5.4: structural and shear springs, `spring_iterations` Gauss-Seidel sweeps.
fn preserve_shape(mesh: ptr<function, array<vec3<f32>, MAX_VERTS>>, rest: array<vec3<f32>, 4>) {
    let rows = params.rows;
    let cols = params.cols;
    let across = (rest[1] - rest[0]) / f32(cols - 1u);
    let up = (rest[2] - rest[0]) / f32(rows - 1u);
    let lh = length(across);
    let lv = length(up);
    let ld = length(across + up);
    let la = length(up - across);
    for (var it = 0u; it < params.spring_iterations; it++) {
        for (var r = 0u; r < rows; r++) {
            for (var c = 0u; c < cols; c++) {
                let k = r * cols + c;
                if c + 1u < cols {
                    eq6_7_spring(mesh, k, k + 1u, lh);
                }
                if r + 1u < rows {
                    eq6_7_spring(mesh, k, k + cols, lv);
                    if c + 1u < cols {
                        eq6_7_spring(mesh, k, k + cols + 1u, ld);
                        eq6_7_spring(mesh, k + 1u, k + cols, la);
                    }
                }
            }
        }
    }
}

@compute @workgroup_size(64)
fn main(
    @builtin(workgroup_id) wg: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
) {
    let ci = chunk_clump(wg, groups, lid);
    if ci == NO_SLOT {
        return;
    }
    var c = clumps[ci];
    let duration = select(0.0, params.recover_duration, params.lasting_trails == 1u);
    let q = clump_posed_corners(c, params.wind, trails[ci], params.clock, duration);

    // §5.2: bounding sphere of the animated billboard vs the colliders' spheres.
    let centre = (q[0] + q[1] + q[2] + q[3]) * 0.25;
    var radius = 0.0;
    for (var k = 0u; k < 4u; k++) {
        radius = max(radius, distance(q[k], centre));
    }
    var touching: Touching;
    touching.count = 0u;
    let list = chunk_colliders(wg, groups);
    for (var k = 0u; k < list.y && touching.count < MAX_TOUCHING; k++) {
        let j = chunks[list.x + k];
        let s = colliders[j].sphere;
        if distance(centre, s.xyz) < radius + s.w {
            touching.ids[touching.count] = j;
            touching.count += 1u;
        }
    }
    if touching.count == 0u {
        return;
    }

    let rows = params.rows;
    let cols = params.cols;
    let n = rows * cols;
    var mesh: array<vec3<f32>, MAX_VERTS>;
    for (var r = 0u; r < rows; r++) {
        for (var k = 0u; k < cols; k++) {
            if c.slot == NO_SLOT {
                mesh[r * cols + k] = refined_wind_vertex(q, r, k, rows, cols);
            } else {
                mesh[r * cols + k] = slot_vertices[refined_index(c.slot, r, k, rows, cols)].xyz;
            }
        }
    }
    if !push_out_all(&mesh, touching, c.position, clump_up(c)) {
        return;
    }
    preserve_shape(&mesh, clump_rest_corners(c));
    // Springs may pull a vertex back in: project once more.
    push_out_all(&mesh, touching, c.position, clump_up(c));
    keep_above_ground(&mesh, c.position, clump_up(c));
    // Lifted above the ground, a vertex may be inside a collider again.
    if params.collider_model == 2u {
        push_out_all(&mesh, touching, c.position, clump_up(c));
    }

    if c.slot == NO_SLOT {
        let top = atomicSub(&counters.free_count, 1) - 1;
        if top < 0 {
            atomicAdd(&counters.free_count, 1);
            atomicAdd(&counters.overflow, 1u);
            if params.lasting_trails == 1u {
                // No slot: drawn as the pushed pose's bent card, never
                // standing up through the collider.
                trails[ci] = vec2<u32>(mesh_trail_dir(&mesh, c, params.rows, params.cols), trail_since(params.clock));
            }
            return;
        }
        c.slot = free_slots[u32(top)];
        atomicMax(&counters.high_water, c.slot + 1u);
    }
    atomicAdd(&counters.contacts, 1u);
    slot_info[c.slot] = SlotInfo(ci, params.frame, 1.0, 0u);
    for (var k = 0u; k < n; k++) {
        let v = vec4<f32>(mesh[k], 1.0);
        slot_vertices[c.slot * 2u * n + k] = v;
        slot_vertices[(c.slot * 2u + 1u) * n + k] = v;
    }
    set_recover_time(&c, 1.0);
    clumps[ci] = c;
    // The refined mesh takes over from any trail.
    trails[ci] = vec2<u32>(0u);
}
