//! The seeded hash every random choice is made from, on the CPU and the GPU alike.

/// PCG hash (Jarzynski & Olano 2020). Mirrors `pcg` in `shaders/layout.wgsl`.
pub fn pcg(v: u32) -> u32 {
    let state = v.wrapping_mul(747796405).wrapping_add(2891336453);
    let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277803737);
    (word >> 22) ^ word
}

/// Uniform float in [0, 1) from a hash. Mirrors `rand01`.
pub fn rand01(h: u32) -> f32 {
    (h >> 8) as f32 * (1.0 / 16_777_216.0)
}
