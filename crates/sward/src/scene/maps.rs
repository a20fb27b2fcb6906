//! Paper §4: the three layout maps that drive generation.
//!
//! * **extent** (grayscale): where grass grows and how densely; 0 = bare.
//! * **direction** (RGB): growth direction, each channel mapped from [0, 255]
//!   to [-1, 1] as (x, y, z) with y up; (128, 255, 128) is straight up.
//! * **messiness** (grayscale): how much randomness the clumps get.
//!
//! The maps cover the whole terrain. They are stored at one common
//! resolution (maps of other sizes are resampled, nearest texel) and packed
//! for the GPU as two `u32` per texel.

use crate::base::smoothstep;
use crate::scene::edits::EditMaps;
use crate::scene::{image_io, noise};
use crate::{Error, Result};
use glam::{Vec2, Vec3};
use std::path::Path;

/// The extent, direction and messiness maps at a common resolution.
/// Row 0 lies at the terrain's smallest z.
#[derive(Clone, Debug)]
pub struct LayoutMaps {
    /// Texels along x and z.
    pub resolution: (u32, u32),
    /// Extent, 0..=255.
    pub extent: Vec<u8>,
    /// Messiness, 0..=255.
    pub messiness: Vec<u8>,
    /// Direction, RGB.
    pub direction: Vec<[u8; 3]>,
    /// Paint, erase and mow edits over the maps (issue 18; empty: none).
    pub edits: EditMaps,
}

/// Encodes a growth direction (y up) as an RGB texel.
pub fn encode_direction(d: Vec3) -> [u8; 3] {
    let d = d.normalize_or(Vec3::Y);
    let e = |v: f32| ((v * 0.5 + 0.5) * 255.0).round().clamp(0.0, 255.0) as u8;
    [e(d.x), e(d.y), e(d.z)]
}

/// Decodes an RGB texel to the direction the generator uses (not normalised).
pub fn decode_direction(rgb: [u8; 3]) -> Vec3 {
    Vec3::new(rgb[0] as f32, rgb[1] as f32, rgb[2] as f32) / 255.0 * 2.0 - 1.0
}

fn to_u8(v: f32) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0).round() as u8
}

impl LayoutMaps {
    fn texels(&self) -> usize {
        (self.resolution.0 * self.resolution.1) as usize
    }

    /// Maps with the same value everywhere.
    pub fn uniform(resolution: (u32, u32), extent: f32, direction: Vec3, messiness: f32) -> Self {
        let n = (resolution.0 * resolution.1) as usize;
        Self {
            resolution,
            extent: vec![to_u8(extent); n],
            messiness: vec![to_u8(messiness); n],
            direction: vec![encode_direction(direction); n],
            edits: EditMaps::new(resolution),
        }
    }

    /// Fills each map from a function of the normalised position (u, v) in [0, 1]².
    pub fn from_fn(resolution: (u32, u32), f: impl Fn(Vec2) -> (f32, Vec3, f32)) -> Self {
        let mut maps = Self::uniform(resolution, 0.0, Vec3::Y, 0.0);
        for j in 0..resolution.1 {
            for i in 0..resolution.0 {
                let uv = (Vec2::new(i as f32, j as f32) + 0.5) / Vec2::new(resolution.0 as f32, resolution.1 as f32);
                let (e, d, m) = f(uv);
                let k = (j * resolution.0 + i) as usize;
                maps.extent[k] = to_u8(e);
                maps.direction[k] = encode_direction(d);
                maps.messiness[k] = to_u8(m);
            }
        }
        maps
    }

    /// The default meadow: dense grass crossed by a winding path, with two
    /// clearings, patches of slightly thinner and shorter grass (extent
    /// 0.86 to 1: a thinner patch shows its ground between the clumps), a
    /// lean that turns slowly across the field and messiness that varies
    /// from tidy to wild.
    pub fn procedural_default(resolution: u32, seed: u32) -> Self {
        Self::from_fn((resolution, resolution), |uv| {
            let path_v = 0.5 + 0.17 * (uv.x * 7.5 + 0.6).sin() + 0.05 * (uv.x * 17.0).sin();
            let path = smoothstep(0.018, 0.04, (uv.y - path_v).abs());
            let clearing = |c: Vec2, r: f32| smoothstep(r, r + 0.04, uv.distance(c));
            let patches = 0.86 + 0.14 * smoothstep(0.25, 0.6, noise::fbm(uv * 9.0, 3, seed ^ 0x51));
            let extent = path * clearing(Vec2::new(0.25, 0.22), 0.07) * clearing(Vec2::new(0.74, 0.8), 0.09) * patches;
            let angle = noise::fbm(uv * 3.0, 2, seed ^ 0xd1) * std::f32::consts::TAU * 1.5;
            let direction = Vec3::new(angle.cos() * 0.22, 1.0, angle.sin() * 0.22);
            let messiness = 0.2 + 0.8 * noise::fbm(uv * 5.0 + 3.7, 3, seed ^ 0x77);
            (extent, direction, messiness)
        })
    }

    /// Loads maps from PNGs; a missing path keeps the default of `fallback`.
    /// All maps are resampled (nearest) to the largest resolution given.
    pub fn from_pngs(
        extent: Option<&Path>,
        direction: Option<&Path>,
        messiness: Option<&Path>,
        fallback: &LayoutMaps,
    ) -> Result<Self> {
        let ext = extent.map(image_io::read_png).transpose()?;
        let dir = direction.map(image_io::read_png).transpose()?;
        let mes = messiness.map(image_io::read_png).transpose()?;
        let mut res = fallback.resolution;
        for img in [&ext, &dir, &mes].into_iter().flatten() {
            res = (res.0.max(img.width), res.1.max(img.height));
        }
        if res.0 > 8192 || res.1 > 8192 {
            return Err(Error::invalid(
                "layout maps",
                format!("resolution {res:?} exceeds 8192 x 8192"),
            ));
        }
        let fb = fallback.resampled(res);
        Ok(Self::from_fn(res, |uv| {
            let k = {
                let x = ((uv.x * res.0 as f32) as u32).min(res.0 - 1);
                let y = ((uv.y * res.1 as f32) as u32).min(res.1 - 1);
                (y * res.0 + x) as usize
            };
            let e = ext.as_ref().map_or(fb.extent[k] as f32 / 255.0, |i| {
                let (x, y) = i.nearest(uv.x, uv.y);
                i.gray(x, y)
            });
            let d = dir.as_ref().map_or(decode_direction(fb.direction[k]), |i| {
                let (x, y) = i.nearest(uv.x, uv.y);
                Vec3::new(i.channel(x, y, 0), i.channel(x, y, 1), i.channel(x, y, 2)) * 2.0 - 1.0
            });
            let m = mes.as_ref().map_or(fb.messiness[k] as f32 / 255.0, |i| {
                let (x, y) = i.nearest(uv.x, uv.y);
                i.gray(x, y)
            });
            (e, d, m)
        }))
    }

    /// These maps at another resolution (nearest texel); edits are kept
    /// only at the same resolution.
    pub fn resampled(&self, res: (u32, u32)) -> Self {
        if res == self.resolution {
            return self.clone();
        }
        let mut out = Self::uniform(res, 0.0, Vec3::Y, 0.0);
        for j in 0..res.1 {
            for i in 0..res.0 {
                let si = (i as u64 * self.resolution.0 as u64 / res.0 as u64) as u32;
                let sj = (j as u64 * self.resolution.1 as u64 / res.1 as u64) as u32;
                let s = (sj * self.resolution.0 + si) as usize;
                let d = (j * res.0 + i) as usize;
                out.extent[d] = self.extent[s];
                out.messiness[d] = self.messiness[s];
                out.direction[d] = self.direction[s];
            }
        }
        out.edits = EditMaps::new(res);
        out
    }

    /// GPU packing, as `layout_maps` in `shaders/generate.wgsl`:
    /// x = extent | messiness << 8 | mow cap << 16, y = r | g << 8 | b << 16,
    /// with the edits applied.
    pub fn packed(&self) -> Vec<[u32; 2]> {
        (0..self.texels()).map(|k| self.packed_texel(k)).collect()
    }

    /// [`LayoutMaps::packed`] of texel `k` alone.
    pub fn packed_texel(&self, k: usize) -> [u32; 2] {
        let d = self.direction[k];
        let base = [
            self.extent[k] as u32 | (self.messiness[k] as u32) << 8,
            d[0] as u32 | (d[1] as u32) << 8 | (d[2] as u32) << 16,
        ];
        self.edits.packed(k, base)
    }

    /// The extent byte of texel `k` with the edits applied.
    pub fn edited_extent(&self, k: usize) -> u8 {
        self.edits.extent(k, self.extent[k])
    }

    /// The texel (row-major index) at normalised position `uv` (nearest).
    pub fn texel_at(&self, uv: Vec2) -> usize {
        let x = ((uv.x.clamp(0.0, 1.0) * self.resolution.0 as f32) as u32).min(self.resolution.0 - 1);
        let y = ((uv.y.clamp(0.0, 1.0) * self.resolution.1 as f32) as u32).min(self.resolution.1 - 1);
        (y * self.resolution.0 + x) as usize
    }

    /// Extent in [0, 1] at normalised position `uv` (nearest texel), edits applied.
    pub fn extent_at(&self, uv: Vec2) -> f32 {
        self.edited_extent(self.texel_at(uv)) as f32 / 255.0
    }
}
