//! Paper §5: the procedural wind, a weighted sum of trigonometric functions of
//! different frequencies [Pel04, Wha05, Bot06, Sou07]. Stateless: a function
//! of the clump's ground position, its phase and the time. The WGSL twin is
//! `shaders/wind.wgsl`; `tests/wind.rs` compares them.

use glam::Vec2;

/// Wind parameters of a scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wind {
    /// Direction the wind blows toward, in the ground plane (x, z). Normalised on use.
    pub direction: Vec2,
    /// Bend of a blade per metre of height at the mean gust (0 = calm).
    pub strength: f32,
}

impl Default for Wind {
    fn default() -> Self {
        Self {
            direction: Vec2::new(0.8, 0.6),
            strength: 0.35,
        }
    }
}

/// The wind of one frame as the shaders see it.
/// Mirrors `struct Wind` in `shaders/layout.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct WindUniform {
    /// Unit direction (x, z).
    pub direction: [f32; 2],
    /// Strength.
    pub strength: f32,
    /// Seconds since the start.
    pub time: f32,
}

const TAU: f32 = std::f32::consts::TAU;

/// `sin` with the argument reduced to [-π, π], as `wind_sin` in WGSL.
fn wind_sin(x: f32) -> f32 {
    (x - TAU * (x / TAU + 0.5).floor()).sin()
}

impl Wind {
    /// Checks that the parameters are finite.
    pub fn validate(&self) -> crate::Result<()> {
        if !self.direction.is_finite() || self.direction.length_squared() < 1e-12 {
            return Err(crate::Error::invalid(
                "wind direction",
                format!("{:?} must be finite and non-zero", self.direction),
            ));
        }
        if !self.strength.is_finite() || self.strength < 0.0 {
            return Err(crate::Error::invalid(
                "wind strength",
                format!("{} must be finite and >= 0", self.strength),
            ));
        }
        Ok(())
    }

    /// The uniform for time `time` seconds.
    pub fn uniform(&self, time: f32) -> WindUniform {
        let d = self.direction.normalize_or(Vec2::X);
        WindUniform {
            direction: d.to_array(),
            strength: self.strength,
            time,
        }
    }
}

impl WindUniform {
    /// Horizontal offset (x, z) of a clump's top per metre of height, for a
    /// clump rooted at `root` (x, z) with wind phase `phase` (radians).
    /// Mirrors `wind_sway` in `shaders/wind.wgsl`.
    pub fn sway(&self, root: Vec2, phase: f32) -> Vec2 {
        let d = Vec2::from(self.direction);
        let side = Vec2::new(-d.y, d.x);
        let along = root.dot(d);
        let across = root.dot(side);
        let t = self.time;
        let gust = 0.50 * wind_sin(1.1 * t - 0.21 * along + 0.3 * phase)
            + 0.28 * wind_sin(2.3 * t - 0.55 * along + 0.13 * across + phase)
            + 0.14 * wind_sin(5.9 * t - 1.30 * along + 2.0 * phase)
            + 0.08 * wind_sin(11.7 * t + 0.9 * across + 3.0 * phase);
        let bend = self.strength * (0.45 + 0.55 * gust);
        let flutter = self.strength * 0.22 * wind_sin(3.1 * t + 0.7 * across + 2.0 * phase);
        d * bend + side * flutter
    }

    /// The largest horizontal sway per metre of height this wind can produce;
    /// tile bounds grow by it so culling never clips a swaying clump.
    pub fn max_sway(&self) -> f32 {
        self.strength * (0.45 + 0.55) + self.strength * 0.22
    }
}
