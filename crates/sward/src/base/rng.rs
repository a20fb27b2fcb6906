//! The seeded hash every random choice is made from, on the CPU and the GPU alike.

/// PCG hash (Jarzynski & Olano 2020). Mirrors `pcg` in `shaders/layout.wgsl`.
pub fn pcg(v: u32) -> u32 {
    let state = v.wrapping_mul(747796405).wrapping_add(2891336453);
    let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277803737);
    (word >> 22) ^ word
}

/// A fresh seed for a unit test (`SWARD_TEST_SEED` repeats one), printed
/// with `label` so a failure can be rerun.
#[cfg(test)]
pub(crate) fn test_seed(label: &str) -> u32 {
    let seed = std::env::var("SWARD_TEST_SEED").ok().and_then(|s| s.parse().ok());
    let seed: u32 = seed.unwrap_or_else(|| {
        let t = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH);
        t.unwrap().as_nanos() as u32
    });
    eprintln!("{label}: seed {seed} (rerun with SWARD_TEST_SEED={seed})");
    seed
}

/// Uniform float in [0, 1) from a hash. Mirrors `rand01`.
pub fn rand01(h: u32) -> f32 {
    (h >> 8) as f32 * (1.0 / 16_777_216.0)
}
