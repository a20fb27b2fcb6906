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
    /// Up vector (octahedral, bits 0..19) and yaw about it (bits 20..31):
    /// [`pack_orientation`], [`Clump::up`], [`Clump::yaw`].
    pub orientation: u32,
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

use crate::shaders::constants::{OCT_HALF, YAW_STEPS};

fn sign_not_zero(v: Vec2) -> Vec2 {
    Vec2::new(if v.x >= 0.0 { 1.0 } else { -1.0 }, if v.y >= 0.0 { 1.0 } else { -1.0 })
}

/// A clump's orientation word: `up` (a unit vector, the ground's normal at
/// the root) in an octahedral code of 10 bits an axis whose centre is exact
/// (+y is stored exactly), and `yaw` about it in 12 bits of a turn.
/// Mirrors `pack_orientation` in `shaders/layout.wgsl`.
pub fn pack_orientation(up: Vec3, yaw: f32) -> u32 {
    let mut p = Vec2::new(up.x, up.z) / (up.x.abs() + up.y.abs() + up.z.abs());
    if up.y < 0.0 {
        p = (Vec2::ONE - Vec2::new(p.y, p.x).abs()) * sign_not_zero(p);
    }
    let q = (p.clamp(Vec2::splat(-1.0), Vec2::ONE) * OCT_HALF + OCT_HALF + 0.5).floor();
    let turn = yaw / std::f32::consts::TAU;
    let steps = ((turn - turn.floor()) * YAW_STEPS + 0.5).floor() as u32 & 0xfff;
    q.x as u32 | (q.y as u32) << 10 | steps << 20
}

/// The tangent of the surface with normal `up`: world x projected onto the
/// tangent plane (world z where `up` is near x). With `b = t x up` the frame
/// (t, up, b) is the world's (x, y, z) for `up` = +y. Mirrors
/// `surface_tangent` in `shaders/layout.wgsl`.
pub fn surface_tangent(up: Vec3) -> Vec3 {
    let axis = if up.x.abs() > 0.9 { Vec3::Z } else { Vec3::X };
    (axis - up * axis.dot(up)).normalize()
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

    /// The unit vector the clump stands along (the ground's normal at its
    /// root). Mirrors `clump_up` in `shaders/layout.wgsl`.
    pub fn up(&self) -> Vec3 {
        let q = Vec2::new(
            (self.orientation & 0x3ff) as f32,
            ((self.orientation >> 10) & 0x3ff) as f32,
        );
        let p = (q - OCT_HALF) / OCT_HALF;
        let y = 1.0 - p.x.abs() - p.y.abs();
        let xz = if y < 0.0 {
            (Vec2::ONE - Vec2::new(p.y, p.x).abs()) * sign_not_zero(p)
        } else {
            p
        };
        Vec3::new(xz.x, y, xz.y).normalize()
    }

    /// Rotation of the billboard about [`Clump::up`], radians in [0, 2π).
    pub fn yaw(&self) -> f32 {
        (self.orientation >> 20) as f32 * (std::f32::consts::TAU / YAW_STEPS)
    }

    /// The rest quad: bottom-left, bottom-right, top-left, top-right; the
    /// clump stands along [`Clump::up`], its lean is along the tangent frame
    /// of [`surface_tangent`]. Mirrors `clump_rest_corners` in `shaders/pose.wgsl`.
    pub fn rest_corners(&self) -> [Vec3; 4] {
        self.rest_corners_along(self.up())
    }

    /// The rest quad for the decoded up vector `n`.
    fn rest_corners_along(&self, n: Vec3) -> [Vec3; 4] {
        let size = self.size();
        let lean = self.lean();
        let t = surface_tangent(n);
        let b = t.cross(n);
        let yaw = self.yaw();
        let half_w = (t * yaw.cos() + b * yaw.sin()) * (0.5 * size.x);
        // The quad reaches ROOT_SINK of its height below the root.
        let sink = n * (crate::shaders::constants::ROOT_SINK * size.y);
        let up = (t * lean.x + n + b * lean.y) * size.y + sink;
        let b0 = self.root() - half_w - sink;
        let b1 = self.root() + half_w - sink;
        [b0, b1, b0 + up, b1 + up]
    }

    /// The quad with the wind applied to the upper vertices (§5), keeping the
    /// blade length; the wind's push is projected onto the tangent plane.
    /// Mirrors `clump_wind_corners` in `shaders/pose.wgsl`.
    pub fn wind_corners(&self, wind: &WindUniform) -> [Vec3; 4] {
        let n = self.up();
        let mut q = self.rest_corners_along(n);
        let size = self.size();
        let sway = wind.sway(Vec2::new(self.position[0], self.position[2]), self.phase()) * size.y;
        let mut push = Vec3::new(sway.x, 0.0, sway.y);
        push -= n * push.dot(n);
        let rest = q[2] - q[0];
        let bent = (rest + push).normalize() * rest.length();
        q[2] = q[0] + bent;
        q[3] = q[1] + bent;
        q
    }

    /// The card as drawn: its wind pose bent toward a lasting trail's
    /// direction by the trail's weight at `clock` ([`crate::field::trail`]).
    /// Mirrors `clump_posed_corners` in `shaders/pose.wgsl`.
    pub fn posed_corners(
        &self,
        wind: &WindUniform,
        trail: crate::field::trail::Trail,
        clock: f32,
        duration: f32,
    ) -> [Vec3; 4] {
        let mut q = self.wind_corners(wind);
        let w = trail.weight(clock, duration);
        if w > 0.0 {
            use crate::field::trail::{bent_up, unpack_dir, unpack_share};
            let rest = q[2] - q[0];
            let up = bent_up(
                rest,
                unpack_dir(trail.dir) * (unpack_share(trail.dir) * rest.length()),
                w,
            );
            q[2] = q[0] + up;
            q[3] = q[1] + up;
        }
        q
    }
}
