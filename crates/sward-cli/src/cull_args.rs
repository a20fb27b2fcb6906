//! Command-line options of the visibility stages, shared by the
//! commands that render.

use anyhow::{bail, Result};
use sward::visibility::{CullConfig, Lod};

/// Which culling draws the grass.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Culling {
    /// Per-tile occlusion and per-clump culling into indirect draws.
    Gpu,
    /// Per-tile frustum culling on the CPU, every clump of a visible tile drawn.
    Paper,
}

/// Culling and distance-LOD options.
#[derive(clap::Args, Clone, Debug)]
pub struct CullArgs {
    /// Visibility.
    #[arg(long, value_enum, default_value_t = Culling::Gpu)]
    pub culling: Culling,
    /// Turn off the occlusion culling of tiles behind terrain, rocks and colliders.
    #[arg(long)]
    pub no_occlusion: bool,
    /// Turn off the per-clump frustum test.
    #[arg(long)]
    pub no_clump_frustum: bool,
    /// Quads seen closer than this to edge-on (|cos| of the view angle) are not drawn; 0 = off.
    #[arg(long, default_value_t = CullConfig::default().edge_on)]
    pub edge_on: f32,
    /// Distance LOD START,END,DENSITY[,MAX]: density falls from 1 at START m to DENSITY at END m,
    /// nothing beyond MAX m (default 30,90,0.3,400).
    #[arg(long, value_delimiter = ',')]
    pub lod: Option<Vec<f32>>,
    /// Turn the distance LOD off (every clump at full size).
    #[arg(long)]
    pub no_lod: bool,
    /// Hand the tiles to the cull kernel nearest first (sorted on the CPU each frame).
    #[arg(long)]
    pub front_to_back: bool,
}

impl CullArgs {
    /// The renderer's culling configuration.
    pub fn config(&self) -> Result<CullConfig> {
        let lod = match (&self.lod, self.no_lod) {
            (Some(_), true) => bail!("--lod and --no-lod contradict each other"),
            (_, true) => None,
            (None, false) => Some(Lod::default()),
            (Some(v), false) if !(3..=4).contains(&v.len()) => {
                bail!("--lod takes START,END,DENSITY[,MAX] (3 or 4 numbers), got {}", v.len())
            }
            (Some(v), false) => Some(Lod {
                start: v[0],
                end: v[1],
                min_density: v[2],
                max_distance: v.get(3).copied().unwrap_or(Lod::default().max_distance),
            }),
        };
        let c = if self.culling == Culling::Paper {
            CullConfig {
                lod,
                ..CullConfig::paper()
            }
        } else {
            CullConfig {
                gpu: true,
                occlusion: !self.no_occlusion,
                clump_frustum: !self.no_clump_frustum,
                edge_on: self.edge_on,
                lod,
                front_to_back: self.front_to_back,
            }
        };
        c.validate()?;
        Ok(c)
    }
}
