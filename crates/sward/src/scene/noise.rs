//! Smooth value noise for the procedural terrain and layout maps (CPU only).

use glam::Vec2;

fn hash2(x: i32, y: i32, seed: u32) -> f32 {
    let h = crate::base::rng::pcg((x as u32).wrapping_mul(73856093) ^ (y as u32).wrapping_mul(19349663) ^ seed);
    (h >> 8) as f32 / 16_777_216.0
}

/// Value noise in [0, 1] with smoothstep interpolation, period 1 in `p`.
pub fn value(p: Vec2, seed: u32) -> f32 {
    let i = p.floor();
    let f = p - i;
    let s = f * f * (Vec2::splat(3.0) - 2.0 * f);
    let (x, y) = (i.x as i32, i.y as i32);
    let a = hash2(x, y, seed);
    let b = hash2(x + 1, y, seed);
    let c = hash2(x, y + 1, seed);
    let d = hash2(x + 1, y + 1, seed);
    let ab = a + (b - a) * s.x;
    let cd = c + (d - c) * s.x;
    ab + (cd - ab) * s.y
}

/// Fractal sum of `octaves` value-noise layers, normalised to [0, 1].
pub fn fbm(p: Vec2, octaves: u32, seed: u32) -> f32 {
    let (mut sum, mut amp, mut norm, mut q) = (0.0, 1.0, 0.0, p);
    for o in 0..octaves {
        sum += amp * value(q, seed.wrapping_add(o * 1013));
        norm += amp;
        amp *= 0.5;
        q *= 2.03;
    }
    sum / norm
}
