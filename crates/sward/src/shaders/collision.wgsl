// Shared by the collision system (§5): collider records, simulation
// parameters, the slot pool, the refined mesh and the distance cube map
// lookup of eq. (1)-(3). Rust mirrors: sward::sim::gpu_types.

// One collider. Rust: sward::sim::gpu_types::ColliderGpu.
struct Collider {
    world_from_object: mat4x4<f32>,
    object_from_world: mat4x4<f32>,
    // World bounding sphere: centre xyz, radius w.
    sphere: vec4<f32>,
    // Object-space bounding cube of the distance cube map: centre xyz, half edge w.
    cube: vec4<f32>,
    // Slot of its shape: the cube map is layers 6 * map .. 6 * map + 6, the
    // distance volume (unless fine) the volume texture's slot map.
    map: u32,
    // 1 + its distance volume's slot in the fine volume texture; 0: none.
    fine_volume: u32,
    // Voxels per side of its distance volume.
    volume_resolution: u32,
    _pad0: u32,
}

// Rust: sward::sim::gpu_types::SimParams.
struct SimParams {
    wind: Wind,
    // Refined mesh: rows along the height, columns along the width.
    rows: u32,
    cols: u32,
    spring_iterations: u32,
    frame: u32,
    stiffness: f32,
    // Time step of this frame, seconds.
    dt: f32,
    recover_duration: f32,
    // 0 = frame-rate independent, 1 = eq. (8) as published.
    recover_mode: u32,
    collider_count: u32,
    cube_resolution: u32,
    capacity: u32,
    chunk_count: u32,
    // 0: distance cube maps (the paper), 1: bounding spheres (a baseline),
    // 2: distance volumes (issue 31).
    collider_model: u32,
    // Simulation clock (s): lasting trails' time (pose.wgsl).
    clock: f32,
    // 1: a clump leaving contact, or getting no slot, keeps a lasting trail.
    lasting_trails: u32,
    // Voxels per side of the distance volumes.
    volume_resolution: u32,
    // The heightfield the collision keeps vertices above (collide.wgsl's
    // ground_heights): lower corner and size (m), samples per side; ground
    // 0: none, the plane through each clump's root instead.
    ground_min: vec2<f32>,
    ground_size: vec2<f32>,
    ground_res: vec2<u32>,
    ground: u32,
    _pad_ground: u32,
}

// Rust: sward::sim::gpu_types::SlotInfo.
struct SlotInfo {
    clump: u32,
    // Frame of the last contact.
    last_hit: u32,
    // Recover time left in [0, 1] (§5.5); the clump's info bits hold a unorm16 copy.
    recover: f32,
    _pad: u32,
}

// Rust: sward::sim::gpu_types::PoolCounters (read as plain u32).
struct PoolCounters {
    free_count: atomic<i32>,
    overflow: atomic<u32>,
    high_water: atomic<u32>,
    contacts: atomic<u32>,
}

const RECOVER_FULL: u32 = 65535u;
// Vertices a refined mesh may have (SimConfig: rows * cols <= 64).
const MAX_VERTS: u32 = 64u;

// Projection frames of the six cube faces (object space): axis points from
// the face plane into the cube, u and v span the face. Rust: sim::cubemap::FACES.
fn face_axis(i: u32) -> vec3<f32> {
    switch i {
        case 0u: { return vec3<f32>(1.0, 0.0, 0.0); }
        case 1u: { return vec3<f32>(-1.0, 0.0, 0.0); }
        case 2u: { return vec3<f32>(0.0, 1.0, 0.0); }
        case 3u: { return vec3<f32>(0.0, -1.0, 0.0); }
        case 4u: { return vec3<f32>(0.0, 0.0, 1.0); }
        default: { return vec3<f32>(0.0, 0.0, -1.0); }
    }
}

fn face_u(i: u32) -> vec3<f32> {
    switch i {
        case 0u: { return vec3<f32>(0.0, 0.0, 1.0); }
        case 1u: { return vec3<f32>(0.0, 0.0, -1.0); }
        case 4u: { return vec3<f32>(-1.0, 0.0, 0.0); }
        default: { return vec3<f32>(1.0, 0.0, 0.0); }
    }
}

fn face_v(i: u32) -> vec3<f32> {
    switch i {
        case 2u: { return vec3<f32>(0.0, 0.0, 1.0); }
        case 3u: { return vec3<f32>(0.0, 0.0, -1.0); }
        default: { return vec3<f32>(0.0, 1.0, 0.0); }
    }
}

// Eq. (1): object-space point -> (x, y, z) of face i's projection space;
// x, y in [-1, 1] across the face, z = distance from the face plane.
fn eq1_to_face(i: u32, p: vec3<f32>, cube: vec4<f32>) -> vec3<f32> {
    let l = p - cube.xyz;
    return vec3<f32>(dot(l, face_u(i)) / cube.w, dot(l, face_v(i)) / cube.w, dot(l, face_axis(i)) + cube.w);
}

// A slot holds 2 * rows * cols vertices: the current ones, then those at
// the last contact. Rust: sim::pool.
fn refined_index(slot: u32, r: u32, c: u32, rows: u32, cols: u32) -> u32 {
    return (slot * 2u * rows + r) * cols + c;
}

fn contact_index(slot: u32, r: u32, c: u32, rows: u32, cols: u32) -> u32 {
    return refined_index(slot, r, c, rows, cols) + rows * cols;
}

// The wind pose of refined vertex (r, c): bilinear in the posed quad.
fn refined_wind_vertex(q: array<vec3<f32>, 4>, r: u32, c: u32, rows: u32, cols: u32) -> vec3<f32> {
    let u = f32(c) / f32(cols - 1u);
    let v = f32(r) / f32(rows - 1u);
    return mix(mix(q[0], q[1], u), mix(q[2], q[3], u), v);
}

fn set_recover_time(c: ptr<function, Clump>, t: f32) {
    let q = u32(round(clamp(t, 0.0, 1.0) * 65535.0));
    (*c).info = ((*c).info & 0xffffu) | (q << 16u);
}

fn recover_time(c: Clump) -> f32 {
    return f32(c.info >> 16u) / 65535.0;
}
