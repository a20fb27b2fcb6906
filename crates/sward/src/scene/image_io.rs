//! PNG reading and writing for maps, heightfields, textures and frames.

use crate::{Error, Result};
use std::path::Path;

/// A decoded image with channels normalised to [0, 1].
#[derive(Clone, Debug)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Channels per pixel (1 gray, 2 gray+alpha, 3 RGB, 4 RGBA).
    pub channels: u32,
    /// Row-major samples, `channels` per pixel.
    pub data: Vec<f32>,
}

impl Image {
    /// Sample `c` of pixel (x, y), replicating gray into RGB and reading
    /// a missing alpha as 1.
    pub fn channel(&self, x: u32, y: u32, c: u32) -> f32 {
        let base = ((y * self.width + x) * self.channels) as usize;
        match (self.channels, c) {
            (1 | 2, 0..=2) => self.data[base],
            (2, 3) => self.data[base + 1],
            (1 | 3, 3) => 1.0,
            (_, c) => self.data[base + c as usize],
        }
    }

    /// Luminance of pixel (x, y) (Rec. 709 weights for colour images).
    pub fn gray(&self, x: u32, y: u32) -> f32 {
        if self.channels <= 2 {
            return self.channel(x, y, 0);
        }
        0.2126 * self.channel(x, y, 0) + 0.7152 * self.channel(x, y, 1) + 0.0722 * self.channel(x, y, 2)
    }

    /// Nearest-neighbour lookup at normalised coordinates `u, v` in [0, 1].
    pub fn nearest(&self, u: f32, v: f32) -> (u32, u32) {
        let x = ((u * self.width as f32) as u32).min(self.width - 1);
        let y = ((v * self.height as f32) as u32).min(self.height - 1);
        (x, y)
    }
}

/// The largest image side sward decodes, in pixels.
pub const MAX_IMAGE_SIDE: u32 = 16384;
/// The most pixels sward decodes from one image (8192 x 4096): each sample
/// becomes an `f32`, so an RGBA image this large takes 512 MiB.
pub const MAX_IMAGE_PIXELS: u64 = 8192 * 4096;

/// Reads an 8- or 16-bit PNG (gray, gray+alpha, RGB, RGBA or palette).
pub fn read_png(path: &Path) -> Result<Image> {
    let bytes = std::fs::read(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        reason: source,
    })?;
    decode_png(&bytes, path)
}

/// Decodes PNG bytes; `path` names the input in errors. The header's size is
/// checked against [`MAX_IMAGE_SIDE`] and [`MAX_IMAGE_PIXELS`] before any
/// pixel buffer is allocated, so a tiny file that claims a huge image is an
/// error, not an allocation failure.
pub fn decode_png(bytes: &[u8], path: &Path) -> Result<Image> {
    decode_png_with_depth(bytes, path).map(|(image, _)| image)
}

/// Reads a PNG as [`read_png`] does, with its bits per sample (8 or 16).
pub fn read_png_with_depth(path: &Path) -> Result<(Image, u8)> {
    let bytes = std::fs::read(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        reason: source,
    })?;
    decode_png_with_depth(&bytes, path)
}

fn decode_png_with_depth(bytes: &[u8], path: &Path) -> Result<(Image, u8)> {
    let bad = |reason: String| Error::Image {
        path: path.to_path_buf(),
        reason,
    };
    let limits = png::Limits {
        bytes: (MAX_IMAGE_PIXELS * 8) as usize,
    };
    let mut decoder = png::Decoder::new_with_limits(std::io::Cursor::new(bytes), limits);
    decoder.set_transformations(png::Transformations::EXPAND);
    let header = decoder
        .read_header_info()
        .map_err(|e| bad(format!("not a readable PNG: {e}")))?;
    let (width, height) = (header.width, header.height);
    check_image_size(width, height).map_err(bad)?;
    let mut reader = decoder
        .read_info()
        .map_err(|e| bad(format!("not a readable PNG: {e}")))?;
    // The png crate takes PLTE as it comes and its palette expansion panics
    // on a length that is not whole RGB entries (found by fuzzing).
    if let Some(palette) = reader.info().palette.as_deref() {
        if palette.is_empty() || !palette.len().is_multiple_of(3) || palette.len() > 3 * 256 {
            return Err(bad(format!(
                "not a readable PNG: its PLTE chunk has {} bytes, not 1 to 256 RGB entries",
                palette.len()
            )));
        }
    }
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| bad("not a readable PNG: its frame size overflows".into()))?;
    let mut buf = vec![0; size];
    let info = reader
        .next_frame(&mut buf)
        .map_err(|e| bad(format!("corrupt PNG data: {e}")))?;
    let channels = info.color_type.samples() as u32;
    let bytes = &buf[..info.buffer_size()];
    let data = match info.bit_depth {
        png::BitDepth::Eight => bytes.iter().map(|&b| b as f32 / 255.0).collect(),
        png::BitDepth::Sixteen => bytes
            .chunks_exact(2)
            .map(|c| u16::from_be_bytes([c[0], c[1]]) as f32 / 65535.0)
            .collect(),
        d => return Err(bad(format!("unsupported bit depth {d:?} (use 8 or 16 bits)"))),
    };
    let depth = if info.bit_depth == png::BitDepth::Sixteen {
        16
    } else {
        8
    };
    Ok((
        Image {
            width,
            height,
            channels,
            data,
        },
        depth,
    ))
}

/// The size check every image decoder applies before it allocates.
pub(crate) fn check_image_size(width: u32, height: u32) -> std::result::Result<(), String> {
    if width == 0 || height == 0 {
        return Err(format!("image has zero size ({width}x{height})"));
    }
    if width > MAX_IMAGE_SIDE || height > MAX_IMAGE_SIDE || width as u64 * height as u64 > MAX_IMAGE_PIXELS {
        return Err(format!(
            "{width}x{height} pixels is larger than sward reads (at most {MAX_IMAGE_SIDE} per side and {MAX_IMAGE_PIXELS} pixels)"
        ));
    }
    Ok(())
}

/// Writes tightly packed RGBA8 pixels as a PNG.
pub fn write_png_rgba(path: &Path, width: u32, height: u32, rgba: &[u8]) -> Result<()> {
    write_png(path, (width, height), png::ColorType::Rgba, png::BitDepth::Eight, rgba)
}

/// Writes 16-bit grayscale samples as a PNG (edit maps: exact round trip).
pub fn write_png_gray16(path: &Path, width: u32, height: u32, gray: &[u16]) -> Result<()> {
    let bytes: Vec<u8> = gray.iter().flat_map(|g| g.to_be_bytes()).collect();
    write_png(
        path,
        (width, height),
        png::ColorType::Grayscale,
        png::BitDepth::Sixteen,
        &bytes,
    )
}

fn write_png(
    path: &Path,
    (width, height): (u32, u32),
    color: png::ColorType,
    depth: png::BitDepth,
    data: &[u8],
) -> Result<()> {
    let io = |source| Error::Write {
        path: path.to_path_buf(),
        reason: source,
    };
    if let Some(dir) = path.parent() {
        if !dir.as_os_str().is_empty() {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
    }
    let file = std::fs::File::create(path).map_err(io)?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), width, height);
    enc.set_color(color);
    enc.set_depth(depth);
    let to_err = |e: png::EncodingError| Error::Image {
        path: path.to_path_buf(),
        reason: format!("cannot write PNG: {e}"),
    };
    let mut w = enc.write_header().map_err(to_err)?;
    w.write_image_data(data).map_err(to_err)?;
    w.finish().map_err(to_err)
}

/// Writes 8-bit grayscale samples as a PNG (maps, for docs and tests).
pub fn write_png_gray(path: &Path, width: u32, height: u32, gray: &[u8]) -> Result<()> {
    write_png(
        path,
        (width, height),
        png::ColorType::Grayscale,
        png::BitDepth::Eight,
        gray,
    )
}

/// Writes RGBA8 frames as an animated PNG (APNG) at `fps`, looping forever.
pub fn write_apng(path: &Path, width: u32, height: u32, frames: &[Vec<u8>], fps: u16) -> Result<()> {
    let io = |source| Error::Write {
        path: path.to_path_buf(),
        reason: source,
    };
    let to_err = |e: png::EncodingError| Error::Image {
        path: path.to_path_buf(),
        reason: format!("cannot write APNG: {e}"),
    };
    if frames.is_empty() {
        return Err(Error::invalid("animation", "no frames to write"));
    }
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    let file = std::fs::File::create(path).map_err(io)?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), width, height);
    enc.set_color(png::ColorType::Rgba);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_animated(frames.len() as u32, 0).map_err(to_err)?;
    enc.set_frame_delay(1, fps.max(1)).map_err(to_err)?;
    let mut w = enc.write_header().map_err(to_err)?;
    for f in frames {
        w.write_image_data(f).map_err(to_err)?;
    }
    w.finish().map_err(to_err)
}

/// Checks, before any long work, that a file can be written at `path`:
/// not a folder, its folder exists or can be made, and the file can be
/// created. Leaves no file behind that was not there.
pub fn check_writable(path: &Path) -> Result<()> {
    let err = |source| Error::Write {
        path: path.to_path_buf(),
        reason: source,
    };
    if path.is_dir() {
        return Err(err(std::io::Error::new(
            std::io::ErrorKind::IsADirectory,
            "is a folder, not a file name",
        )));
    }
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(err)?;
    }
    let existed = path.exists();
    std::fs::OpenOptions::new()
        .append(true)
        .create(true)
        .open(path)
        .map_err(err)?;
    if !existed {
        let _ = std::fs::remove_file(path);
    }
    Ok(())
}

/// Halves an RGBA8 image `factor` times (box filter), for small previews.
pub fn downsample_rgba(rgba: &[u8], width: u32, height: u32, factor: u32) -> (Vec<u8>, u32, u32) {
    let f = factor.max(1);
    let (w, h) = (width / f, height / f);
    let mut out = vec![0u8; (w * h * 4) as usize];
    for y in 0..h {
        for x in 0..w {
            for c in 0..4 {
                let mut sum = 0u32;
                for dy in 0..f {
                    for dx in 0..f {
                        sum += rgba[(((y * f + dy) * width + x * f + dx) * 4 + c) as usize] as u32;
                    }
                }
                out[((y * w + x) * 4 + c) as usize] = (sum / (f * f)) as u8;
            }
        }
    }
    (out, w, h)
}
