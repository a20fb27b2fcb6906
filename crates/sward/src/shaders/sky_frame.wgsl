// The frame of a sky that surrounds a ground mesh (a planet): up at a
// point points away from the sky's centre, and the environment is turned so
// its zenith lies overhead. Shared by the bake and the lit passes, so the
// baked irradiance and `--ambient paper`'s environment turn alike.
// CPU: sward::lighting::cpu::{sky_up, to_sky_frame, from_sky_frame}.

// Up at p for a sky centred at centre.xyz (centre.w 1; 0 is world up).
fn sky_up(p: vec3<f32>, centre: vec4<f32>) -> vec3<f32> {
    let r = p - centre.xyz;
    if centre.w == 0.0 || dot(r, r) < 1e-12 {
        return vec3<f32>(0.0, 1.0, 0.0);
    }
    return normalize(r);
}

// d turned by the rotation that takes up to world up along their great
// circle (a world direction into the sky's frame).
fn to_sky_frame(d: vec3<f32>, up: vec3<f32>) -> vec3<f32> {
    return turn_about_up(d, up, 1.0);
}

// The inverse of to_sky_frame: world up turned to up, and with it a
// direction of the sky's frame into the world.
fn from_sky_frame(d: vec3<f32>, up: vec3<f32>) -> vec3<f32> {
    return turn_about_up(d, up, -1.0);
}

// Rodrigues about k = up x Y by the angle between up and Y, times sign.
fn turn_about_up(d: vec3<f32>, up: vec3<f32>, sign: f32) -> vec3<f32> {
    let c = up.y;
    let s = sqrt(up.x * up.x + up.z * up.z);
    if s < 1e-6 {
        // Up is world up or straight down: no axis; half a turn about x.
        return select(vec3<f32>(d.x, -d.y, -d.z), d, c > 0.0);
    }
    let k = vec3<f32>(-up.z, 0.0, up.x) / s;
    return d * c + cross(k, d) * (s * sign) + k * dot(k, d) * (1.0 - c);
}
