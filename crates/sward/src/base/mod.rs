//! The base layer: geometry, cameras and frusta, the seeded hash, collider
//! meshes and transforms, wind parameters. Every other module uses it; it
//! uses nothing of sward but the error type.

pub mod camera;
pub mod collider;
pub(crate) mod geom;
pub mod rng;
pub mod wind;
