//! Levels of detail of the refined meshes (issue 30): a deformed clump's
//! patch is drawn with as few segments as keep each one within a few pixels
//! on screen, so the crowd's trampled clumps far off cost about what cards
//! do while those near the eye stay smooth. Mirrors `shaders/refined_lod.wgsl`;
//! the index lists of every level's grid live here too.

use glam::{Mat4, Vec3, Vec4Swizzles};

/// Levels of detail (`REFINED_LEVELS`).
pub use crate::shaders::constants::REFINED_LEVELS as LEVELS;

/// Pixels a segment along a clump's height may span before a finer level
/// is drawn ([`crate::LayerConfig::refined_segment_pixels`]'s default).
pub const DEFAULT_SEGMENT_PIXELS: f32 = 6.0;

/// `refined_level_grid`: segments (along the rows, along the columns) of
/// level `level` of a `rows` x `cols` grid drawn with `samples` per cell.
pub fn level_grid(level: u32, rows: u32, cols: u32, samples: u32) -> (u32, u32) {
    let cells = (rows - 1, cols - 1);
    match level {
        0 => (cells.0 * samples, cells.1 * samples),
        1 => (cells.0 * samples.min(2), cells.1 * samples.min(2)),
        2 => cells,
        3 => ((cells.0 / 2).max(1), (cells.1 / 2).max(1)),
        _ => (1, 1),
    }
}

/// `refined_level`: the coarsest level whose segments along the height
/// span at most `segment_px` pixels for a clump `pixels` tall; 0 (the full
/// patch) when none does or either size is not positive.
pub fn level_for(pixels: f32, segment_px: f32, rows: u32, cols: u32, samples: u32) -> u32 {
    if !(pixels > 0.0 && segment_px > 0.0) {
        return 0;
    }
    (1..LEVELS)
        .rev()
        .find(|&l| pixels <= segment_px * level_grid(l, rows, cols, samples).0 as f32)
        .unwrap_or(0)
}

/// `refined_pixels`: the height in pixels of a clump `height` metres tall
/// at `p` on a screen `viewport_h` pixels tall; 0 behind or at the eye.
pub fn pixels(view_proj: Mat4, p: Vec3, height: f32, viewport_h: f32) -> f32 {
    let w = view_proj.row(3).dot(p.extend(1.0));
    let scale = view_proj.row(1).xyz().length();
    // NaN falls through to 0 too.
    if w.is_nan() || w <= 1e-3 {
        return 0.0;
    }
    height * scale * 0.5 * viewport_h / w
}

/// Triangles of one refined mesh at `level`.
pub fn triangles(level: u32, rows: u32, cols: u32, samples: u32) -> u32 {
    let (v, u) = level_grid(level, rows, cols, samples);
    2 * v * u
}

/// The triangle lists of every level's grid, for every sample count 1..=8,
/// in one index buffer: a grid of `nv` x `nu` segments has `(nv + 1) *
/// (nu + 1)` vertices, row by row, and its indices start at its section.
#[derive(Clone, Debug, Default)]
pub struct LevelIndices {
    /// All sections' indices, one after another.
    pub indices: Vec<u32>,
    /// (segments along the rows, along the columns, first index, index count).
    sections: Vec<(u32, u32, u32, u32)>,
}

impl LevelIndices {
    /// The sections of a `rows` x `cols` grid.
    pub fn new(rows: u32, cols: u32) -> Self {
        let mut out = Self::default();
        for samples in 1..=8 {
            for level in 0..LEVELS {
                let (nv, nu) = level_grid(level, rows, cols, samples);
                if out.section(nv, nu).is_none() {
                    out.push(nv, nu);
                }
            }
        }
        out
    }

    fn push(&mut self, nv: u32, nu: u32) {
        let first = self.indices.len() as u32;
        let at = |i: u32, j: u32| i * (nu + 1) + j;
        for i in 0..nv {
            for j in 0..nu {
                let (a, b, c, d) = (at(i, j), at(i, j + 1), at(i + 1, j), at(i + 1, j + 1));
                self.indices.extend_from_slice(&[a, b, c, c, b, d]);
            }
        }
        self.sections.push((nv, nu, first, self.indices.len() as u32 - first));
    }

    /// (first index, index count) of the grid of `nv` x `nu` segments.
    pub fn section(&self, nv: u32, nu: u32) -> Option<(u32, u32)> {
        self.sections
            .iter()
            .find(|s| (s.0, s.1) == (nv, nu))
            .map(|s| (s.2, s.3))
    }

    /// wgpu's indexed indirect args (index count, instances 0, first
    /// index, base vertex 0, first instance 0) of every level.
    pub fn level_args(&self, rows: u32, cols: u32, samples: u32) -> [[u32; 5]; LEVELS as usize] {
        std::array::from_fn(|l| {
            let (nv, nu) = level_grid(l as u32, rows, cols, samples);
            let (first, count) = self.section(nv, nu).unwrap_or((0, 0));
            [count, 0, first, 0, 0]
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coarser_levels_have_fewer_segments_and_the_finest_is_chosen_near() {
        for (rows, cols) in [(5, 3), (2, 2), (8, 8), (6, 4)] {
            for samples in 1..=8 {
                let mut last = u32::MAX;
                for l in 0..LEVELS {
                    let t = triangles(l, rows, cols, samples);
                    assert!(
                        t >= 2 && t <= last,
                        "{rows}x{cols} s{samples} level {l}: {t} after {last}"
                    );
                    last = t;
                }
                assert_eq!(level_for(1e6, 6.0, rows, cols, samples), 0);
                assert_eq!(level_for(1.0, 6.0, rows, cols, samples), LEVELS - 1);
                assert_eq!(level_for(1e6, 0.0, rows, cols, samples), 0);
                let mut prev = 0;
                for px in (1..4000).map(|k| 4000.0 / k as f32) {
                    let l = level_for(px, 6.0, rows, cols, samples);
                    assert!(l >= prev, "the level falls as the clump shrinks");
                    prev = l;
                }
            }
        }
    }

    #[test]
    fn every_level_has_an_index_section_over_its_grid() {
        let idx = LevelIndices::new(5, 3);
        for samples in 1..=8 {
            for (l, a) in idx.level_args(5, 3, samples).iter().enumerate() {
                let (nv, nu) = level_grid(l as u32, 5, 3, samples);
                assert_eq!(a[0], 6 * nv * nu);
                let s = &idx.indices[a[2] as usize..(a[2] + a[0]) as usize];
                assert_eq!(*s.iter().max().unwrap(), (nv + 1) * (nu + 1) - 1);
            }
        }
    }

    #[test]
    fn pixels_halve_with_twice_the_distance() {
        let mut camera = crate::Camera::look_at(Vec3::new(0.0, 1.0, 0.0), Vec3::new(0.0, 1.0, -1.0));
        camera.fov_y = 1.0;
        let vp = camera.view_proj(16.0 / 9.0);
        let near = pixels(vp, Vec3::new(0.0, 1.0, -10.0), 0.5, 1080.0);
        let far = pixels(vp, Vec3::new(0.0, 1.0, -20.0), 0.5, 1080.0);
        assert!((near - 0.5 * 540.0 / (0.5f32).tan() / 10.0).abs() < 1e-2, "{near}");
        assert!((near / far - 2.0).abs() < 1e-4);
        assert_eq!(pixels(vp, Vec3::new(0.0, 1.0, 10.0), 0.5, 1080.0), 0.0);
    }
}
