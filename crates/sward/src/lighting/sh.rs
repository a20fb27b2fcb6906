//! Order-1 (L1) real spherical harmonics: projection of radiance and the
//! irradiance of the cosine lobe (Ramamoorthi & Hanrahan 2001). Four
//! coefficients per colour channel; the WGSL twin is `sh_irradiance` in
//! `shaders/lighting.wgsl`.

use glam::Vec3;

/// Y00.
pub const Y0: f32 = 0.282_094_8;
/// Y1m scale (Y1-1 = c·y, Y10 = c·z, Y11 = c·x in the usual order; we use (x, y, z) order).
pub const Y1: f32 = 0.488_602_5;
/// Cosine-lobe convolution: band 0.
pub const A0: f32 = std::f32::consts::PI;
/// Cosine-lobe convolution: band 1.
pub const A1: f32 = 2.0 * std::f32::consts::PI / 3.0;

/// Basis values in the order [Y00, Y1(x), Y1(y), Y1(z)].
pub fn basis(d: Vec3) -> [f32; 4] {
    [Y0, Y1 * d.x, Y1 * d.y, Y1 * d.z]
}

/// L1 SH of RGB radiance: `coeffs[k]` is the RGB weight of basis function k.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ShRgb {
    /// Coefficients [Y00, Y1x, Y1y, Y1z], each RGB.
    pub coeffs: [Vec3; 4],
}

impl ShRgb {
    /// Adds `radiance` from direction `d` with solid-angle weight `w`.
    pub fn add(&mut self, d: Vec3, radiance: Vec3, w: f32) {
        for (c, b) in self.coeffs.iter_mut().zip(basis(d)) {
            *c += radiance * (b * w);
        }
    }

    /// Irradiance E(n) on a surface with unit normal `n`.
    pub fn irradiance(&self, n: Vec3) -> Vec3 {
        let b = basis(n);
        self.coeffs[0] * (A0 * b[0]) + (self.coeffs[1] * b[1] + self.coeffs[2] * b[2] + self.coeffs[3] * b[3]) * A1
    }

    /// This environment as seen under a sky around a ground mesh at a
    /// point whose up is `up`: its zenith turned to `up`, as the bake turns
    /// it (each channel's linear band is a vector). Mirrors
    /// `environment_in_sky_frame` in `shaders/lighting.wgsl`.
    pub fn in_sky_frame(&self, up: Vec3) -> ShRgb {
        let mut out = *self;
        for ch in 0..3 {
            let v = Vec3::new(self.coeffs[1][ch], self.coeffs[2][ch], self.coeffs[3][ch]);
            let t = super::cpu::from_sky_frame(v, up);
            (out.coeffs[1][ch], out.coeffs[2][ch], out.coeffs[3][ch]) = (t.x, t.y, t.z);
        }
        out
    }
}

/// Direction `i` of `n` on a Fibonacci sphere (uniform, deterministic).
/// Mirrors `fibonacci_dir` in `shaders/bake.wgsl`.
pub fn fibonacci_dir(i: u32, n: u32) -> Vec3 {
    let golden = 2.399_963_3_f32;
    let y = 1.0 - (2.0 * i as f32 + 1.0) / n as f32;
    let r = (1.0 - y * y).max(0.0).sqrt();
    let phi = golden * i as f32;
    Vec3::new(r * phi.cos(), y, r * phi.sin())
}
