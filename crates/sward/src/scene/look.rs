//! The look of the meadow beyond the paper's shading: the ground under and
//! between the clumps, and the clumps' colour variety. Set in a scene
//! file's `[look]` section; every feature can be switched off.

use glam::Vec3;

/// Ground colours and colour variety of a meadow.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Look {
    /// Shade the terrain from the layout: grass floor where the extent map
    /// grows grass, textured soil where it does not (off: the old flat
    /// turf/soil blend, for comparison).
    pub ground: bool,
    /// Linear albedo of the grass floor, matched to the clump images'
    /// roots so the clumps fade into the ground.
    pub floor_color: Vec3,
    /// Linear albedo of bare soil (paths and clearings).
    pub soil_color: Vec3,
    /// Metres across one lush or dry patch of the low-frequency colour
    /// field (0 switches the field off).
    pub patch_size: f32,
    /// How far the dry patches turn toward straw, 0 to 1.
    pub dryness: f32,
    /// Per-clump hue jitter, 0 to 1.
    pub hue_jitter: f32,
    /// Per-clump brightness jitter, 0 to 1 (a fraction up or down).
    pub brightness_jitter: f32,
}

impl Default for Look {
    fn default() -> Self {
        Self {
            ground: true,
            floor_color: Vec3::new(0.018, 0.032, 0.008),
            soil_color: Vec3::new(0.16, 0.11, 0.065),
            patch_size: 14.0,
            dryness: 0.45,
            hue_jitter: 0.35,
            brightness_jitter: 0.18,
        }
    }
}

impl Look {
    /// The ground's albedo where the extent map is `extent`, without the
    /// noise: grass floor blended into soil as `ground_albedo` in
    /// `shaders/look.wgsl` blends them (for hosts that shade their own
    /// ground, e.g. per vertex).
    pub fn ground_at(&self, extent: f32) -> Vec3 {
        self.soil_color
            .lerp(self.floor_color, crate::base::smoothstep(0.08, 0.5, extent))
    }

    /// Every feature off: the flat ground and uniform clumps of before.
    pub fn plain() -> Self {
        Self {
            ground: false,
            patch_size: 0.0,
            dryness: 0.0,
            hue_jitter: 0.0,
            brightness_jitter: 0.0,
            ..Self::default()
        }
    }
}
