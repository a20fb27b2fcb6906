// Paper §5: procedural wind, a weighted sum of trigonometric terms of several
// frequencies. Stateless: a function of the ground position and the time only,
// so the recover pass can recompute the wind pose at any moment.
// Rust mirror: sward::base::wind::Wind::sway.

// sin with the argument reduced to [-pi, pi], where WGSL's precision is defined.
fn wind_sin(x: f32) -> f32 {
    return sin(x - TAU * floor(x / TAU + 0.5));
}

// Horizontal offset of a clump's top per metre of height.
fn wind_sway(root: vec2<f32>, phase: f32, wind: Wind) -> vec2<f32> {
    let d = wind.direction;
    let side = vec2<f32>(-d.y, d.x);
    let along = dot(root, d);
    let across = dot(root, side);
    let t = wind.time;
    // Long gust waves travel along the wind; short flutter terms are local.
    let gust = 0.50 * wind_sin(1.1 * t - 0.21 * along + 0.3 * phase)
             + 0.28 * wind_sin(2.3 * t - 0.55 * along + 0.13 * across + phase)
             + 0.14 * wind_sin(5.9 * t - 1.30 * along + 2.0 * phase)
             + 0.08 * wind_sin(11.7 * t + 0.9 * across + 3.0 * phase);
    let bend = wind.strength * (0.45 + 0.55 * gust);
    let flutter = wind.strength * 0.22 * wind_sin(3.1 * t + 0.7 * across + 2.0 * phase);
    return d * bend + side * flutter;
}
