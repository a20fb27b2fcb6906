//! Distance LOD: the density of the meadow falls off smoothly with
//! distance, clumps fade out by a fixed dither threshold instead of popping,
//! and the survivors grow so the covered area holds. Mirrors `shaders/lod.wgsl`.

use crate::base::rng::{pcg, rand01};
use crate::base::smoothstep;
use crate::{Error, Result};

/// Width of the dithered fade in threshold units (`LOD_FADE_BAND`).
pub use crate::shaders::constants::LOD_FADE_BAND as FADE_BAND;

/// Where and how far the density falls off.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lod {
    /// Distance (m) where the density starts to fall.
    pub start: f32,
    /// Distance (m) where it reaches `min_density`.
    pub end: f32,
    /// Fraction of the clumps kept beyond `end`, in (0, 1].
    pub min_density: f32,
    /// Distance (m) beyond which nothing is drawn; the last fifth fades out.
    pub max_distance: f32,
}

impl Default for Lod {
    fn default() -> Self {
        Self {
            start: 30.0,
            end: 90.0,
            min_density: 0.3,
            max_distance: 400.0,
        }
    }
}

impl Lod {
    /// Checks 0 <= start < end, 0 < min_density <= 1, max_distance > 0.
    pub fn validate(&self) -> Result<()> {
        let ok = self.start.is_finite()
            && self.end.is_finite()
            && self.start >= 0.0
            && self.start < self.end
            && self.min_density > 0.0
            && self.min_density <= 1.0
            && self.max_distance.is_finite()
            && self.max_distance > 0.0;
        if ok {
            Ok(())
        } else {
            Err(Error::invalid(
                "lod",
                format!(
                    "start {} end {} density {} max distance {} (need 0 <= start < end, density in (0, 1], max distance > 0)",
                    self.start, self.end, self.min_density, self.max_distance
                ),
            ))
        }
    }

    /// The `lod` field of the frame uniform.
    pub fn uniform(&self) -> [f32; 4] {
        [self.start, self.end, self.min_density, self.max_distance]
    }
}

/// Dither threshold of clump `index` (`lod_threshold`).
pub fn threshold(index: u32) -> f32 {
    rand01(pcg(index ^ 0x5bd1_e995))
}

/// Kept fraction of the clumps at distance `d` (`lod_density`).
pub fn density(lod: [f32; 4], d: f32) -> f32 {
    1.0 + (lod[2] - 1.0) * smoothstep(lod[0], lod[1], d)
}

/// Expected squared presence over the thresholds when the kept fraction is
/// `f` (`lod_coverage`): presence ramps from 1 to 0 over the band below
/// k = f (1 + band), so this is the integral of its square over [0, 1).
pub fn coverage(f: f32) -> f32 {
    let b = FADE_BAND;
    let k = f * (1.0 + b);
    let lower = (k - b).clamp(0.0, 1.0);
    let upper = k.min(1.0);
    let (a, c) = (k - lower, k - upper);
    lower + (a * a * a - c * c * c) / (3.0 * b * b)
}

/// Size factor of clump `index` at distance `d`, 0 = not drawn (`lod_scale`).
pub fn scale(lod: [f32; 4], index: u32, d: f32) -> f32 {
    let f = density(lod, d);
    let keep = f * (1.0 - smoothstep(lod[3] * 0.8, lod[3], d));
    let presence = ((keep * (1.0 + FADE_BAND) - threshold(index)) / FADE_BAND).clamp(0.0, 1.0);
    presence / coverage(f).sqrt()
}
