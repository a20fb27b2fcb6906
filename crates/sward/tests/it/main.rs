//! sward's integration tests, one binary (one link of wgpu) for all of them.
//! GPU tests need an adapter; with `SWARD_REQUIRE_GPU=1` (CI) a missing
//! adapter fails them instead of skipping.

mod architecture;
mod bad_input;
mod collision;
mod common;
mod contact;
mod coverage;
mod edits;
mod embed;
mod fuzz_replay;
mod generate;
mod ground_mesh;
mod image;
mod lighting;
mod maps;
mod octree;
mod outline;
mod refined_lod;
mod scene_files;
mod shaders;
mod shadow;
mod soak;
mod stream;
mod trails;
mod views;
mod visibility;
mod wind;
