//! The clump record shared by every pass, and its quad pose.

use crate::base::wind::WindUniform;
use glam::{Vec2, Vec3};

/// Sentinel for "no refined mesh" in [`Clump::slot`].
pub use crate::shaders::constants::NO_SLOT;

/// One grass clump: 32 bytes. Mirrors `struct Clump` in `shaders/layout.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Clump {
    /// Root on the terrain, metres.
    pub position: [f32; 3],
    /// Rotation of the billboard about the up axis, radians.
    pub yaw: f32,
    /// `pack2x16float(width, height)`.
    pub size: u32,
    /// `pack2x16float(lean x, lean z)`: horizontal offset of the top per metre of height.
    pub lean: u32,
    /// Bits 0..7 texture layer, 8..15 wind phase, 16..31 recover time left (unorm16).
    pub info: u32,
    /// Refined-mesh slot ([`NO_SLOT`] while undeformed).
    pub slot: u32,
}

/// Packs two floats as WGSL's `pack2x16float` does (round to nearest).
pub fn pack2x16float(v: Vec2) -> u32 {
    let lo = half::f16::from_f32(v.x).to_bits() as u32;
    let hi = half::f16::from_f32(v.y).to_bits() as u32;
    lo | (hi << 16)
}

/// Inverse of [`pack2x16float`].
pub fn unpack2x16float(p: u32) -> Vec2 {
    Vec2::new(
        half::f16::from_bits(p as u16).to_f32(),
        half::f16::from_bits((p >> 16) as u16).to_f32(),
    )
}

impl Clump {
    /// Root position.
    pub fn root(&self) -> Vec3 {
        Vec3::from(self.position)
    }
    /// (width, height) in metres.
    pub fn size(&self) -> Vec2 {
        unpack2x16float(self.size)
    }
    /// Lean (x, z) per metre of height.
    pub fn lean(&self) -> Vec2 {
        unpack2x16float(self.lean)
    }
    /// Texture layer.
    pub fn texture(&self) -> u32 {
        self.info & 0xff
    }
    /// Wind phase in radians.
    pub fn phase(&self) -> f32 {
        ((self.info >> 8) & 0xff) as f32 * (std::f32::consts::TAU / 256.0)
    }
    /// Recover time left, in [0, 1] (§5.5).
    pub fn recover_time(&self) -> f32 {
        (self.info >> 16) as f32 / 65535.0
    }

    fn right(&self) -> Vec3 {
        Vec3::new(self.yaw.cos(), 0.0, self.yaw.sin())
    }

    /// The rest quad: bottom-left, bottom-right, top-left, top-right.
    /// Mirrors `clump_rest_corners` in `shaders/pose.wgsl`.
    pub fn rest_corners(&self) -> [Vec3; 4] {
        let size = self.size();
        let lean = self.lean();
        let half_w = self.right() * (0.5 * size.x);
        // The quad reaches ROOT_SINK of its height below the root.
        let sink = Vec3::new(0.0, crate::shaders::constants::ROOT_SINK * size.y, 0.0);
        let up = Vec3::new(lean.x * size.y, size.y, lean.y * size.y) + sink;
        let b0 = self.root() - half_w - sink;
        let b1 = self.root() + half_w - sink;
        [b0, b1, b0 + up, b1 + up]
    }

    /// The quad with the wind applied to the upper vertices (§5), keeping the
    /// blade length. Mirrors `clump_wind_corners` in `shaders/pose.wgsl`.
    pub fn wind_corners(&self, wind: &WindUniform) -> [Vec3; 4] {
        let mut q = self.rest_corners();
        let size = self.size();
        let sway = wind.sway(Vec2::new(self.position[0], self.position[2]), self.phase()) * size.y;
        let rest = q[2] - q[0];
        let bent = (rest + Vec3::new(sway.x, 0.0, sway.y)).normalize() * rest.length();
        q[2] = q[0] + bent;
        q[3] = q[1] + bent;
        q
    }
}
