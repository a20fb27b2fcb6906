//! Paper §6: rendering. The passes: the undeformed clumps as instanced
//! quads with alpha-to-coverage (§6.2), the refined meshes of deformed
//! clumps, and the demo scene's sky, terrain and meshes; frame targets,
//! grass textures and the lighting bindings. The grass layer
//! ([`crate::layer`]) and the demo host ([`crate::demo`]) put them together.

pub mod colliders;
pub mod common;
pub(crate) mod debug;
pub mod frame;
pub mod grass;
pub(crate) mod light_bindings;
pub mod outline;
pub(crate) mod refined;
pub mod refined_lod;
pub mod shadow;
pub(crate) mod sky;
pub mod targets;
pub(crate) mod terrain;
pub mod textures;

pub use frame::FrameUniform;
pub use textures::{GrassImages, GrassTextures};

/// What the lit passes show; the debug views make the baked volumes (§6.1) visible.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LightingView {
    /// Albedo times light, as normally.
    #[default]
    Shaded,
    /// The light alone (sky from the volumes or the ambient, sun, self-occlusion) on white surfaces.
    Light,
    /// The baked ambient occlusion alone (white without volumes).
    Occlusion,
}
