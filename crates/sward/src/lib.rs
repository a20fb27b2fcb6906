//! sward: a responsive grass layer for wgpu.
//!
//! An implementation of Orthmann, Rezk-Salama and Kolb, *GPU-based Responsive
//! Grass* (2009). The modules follow the paper:
//!
//! | paper | module |
//! |---|---|
//! | §3 system overview, tiles | [`field::tiles`] |
//! | §4 procedural generation from extent / direction / messiness maps | [`scene::maps`], [`field::generate`] |
//! | §4 octree over the tiles, leaf = index range | [`field::octree`] |
//! | §5 wind animation (weighted sum of trigonometric terms) | [`base::wind`] |
//! | §5.1 coarse phase on the CPU | [`sim::coarse`] |
//! | §5.2 distance cube maps: eq. (1) [`sim::cubemap::eq1_to_face`], eq. (2) [`sim::cubemap::eq2_face_depth`], eq. (3) [`sim::cubemap::cpu::CubeMap::inside`] (a model for comparison) | [`sim::cubemap`], `shaders/cubemap.wgsl` |
//! | signed distance volumes, the default collider model (issue 31, beyond the paper): bake [`sim::volume::cpu::bake`], push-out [`sim::volume::cpu::DistanceVolume::push_out`], [`sim::cpu::slide_out_of_volume`] | [`sim::volume`], `shaders/distance_volume_bake.wgsl`, `shaders/collide.wgsl` |
//! | §5.2-5.4 collision pass: push-out eq. (4)-(5) [`sim::cpu::eq4_5_push_out`], springs eq. (6)-(7) (`eq6_7_spring`, [`sim::cpu::preserve_shape`]) | `shaders/collide.wgsl`, [`sim::cpu::collide_clump`] |
//! | §5.5 recovery, eq. (8) [`sim::cpu::eq8_recover`] | `shaders/recover.wgsl`, [`sim::cpu::recover_clump`] |
//! | §5.2 slot pool of refined meshes | [`sim::pool`] |
//! | §6 rendering, §6.2 alpha-to-coverage | [`render`] |
//! | §6 view + occlusion culling (GPU-driven), distance LOD | [`visibility`] |
//!
//! A host renderer uses the paper's whole system through [`GrassLayer`]
//! ([`layer`]): on its own device, recorded into its encoder, drawn in its
//! render pass, never waiting for the GPU. [`demo::Renderer`] is sward's
//! own host (sky, terrain, meshes) that the CLI runs.
//!
//! The modules are layers, each using only those before it: [`base`]
//! (geometry, cameras, the seeded hash, collider meshes, wind parameters),
//! [`gpu`], [`shaders`], [`scene`], [`field`], [`sim`], [`lighting`],
//! [`render`], [`visibility`], [`layer`], [`demo`]. A test
//! (`tests/it/architecture.rs`) fails when a cycle comes back.
//!
//! Every compute kernel has a CPU port next to it (`cpu` functions in the same
//! module) that is the reference for the GPU-versus-CPU tests.

#![warn(missing_docs)]

pub mod base;
pub mod demo;
pub mod error;
pub mod field;
pub mod gpu;
pub mod layer;
pub mod lighting;
pub mod render;
pub mod scene;
pub mod shaders;
pub mod sim;
pub mod visibility;

pub use base::camera::Camera;
pub use base::wind::Wind;
pub use demo::{FrameCpuTimes, FrameOptions, Renderer, RendererConfig};
pub use error::{Error, Result};
pub use field::{stream::StreamConfig, Clump, Field, FieldConfig};
pub use gpu::GpuContext;
pub use layer::{
    open_scene, DepthConvention, FrameInput, FrameStats, GrassLayer, GrassQuery, LayerConfig, Targets, ViewId,
};
pub use scene::{LayoutMaps, Scene, Terrain};
pub use sim::{SimConfig, SimStats, Simulation};
