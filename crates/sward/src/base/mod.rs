//! The base layer: geometry, cameras and frusta, the seeded hash, collider
//! meshes and transforms, wind parameters. Every other module uses it; it
//! uses nothing of sward but the error type.

pub mod camera;
pub mod collider;
pub(crate) mod geom;
pub mod rng;
pub mod wind;

/// Hermite step from 0 at `e0` to 1 at `e1`, as WGSL's `smoothstep`.
pub fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}
