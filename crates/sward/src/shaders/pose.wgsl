// The billboard quad of a clump and its wind pose (§4, §5).
// Corner order: 0 bottom-left, 1 bottom-right, 2 top-left, 3 top-right.
// Rust mirror: sward::field::Clump::rest_corners / wind_corners.

// The clump stands along its up vector (the ground's normal at the root);
// its lean is per metre of height along the tangent frame (t, b) about it
// (surface_tangent), which on a heightfield is the world's (x, z).
fn clump_rest_corners(c: Clump) -> array<vec3<f32>, 4> {
    return clump_rest_corners_along(c, clump_up(c));
}

// The rest quad for the clump's decoded up vector n.
fn clump_rest_corners_along(c: Clump, n: vec3<f32>) -> array<vec3<f32>, 4> {
    let size = unpack2x16float(c.size);
    let lean = unpack2x16float(c.lean);
    let t = surface_tangent(n);
    let b = cross(t, n);
    let yaw = clump_yaw(c);
    let half_w = (t * cos(yaw) + b * sin(yaw)) * (0.5 * size.x);
    // The quad reaches ROOT_SINK of its height below the root.
    let sink = n * (ROOT_SINK * size.y);
    let up = (t * lean.x + n + b * lean.y) * size.y + sink;
    let b0 = c.position - half_w - sink;
    let b1 = c.position + half_w - sink;
    return array<vec3<f32>, 4>(b0, b1, b0 + up, b1 + up);
}

// The clump turned about its up vector by `angle` radians (crossed quads).
fn clump_turned(c: Clump, angle: f32) -> Clump {
    var out = c;
    let steps = u32(floor(angle / TAU * YAW_STEPS + 0.5));
    out.orientation = (c.orientation & 0xfffffu) | ((((c.orientation >> 20u) + steps) & 0xfffu) << 20u);
    return out;
}

// The wind moves the two upper vertices (§5); the blade keeps its length.
// The wind blows along the ground: its push is projected onto the tangent
// plane (no change on a heightfield).
fn clump_wind_corners(c: Clump, wind: Wind) -> array<vec3<f32>, 4> {
    let n = clump_up(c);
    var q = clump_rest_corners_along(c, n);
    let size = unpack2x16float(c.size);
    let sway = wind_sway(c.position.xz, clump_phase(c), wind) * size.y;
    var push = vec3<f32>(sway.x, 0.0, sway.y);
    push -= n * dot(push, n);
    let rest = q[2] - q[0];
    let bent = normalize(rest + push) * length(rest);
    q[2] = q[0] + bent;
    q[3] = q[1] + bent;
    return q;
}

// Lasting trails (issue 30; Rust mirror: sward::field::trail): a clump that
// left contact keeps its bent pose in 8 bytes, trail.x its bent card's up
// edge (direction octahedral about +y, 12 bits an axis, bits 0..23; its
// length as a share of the clump's height, unorm8, bits 24..31), trail.y
// the bits of the simulation clock when it was made (0: no trail).

fn oct_fold(p: vec2<f32>) -> vec2<f32> {
    return (1.0 - abs(p.yx)) * sign_not_zero(p);
}

fn pack_trail_dir(d: vec3<f32>, share: f32) -> u32 {
    var p = d.xz / (abs(d.x) + abs(d.y) + abs(d.z));
    if d.y < 0.0 {
        p = oct_fold(p);
    }
    let q = vec2<u32>(round(clamp(p * 0.5 + 0.5, vec2<f32>(0.0), vec2<f32>(1.0)) * 4095.0));
    return q.x | (q.y << 12u) | (u32(round(clamp(share, 0.0, 1.0) * 255.0)) << 24u);
}

// The length of the trail's up edge as a share of the clump's height.
fn trail_share(w: u32) -> f32 {
    return f32(w >> 24u) / 255.0;
}

fn trail_dir(w: u32) -> vec3<f32> {
    let p = vec2<f32>(f32(w & 0xfffu), f32((w >> 12u) & 0xfffu)) / 4095.0 * 2.0 - 1.0;
    var v = vec3<f32>(p.x, 1.0 - abs(p.x) - abs(p.y), p.y);
    if v.y < 0.0 {
        let q = oct_fold(v.xz);
        v.x = q.x;
        v.z = q.y;
    }
    return normalize(v);
}

// The bent card's up edge of a refined mesh, packed for its lasting trail:
// from its root row to its top row (means of the root row, the top row and
// the free rows), its length a share of the card's. A blade pressed nearly
// onto its root (under a quarter of its length left) lies flat toward the
// side its free vertices lean to, not upright. Rust: field::trail::mesh_dir.
fn refined_trail_dir(bottom: vec3<f32>, top: vec3<f32>, free: vec3<f32>, up: vec3<f32>, height: f32) -> u32 {
    let card = max(height * (1.0 + ROOT_SINK), 1e-6);
    let d = top - bottom;
    let share = length(d) / card;
    if share > 0.25 {
        return pack_trail_dir(d / length(d), share);
    }
    let rise = clamp(dot(d, up) / card, 0.0, 1.0);
    var side = free - bottom;
    side -= up * dot(side, up);
    if length(side) < 1e-4 * height {
        side = top - bottom;
        side -= up * dot(side, up);
    }
    if length(side) < 1e-4 * height {
        side = surface_tangent(up);
    }
    return pack_trail_dir(normalize(normalize(side) * sqrt(1.0 - rise * rise) + up * rise), share);
}


// trail.y of a trail made at `clock`: never 0 (no trail). Rust: Trail::new.
fn trail_since(clock: f32) -> u32 {
    return bitcast<u32>(max(clock, 1e-30));
}

// Eq. (8) in its time-based form: the share t^3 of the bent pose, t the
// recover time left (1 when the trail was made, 0 `duration` s later).
fn trail_weight(trail: vec2<u32>, clock: f32, duration: f32) -> f32 {
    if trail.y == 0u || duration <= 0.0 {
        return 0.0;
    }
    let t = clamp(1.0 - (clock - bitcast<f32>(trail.y)) / duration, 0.0, 1.0);
    return t * t * t;
}

// The up edge `rest` blended toward the trail's edge `bent` by `w`.
fn trail_up(rest: vec3<f32>, bent: vec3<f32>, w: f32) -> vec3<f32> {
    return mix(rest, bent, w);
}

// The card as drawn: the wind pose bent by its lasting trail.
fn clump_posed_corners(c: Clump, wind: Wind, trail: vec2<u32>, clock: f32, duration: f32) -> array<vec3<f32>, 4> {
    var q = clump_wind_corners(c, wind);
    let w = trail_weight(trail, clock, duration);
    if w > 0.0 {
        let bent = trail_dir(trail.x) * (trail_share(trail.x) * length(q[2] - q[0]));
        let up = trail_up(q[2] - q[0], bent, w);
        q[2] = q[0] + up;
        q[3] = q[1] + up;
    }
    return q;
}
