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
            source,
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
    let bad = |reason: &str| Error::Image {
        path: path.to_path_buf(),
        reason: format!("not a readable Radiance HDR file: {reason}"),
    };
    if !bytes.starts_with(b"#?") {
        return Err(bad("missing #? signature"));
    }
    let mut pos = 0;
    let mut line = || -> Option<String> {
        let start = pos;
        while pos < bytes.len() && bytes[pos] != b'\n' {
            pos += 1;
        }
        let s = String::from_utf8_lossy(&bytes[start..pos]).into_owned();
        pos += 1;
        (pos <= bytes.len()).then_some(s)
    };
    let mut format_ok = false;
    loop {
        let l = line().ok_or_else(|| bad("header has no end"))?;
        if l.is_empty() {
            break;
        }
        if l == "FORMAT=32-bit_rle_rgbe" {
            format_ok = true;
        }
    }
    if !format_ok {
        return Err(bad("only FORMAT=32-bit_rle_rgbe is supported"));
    }
    let dims = line().ok_or_else(|| bad("no resolution line"))?;
    let parts: Vec<&str> = dims.split_whitespace().collect();
    if parts.len() != 4 || parts[0] != "-Y" || parts[2] != "+X" {
        return Err(bad("only -Y H +X W orientation is supported"));
    }
    let h: u32 = parts[1].parse().map_err(|_| bad("bad height"))?;
    let w: u32 = parts[3].parse().map_err(|_| bad("bad width"))?;
    image_io::check_image_size(w, h).map_err(|r| bad(&r))?;
    let data = &bytes[pos..];
    let mut i = 0;
    // A header may claim far more pixels than the file holds: reserve no
    // more than one pixel per byte of data (an RLE run is at least 2 bytes).
    let mut out = Vec::with_capacity(((w * h) as usize).min(bytes.len()));
    let mut scan = vec![[0u8; 4]; w as usize];
    for _ in 0..h {
        let rle = data.len() >= i + 4
            && data[i] == 2
            && data[i + 1] == 2
            && ((data[i + 2] as u32) << 8 | data[i + 3] as u32) == w
            && (8..32768).contains(&w);
        if rle {
            i += 4;
            for c in 0..4 {
                let mut x = 0usize;
                while x < w as usize {
                    let n = *data.get(i).ok_or_else(|| bad("truncated"))? as usize;
                    i += 1;
                    if n > 128 {
                        let v = *data.get(i).ok_or_else(|| bad("truncated"))?;
                        i += 1;
                        for _ in 0..n - 128 {
                            *scan
                                .get_mut(x)
                                .ok_or_else(|| bad("run overflows the scanline"))?
                                .get_mut(c)
                                .unwrap() = v;
                            x += 1;
                        }
                    } else {
                        for _ in 0..n {
                            let v = *data.get(i).ok_or_else(|| bad("truncated"))?;
                            i += 1;
                            scan.get_mut(x).ok_or_else(|| bad("run overflows the scanline"))?[c] = v;
                            x += 1;
                        }
                    }
                }
            }
        } else {
            for px in scan.iter_mut() {
                let s = data.get(i..i + 4).ok_or_else(|| bad("truncated"))?;
                px.copy_from_slice(s);
                i += 4;
            }
        }
        for px in &scan {
            let e = px[3];
            out.push(if e == 0 {
                Vec3::ZERO
            } else {
                let f = 2f32.powi(e as i32 - 136);
                Vec3::new(px[0] as f32, px[1] as f32, px[2] as f32) * f
            });
        }
    }
    Ok((w, h, out))
}
