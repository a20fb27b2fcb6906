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
