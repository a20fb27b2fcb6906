//! Paper §3/§4: the 2D texture array of semi-transparent clump images.
//!
//! The default images are drawn procedurally: tapered, curved blades of
//! varied count, width and colour. Mipmaps keep the *coverage* of the full
//! image (Castaño's alpha scaling): each level's alpha is scaled so that the
//! fraction of texels at or above [`COVERAGE_THRESHOLD`] matches level 0,
//! so distant grass does not thin out.

use crate::base::smoothstep;
use crate::render::outline::{Outline, TRIM_MAX_LOD};
use crate::scene::image_io;
use crate::{Error, GpuContext, Result};
use glam::{Vec2, Vec3};
use std::path::Path;
use wgpu::util::DeviceExt;

/// Alpha at which coverage is measured (the alpha-test threshold).
pub const COVERAGE_THRESHOLD: f32 = 0.5;

/// Square RGBA8 clump images (straight alpha, sRGB colour), one per layer.
#[derive(Clone, Debug)]
pub struct GrassImages {
    /// Edge length in pixels (a power of two).
    pub size: u32,
    /// RGBA8 pixels of each layer, row 0 at the top of the clump.
    pub layers: Vec<Vec<u8>>,
}

struct Blade {
    base: Vec2,
    tip: Vec2,
    bend: Vec2,
    width: f32,
    root_color: Vec3,
    tip_color: Vec3,
}

/// The look of one procedural clump image.
#[derive(Clone, Copy, Debug)]
struct Style {
    /// Blades in the clump.
    blades: u32,
    /// Blade width in pixels at 256 px.
    width: f32,
    /// Hue shift toward yellow (+) or blue-green (-).
    hue: f32,
    /// Dryness of the whole clump, 0 to 1.
    dry: f32,
    /// Sideways bend of the blades' middle, in image widths.
    bend: f32,
    /// Dry, straw-coloured blade tips, 0 (none) to 1.
    dry_tips: f32,
    /// Stems ending in a seed head.
    seed_heads: u32,
    /// Half the spread of the blades' bases, in image widths about the
    /// centre (sward's original images: 0.3; tufts: less, the undergrowth
    /// filling the lower width).
    base_spread: f32,
    /// Short blades rooted across the image's whole lower width: the
    /// undergrowth that closes the gaps between tufts near the ground.
    undergrowth: u32,
}

const fn style(blades: u32, width: f32, hue: f32, dry: f32) -> Style {
    Style {
        blades,
        width,
        hue,
        dry,
        bend: 0.3,
        dry_tips: 0.0,
        seed_heads: 0,
        base_spread: 0.13,
        undergrowth: UNDERGROWTH,
    }
}

/// Undergrowth blades of every tuft image.
const UNDERGROWTH: u32 = 28;

/// sward's original four images, before the look's tufts (`GrassImages::original`).
const ORIGINAL: [Style; 4] = [
    Style {
        base_spread: 0.3,
        undergrowth: 0,
        ..style(14, 9.0, 0.0, 0.0)
    },
    Style {
        base_spread: 0.3,
        undergrowth: 0,
        ..style(24, 6.0, 0.04, 0.15)
    },
    Style {
        base_spread: 0.3,
        undergrowth: 0,
        ..style(8, 14.0, -0.03, 0.05)
    },
    Style {
        base_spread: 0.3,
        undergrowth: 0,
        ..style(18, 7.5, 0.02, 0.55)
    },
];

/// The default images: tufts of the four original looks (twice their
/// blades, over an undergrowth), then fine, broad, curved, dry-tipped and
/// seed-bearing clumps. Dense enough that the default meadow hides its
/// ground (`--debug-view bare-ground`).
const STYLES: [Style; 8] = [
    style(28, 9.0, 0.0, 0.0),
    style(48, 6.0, 0.04, 0.15),
    style(16, 14.0, -0.03, 0.05),
    style(36, 7.5, 0.02, 0.55),
    Style {
        bend: 0.12,
        ..style(64, 4.5, 0.0, 0.08)
    },
    Style {
        bend: 0.75,
        dry_tips: 0.6,
        ..style(20, 11.0, -0.02, 0.0)
    },
    Style {
        bend: 0.35,
        dry_tips: 0.25,
        seed_heads: 4,
        ..style(32, 6.5, 0.03, 0.2)
    },
    Style {
        bend: 0.5,
        dry_tips: 0.8,
        seed_heads: 2,
        ..style(40, 5.5, 0.05, 0.7)
    },
];

/// Number of procedural clump images by default.
pub const DEFAULT_LAYERS: u32 = STYLES.len() as u32;

/// A clump image of `style` whose blades all stay off its sides: a seed
/// whose blades would reach a side column (alpha at or above one half)
/// draws again from the next hash of it, so no blade is cut into a straight
/// edge by the border. Most seeds keep their first image.
fn draw_layer(size: u32, style: Style, seed: u32) -> Vec<u8> {
    let mut seed = seed;
    let mut image = draw_blades(size, style, seed);
    for _ in 0..32 {
        if !touches_sides(&image, size) {
            break;
        }
        seed = crate::base::rng::pcg(seed ^ 0x51de);
        image = draw_blades(size, style, seed);
    }
    image
}

/// Whether any texel of the first or last column is half opaque or more.
fn touches_sides(rgba: &[u8], size: u32) -> bool {
    let s = size as usize;
    (0..s).any(|y| [0, s - 1].iter().any(|&x| rgba[(y * s + x) * 4 + 3] >= 128))
}

fn draw_blades(size: u32, style: Style, seed: u32) -> Vec<u8> {
    let s = size as f32;
    let mut rng = seed;
    let mut next = || {
        rng = crate::base::rng::pcg(rng);
        crate::base::rng::rand01(rng)
    };
    let (hue, dry) = (style.hue, style.dry);
    let mut blades = Vec::new();
    // Drawn first, so the tuft's blades lie over it.
    for _ in 0..style.undergrowth {
        // Short and leaning out, darker than the tuft: the floor of the sward.
        // Kept off the image's sides: a blade cut by the border would show
        // as a straight edge of the quad.
        let bx = 0.5 + 0.34 * (2.0 * next() - 1.0);
        let tip_x = (bx + (bx - 0.5) * 0.3 + (next() - 0.5) * 0.25).clamp(0.06, 0.94);
        let tip_y = 0.5 + 0.3 * next();
        let g = Vec3::new(
            0.18 + hue + dry * 0.3,
            0.36 + 0.1 * next() + dry * 0.08,
            0.07 + dry * 0.04,
        );
        blades.push(Blade {
            base: Vec2::new(bx, 1.0),
            tip: Vec2::new(tip_x, tip_y),
            bend: Vec2::new((next() - 0.5) * style.bend * 0.5, 0.0),
            width: style.width / 256.0 * (0.8 + 0.6 * next()),
            root_color: g * 0.4,
            tip_color: g * 1.1,
        });
    }
    for _ in 0..style.blades {
        let bx = 0.5 + style.base_spread * (2.0 * next() - 1.0);
        let tip_x = bx + (next() - 0.5) * 0.55;
        let tip_y = 0.02 + 0.35 * next();
        let g = Vec3::new(
            0.20 + hue + dry * 0.35,
            0.42 + 0.12 * next() + dry * 0.1,
            0.08 + dry * 0.05,
        );
        blades.push(Blade {
            base: Vec2::new(bx, 1.0),
            tip: Vec2::new(tip_x, tip_y),
            bend: Vec2::new((next() - 0.5) * style.bend, 0.0),
            width: style.width / 256.0 * (0.7 + 0.6 * next()),
            root_color: g * 0.45,
            tip_color: g * 1.35 + Vec3::new(0.08, 0.06, 0.0) * (1.0 + dry),
        });
    }
    for _ in 0..style.seed_heads {
        let bx = 0.5 + style.base_spread * (next() - 0.5);
        blades.push(Blade {
            base: Vec2::new(bx, 1.0),
            tip: Vec2::new(bx + (next() - 0.5) * 0.2, 0.0 + 0.06 * next()),
            bend: Vec2::new((next() - 0.5) * 0.08, 0.0),
            width: 2.2 / 256.0,
            root_color: Vec3::new(0.12, 0.2, 0.05),
            tip_color: Vec3::new(0.5, 0.46, 0.24),
        });
    }
    let straw = Vec3::new(0.62, 0.54, 0.3);
    let mut rgba = vec![0f32; (size * size * 4) as usize];
    let grass_blades = (style.undergrowth + style.blades) as usize;
    for (k, b) in blades.iter().enumerate() {
        let steps = (s * 1.5) as u32;
        let stem = k >= grass_blades;
        for i in 0..=steps {
            let t = i as f32 / steps as f32;
            let mid = (b.base + b.tip) * 0.5 + b.bend;
            let p = b.base * (1.0 - t) * (1.0 - t) + mid * 2.0 * t * (1.0 - t) + b.tip * t * t;
            let mut r = (b.width * (1.0 - t).powf(0.8) * 0.5 * s).max(0.35);
            let mut color = b.root_color.lerp(b.tip_color, t.powf(0.7));
            if style.dry_tips > 0.0 && !stem {
                color = color.lerp(straw, style.dry_tips * smoothstep(0.6, 1.0, t));
            }
            if stem {
                // The seed head: a spindle over the last sixth of the stem.
                let head = ((t - 0.82) / 0.18).clamp(0.0, 1.0);
                r = r.max(3.2 / 256.0 * s * (std::f32::consts::PI * head).sin());
                color = color.lerp(Vec3::new(0.45, 0.36, 0.2), (head > 0.0) as u32 as f32);
            }
            splat(&mut rgba, size, p * s, r, color);
        }
    }
    let mut out: Vec<u8> = rgba
        .iter()
        .map(|&v| (v.clamp(0.0, 1.0) * 255.0).round() as u8)
        .collect();
    bleed_color(&mut out);
    out
}

/// Paints an anti-aliased disc with "over" compositing.
fn splat(rgba: &mut [f32], size: u32, c: Vec2, r: f32, color: Vec3) {
    let lo = (c - r - 1.0).max(Vec2::ZERO);
    let hi = (c + r + 1.0).min(Vec2::splat(size as f32 - 1.0));
    for y in lo.y as u32..=hi.y as u32 {
        for x in lo.x as u32..=hi.x as u32 {
            let d = Vec2::new(x as f32 + 0.5, y as f32 + 0.5).distance(c);
            let a = (r + 0.5 - d).clamp(0.0, 1.0);
            if a <= 0.0 {
                continue;
            }
            let k = ((y * size + x) * 4) as usize;
            let old_a = rgba[k + 3];
            let new_a = a + old_a * (1.0 - a);
            for ch in 0..3 {
                let old = rgba[k + ch] * old_a * (1.0 - a);
                rgba[k + ch] = (color[ch] * a + old) / new_a.max(1e-6);
            }
            rgba[k + 3] = new_a;
        }
    }
}

/// Gives fully transparent texels the mean blade colour, so filtering does
/// not darken the edges of blades.
fn bleed_color(rgba: &mut [u8]) {
    let (mut sum, mut n) = ([0u64; 3], 0u64);
    for px in rgba.chunks_exact(4).filter(|p| p[3] > 128) {
        for c in 0..3 {
            sum[c] += px[c] as u64;
        }
        n += 1;
    }
    let mean = sum.map(|v| v.checked_div(n).unwrap_or(0) as u8);
    for px in rgba.chunks_exact_mut(4).filter(|p| p[3] == 0) {
        px[..3].copy_from_slice(&mean);
    }
}

/// Fraction of texels whose alpha is at least `threshold`.
pub fn coverage(rgba: &[u8], threshold: f32) -> f32 {
    let t = (threshold * 255.0).round() as u8;
    let n = rgba.chunks_exact(4).filter(|p| p[3] >= t).count();
    n as f32 / (rgba.len() / 4) as f32
}

fn downsample(src: &[u8], size: u32) -> Vec<u8> {
    let half = size / 2;
    let mut out = vec![0u8; (half * half * 4) as usize];
    for y in 0..half {
        for x in 0..half {
            let mut acc = [0f32; 4];
            for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                let k = (((2 * y + dy) * size + 2 * x + dx) * 4) as usize;
                let a = src[k + 3] as f32;
                for c in 0..3 {
                    acc[c] += src[k + c] as f32 * a;
                }
                acc[3] += a;
            }
            let k = ((y * half + x) * 4) as usize;
            for c in 0..3 {
                // Alpha-weighted colour; transparent blocks keep the plain mean.
                let plain: f32 = [(0, 0), (1, 0), (0, 1), (1, 1)]
                    .iter()
                    .map(|(dx, dy)| src[(((2 * y + dy) * size + 2 * x + dx) * 4) as usize + c] as f32)
                    .sum::<f32>()
                    / 4.0;
                out[k + c] = if acc[3] > 0.0 {
                    (acc[c] / acc[3]).round() as u8
                } else {
                    plain.round() as u8
                };
            }
            out[k + 3] = (acc[3] / 4.0).round() as u8;
        }
    }
    out
}

/// Scales alpha so the level's coverage at `threshold` approaches `target`.
fn preserve_coverage(level: &mut [u8], target: f32, threshold: f32) {
    let scaled = |s: f32| -> Vec<u8> {
        level
            .chunks_exact(4)
            .flat_map(|p| [p[0], p[1], p[2], (p[3] as f32 * s).round().min(255.0) as u8])
            .collect()
    };
    let (mut lo, mut hi) = (0.0f32, 8.0f32);
    for _ in 0..24 {
        let mid = 0.5 * (lo + hi);
        if coverage(&scaled(mid), threshold) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    level.copy_from_slice(&scaled(hi));
}

fn check_size(size: u32) -> Result<()> {
    if !size.is_power_of_two() || size < 8 {
        return Err(Error::invalid(
            "grass texture size",
            format!("{size} (a power of two, at least 8)"),
        ));
    }
    Ok(())
}

impl GrassImages {
    /// The default procedural clump images: `count` layers of `size` px.
    pub fn procedural(size: u32, count: u32, seed: u32) -> Result<Self> {
        check_size(size)?;
        let layers = (0..count)
            .map(|i| draw_layer(size, STYLES[(i % DEFAULT_LAYERS) as usize], seed.wrapping_add(i * 7919)))
            .collect();
        Ok(Self { size, layers })
    }

    /// sward's four clump images from before the look's tufts and variety
    /// (for comparison: `--look-off variety`).
    pub fn original(size: u32, seed: u32) -> Result<Self> {
        check_size(size)?;
        let layers = (0..ORIGINAL.len() as u32)
            .map(|i| draw_layer(size, ORIGINAL[i as usize], seed.wrapping_add(i * 7919)))
            .collect();
        Ok(Self { size, layers })
    }

    /// Loads clump images from PNGs. All must be square, the same size and a
    /// power of two; images without alpha are rejected (grass needs it).
    pub fn from_pngs(paths: &[&Path]) -> Result<Self> {
        if paths.is_empty() || paths.len() > 255 {
            return Err(Error::invalid(
                "grass textures",
                format!("{} files (1..=255)", paths.len()),
            ));
        }
        let mut size = 0;
        let mut layers = Vec::new();
        for &p in paths {
            let img = image_io::read_png(p)?;
            let bad = |reason: String| Error::Image {
                path: p.to_path_buf(),
                reason,
            };
            if img.width != img.height || !img.width.is_power_of_two() {
                return Err(bad(format!(
                    "{}x{}: clump images must be square with a power-of-two size",
                    img.width, img.height
                )));
            }
            if size != 0 && img.width != size {
                return Err(bad(format!("{} px, but the first image has {size} px", img.width)));
            }
            if img.channels != 2 && img.channels != 4 {
                return Err(bad("has no alpha channel; clump images need transparency".into()));
            }
            size = img.width;
            let mut px = Vec::with_capacity((size * size * 4) as usize);
            for y in 0..size {
                for x in 0..size {
                    for c in 0..4 {
                        px.push((img.channel(x, y, c) * 255.0).round() as u8);
                    }
                }
            }
            bleed_color(&mut px);
            layers.push(px);
        }
        Ok(Self { size, layers })
    }

    /// The mip chain of one layer, coverage-preserving, down to 1 x 1.
    pub fn mip_chain(&self, layer: usize) -> Vec<Vec<u8>> {
        let base = self.layers[layer].clone();
        let target = coverage(&base, COVERAGE_THRESHOLD);
        let mut levels = vec![base];
        let mut size = self.size;
        while size > 1 {
            let mut next = downsample(levels.last().unwrap(), size);
            size /= 2;
            preserve_coverage(&mut next, target, COVERAGE_THRESHOLD);
            levels.push(next);
        }
        levels
    }

    /// Uploads all layers with their mip chains.
    pub fn upload(&self, ctx: &GpuContext) -> GrassTextures {
        let mips = self.size.ilog2() + 1;
        // create_texture_with_data wants layer-major order: layer 0 mips, layer 1 mips, …
        let mut data = Vec::new();
        let mut outlines = Vec::new();
        let allocated = crate::gpu::array_layers(self.layers.len() as u32);
        // Spare layers (see gpu::array_layers) repeat the last image; no clump uses them.
        for l in 0..allocated as usize {
            let chain = self.mip_chain(l.min(self.layers.len() - 1));
            if l < self.layers.len() {
                outlines.push(Outline::of_mips(&chain, self.size, TRIM_MAX_LOD));
            }
            for level in chain {
                data.extend_from_slice(&level);
            }
        }
        let gpu_outlines: Vec<[[f32; 4]; 4]> = outlines.iter().map(Outline::gpu).collect();
        let outline_buffer = ctx.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("sward clump image outlines"),
            contents: bytemuck::cast_slice(&gpu_outlines),
            usage: wgpu::BufferUsages::STORAGE,
        });
        let texture = ctx.device.create_texture_with_data(
            &ctx.queue,
            &wgpu::TextureDescriptor {
                label: Some("sward grass texture array"),
                size: wgpu::Extent3d {
                    width: self.size,
                    height: self.size,
                    depth_or_array_layers: allocated,
                },
                mip_level_count: mips,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Rgba8UnormSrgb,
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            },
            wgpu::util::TextureDataOrder::LayerMajor,
            &data,
        );
        let view = texture.create_view(&wgpu::TextureViewDescriptor {
            label: Some("sward grass texture array view"),
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..Default::default()
        });
        GrassTextures {
            texture,
            view,
            layers: self.layers.len() as u32,
            outlines,
            outline_buffer,
        }
    }
}

/// The clump images on the GPU.
pub struct GrassTextures {
    /// The 2D array texture.
    pub texture: wgpu::Texture,
    /// Its array view.
    pub view: wgpu::TextureView,
    /// Number of layers.
    pub layers: u32,
    /// The trimmed billboard of each layer.
    pub outlines: Vec<Outline>,
    /// `outlines` as the quad pass reads them (four `vec4` per layer).
    pub outline_buffer: wgpu::Buffer,
}
