// The billboard quad of a clump and its wind pose (§4, §5).
// Corner order: 0 bottom-left, 1 bottom-right, 2 top-left, 3 top-right.
// Rust mirror: sward::field::Clump::rest_corners / wind_corners.

fn clump_right(c: Clump) -> vec3<f32> {
    return vec3<f32>(cos(c.yaw), 0.0, sin(c.yaw));
}

fn clump_rest_corners(c: Clump) -> array<vec3<f32>, 4> {
    let size = unpack2x16float(c.size);
    let lean = unpack2x16float(c.lean);
    let half_w = clump_right(c) * (0.5 * size.x);
    // The quad reaches ROOT_SINK of its height below the root.
    let sink = vec3<f32>(0.0, ROOT_SINK * size.y, 0.0);
    let up = vec3<f32>(lean.x * size.y, size.y, lean.y * size.y) + sink;
    let b0 = c.position - half_w - sink;
    let b1 = c.position + half_w - sink;
    return array<vec3<f32>, 4>(b0, b1, b0 + up, b1 + up);
}

// The wind moves the two upper vertices (§5); the blade keeps its length.
fn clump_wind_corners(c: Clump, wind: Wind) -> array<vec3<f32>, 4> {
    var q = clump_rest_corners(c);
    let size = unpack2x16float(c.size);
    let sway = wind_sway(c.position.xz, clump_phase(c), wind) * size.y;
    let rest = q[2] - q[0];
    let bent = normalize(rest + vec3<f32>(sway.x, 0.0, sway.y)) * length(rest);
    q[2] = q[0] + bent;
    q[3] = q[1] + bent;
    return q;
}
