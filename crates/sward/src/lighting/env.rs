//! The environment that lights the scene (§6.1): a procedural sky by
//! default, or an equirectangular image (Radiance `.hdr` or PNG). Either is
//! resampled into a small equirectangular table of linear RGB radiance that
//! the GPU bake and its CPU reference read identically.

use crate::scene::{image_io, Lighting};
use crate::{Error, Result};
use glam::Vec3;
use std::path::Path;

/// Table width (longitude); the height is half of it.
pub const ENV_WIDTH: u32 = 64;

/// Linear RGB radiance over directions, equirectangular, row 0 at the zenith.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvMap {
    /// Texels along longitude.
    pub width: u32,
    /// Texels along latitude.
    pub height: u32,
    /// Radiance, row-major.
    pub texels: Vec<Vec3>,
}

/// Texel of direction `d` (nearest). Mirrors `env_texel` in `shaders/bake.wgsl`.
pub fn env_texel(d: Vec3, width: u32, height: u32) -> u32 {
    let u = 0.5 + d.z.atan2(d.x) / std::f32::consts::TAU;
    let v = d.y.clamp(-1.0, 1.0).acos() / std::f32::consts::PI;
    let x = ((u * width as f32) as u32).min(width - 1);
    let y = ((v * height as f32) as u32).min(height - 1);
    y * width + x
}

impl EnvMap {
    /// Builds the table from a radiance function of the direction.
    pub fn from_fn(width: u32, f: impl Fn(Vec3) -> Vec3) -> Self {
        let height = width / 2;
        let mut texels = Vec::with_capacity((width * height) as usize);
        for y in 0..height {
            for x in 0..width {
                let theta = (y as f32 + 0.5) / height as f32 * std::f32::consts::PI;
                let phi = ((x as f32 + 0.5) / width as f32 - 0.5) * std::f32::consts::TAU;
                let d = Vec3::new(theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin());
                texels.push(f(d));
            }
        }
        Self { width, height, texels }
    }

    /// Uniform radiance `l` over the whole sphere (tests).
    pub fn uniform(l: Vec3) -> Self {
        Self::from_fn(ENV_WIDTH, |_| l)
    }

    /// The procedural sky of `lighting`: horizon to zenith gradient above,
    /// a dim ground colour below. The sun is not in the table: it is the
    /// direct term of the lighting.
    pub fn sky(lighting: &Lighting) -> Self {
        let ground = lighting.sky_horizon * 0.25;
        Self::from_fn(ENV_WIDTH, |d| {
            if d.y >= 0.0 {
                lighting.sky_horizon.lerp(lighting.sky_zenith, d.y.powf(0.6)) * 0.9
            } else {
                ground
            }
        })
    }

    /// Radiance from direction `d`.
    pub fn radiance(&self, d: Vec3) -> Vec3 {
        self.texels[env_texel(d, self.width, self.height) as usize]
    }

    /// Loads an equirectangular environment: a Radiance `.hdr` (RGBE) file,
    /// or a PNG (sRGB, decoded to linear). Resampled to the table size.
    pub fn load(path: &Path) -> Result<Self> {
        let bytes = std::fs::read(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            reason: source,
        })?;
        Self::decode(&bytes, path)
    }

    /// Decodes an environment map from the bytes of a `.hdr` file (when
    /// `path` ends in `.hdr`) or a PNG; `path` names the input in errors.
    pub fn decode(bytes: &[u8], path: &Path) -> Result<Self> {
        let (w, h, rgb) = if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("hdr")) {
            decode_hdr(bytes, path)?
        } else {
            let img = image_io::decode_png(bytes, path)?;
            let to_linear = |c: f32| {
                if c <= 0.04045 {
                    c / 12.92
                } else {
                    ((c + 0.055) / 1.055).powf(2.4)
                }
            };
            let mut rgb = Vec::with_capacity((img.width * img.height) as usize);
            for y in 0..img.height {
                for x in 0..img.width {
                    rgb.push(Vec3::new(
                        to_linear(img.channel(x, y, 0)),
                        to_linear(img.channel(x, y, 1)),
                        to_linear(img.channel(x, y, 2)),
                    ));
                }
            }
            (img.width, img.height, rgb)
        };
        if w < 2 || h < 1 {
            return Err(Error::Image {
                path: path.to_path_buf(),
                reason: format!("{w}x{h} is too small for an environment map"),
            });
        }
        // Box-filter into the table so small bright features keep their energy.
        let (tw, th) = (ENV_WIDTH, ENV_WIDTH / 2);
        let mut sum = vec![Vec3::ZERO; (tw * th) as usize];
        let mut n = vec![0u32; (tw * th) as usize];
        for y in 0..h {
            for x in 0..w {
                let k = ((y * th / h) * tw + x * tw / w) as usize;
                sum[k] += rgb[(y * w + x) as usize];
                n[k] += 1;
            }
        }
        let texels = sum
            .iter()
            .zip(&n)
            .map(|(s, &c)| if c > 0 { *s / c as f32 } else { Vec3::ZERO })
            .collect();
        Ok(Self {
            width: tw,
            height: th,
            texels,
        })
    }
}

/// Decodes a Radiance RGBE `.hdr` file (flat or new-style RLE scanlines, -Y +X).
fn decode_hdr(bytes: &[u8], path: &Path) -> Result<(u32, u32, Vec<Vec3>)> {
    use image::ImageDecoder;
    let bad = |reason: String| Error::Image {
        path: path.to_path_buf(),
        reason: format!("not a readable Radiance HDR file: {reason}"),
    };
    let decoder = image::codecs::hdr::HdrDecoder::new(std::io::Cursor::new(bytes)).map_err(|e| bad(e.to_string()))?;
    let (w, h) = decoder.dimensions();
    image_io::check_image_size(w, h).map_err(bad)?;
    // A header may claim far more pixels than the file holds: even run-length
    // coded, each scanline takes 4 bytes plus 2 per 127 pixels and channel.
    let least = h as u64 * (4 + 8 * w.div_ceil(127) as u64);
    if (bytes.len() as u64) < least {
        return Err(bad(format!("{w} x {h} pixels cannot fit in {} bytes", bytes.len())));
    }
    // Decoded as RGB f32 (m * 2^(e - 136), 0 for e = 0), into f32s so the bytes are aligned.
    let mut rgb = vec![0f32; decoder.total_bytes() as usize / 4];
    decoder
        .read_image(bytemuck::cast_slice_mut(&mut rgb))
        .map_err(|e| bad(e.to_string()))?;
    Ok((w, h, rgb.chunks_exact(3).map(Vec3::from_slice).collect()))
}
