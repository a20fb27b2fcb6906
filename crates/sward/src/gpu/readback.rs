//! Copies GPU buffers and textures back to the CPU (tests, PNG output).

use crate::{Error, GpuContext, Result};

/// Maps `buffer` (which must have `MAP_READ`) and returns its bytes.
pub fn map_read(ctx: &GpuContext, buffer: &wgpu::Buffer) -> Result<Vec<u8>> {
    let slice = buffer.slice(..);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    ctx.wait_idle()?;
    let gpu_err = |m: String| Error::Gpu {
        during: "buffer readback".into(),
        message: m,
    };
    rx.recv()
        .map_err(|e| gpu_err(e.to_string()))?
        .map_err(|e| gpu_err(e.to_string()))?;
    let bytes = slice.get_mapped_range().map_err(|e| gpu_err(e.to_string()))?.to_vec();
    buffer.unmap();
    Ok(bytes)
}

/// Copies `size` bytes of a storage buffer (which must have `COPY_SRC`) to the CPU.
pub fn read_buffer(ctx: &GpuContext, src: &wgpu::Buffer, size: u64) -> Result<Vec<u8>> {
    let staging = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("sward readback staging"),
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut enc = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("sward readback"),
    });
    enc.copy_buffer_to_buffer(src, 0, &staging, 0, size);
    ctx.queue.submit([enc.finish()]);
    map_read(ctx, &staging)
}

/// Reads a tightly packed slice of `T` back from a storage buffer.
pub fn read_pod<T: bytemuck::Pod>(ctx: &GpuContext, src: &wgpu::Buffer, count: usize) -> Result<Vec<T>> {
    let bytes = read_buffer(ctx, src, (count * std::mem::size_of::<T>()) as u64)?;
    Ok(bytemuck::pod_collect_to_vec(&bytes))
}

/// Rows of a texture copy are padded to 256 bytes; this is the padded row size.
pub fn padded_row_bytes(width: u32, bytes_per_pixel: u32) -> u32 {
    let unpadded = width * bytes_per_pixel;
    let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    unpadded.div_ceil(align) * align
}

/// Reads an RGBA8 2D texture (single sample, `COPY_SRC`) into tightly packed rows.
pub fn read_rgba8(ctx: &GpuContext, texture: &wgpu::Texture) -> Result<Vec<u8>> {
    read_texture_level(ctx, texture, 0, wgpu::TextureAspect::All, 4)
}

/// Reads a 32-bit float texture's mip `level` (`R32Float`, or the depth
/// aspect of `Depth32Float`) into tightly packed rows.
pub fn read_f32_level(ctx: &GpuContext, texture: &wgpu::Texture, level: u32) -> Result<Vec<f32>> {
    let aspect = if texture.format().has_depth_aspect() {
        wgpu::TextureAspect::DepthOnly
    } else {
        wgpu::TextureAspect::All
    };
    let bytes = read_texture_level(ctx, texture, level, aspect, 4)?;
    Ok(bytemuck::pod_collect_to_vec(&bytes))
}

/// Copies mip `level` of a single-sample 2D texture (`COPY_SRC`) to the CPU
/// through a staging buffer with 256-byte row padding; returns tight rows.
pub fn read_texture_level(
    ctx: &GpuContext,
    texture: &wgpu::Texture,
    level: u32,
    aspect: wgpu::TextureAspect,
    bytes_per_pixel: u32,
) -> Result<Vec<u8>> {
    read_texture_region(ctx, texture, level, aspect, bytes_per_pixel, 0..1)
}

/// Layers (array layers, or depth slices of a 3D texture) `layers` of
/// mip `level` of a single-sample texture (`COPY_SRC`), as tight rows,
/// layer after layer.
pub fn read_texture_region(
    ctx: &GpuContext,
    texture: &wgpu::Texture,
    level: u32,
    aspect: wgpu::TextureAspect,
    bytes_per_pixel: u32,
    layers: std::ops::Range<u32>,
) -> Result<Vec<u8>> {
    let (w, h) = ((texture.width() >> level).max(1), (texture.height() >> level).max(1));
    let row = padded_row_bytes(w, bytes_per_pixel);
    let depth = layers.len() as u32;
    let staging = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("sward texture readback staging"),
        size: row as u64 * h as u64 * depth as u64,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut enc = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("sward texture readback"),
    });
    enc.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: level,
            origin: wgpu::Origin3d {
                x: 0,
                y: 0,
                z: layers.start,
            },
            aspect,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &staging,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row),
                rows_per_image: Some(h),
            },
        },
        wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: depth,
        },
    );
    ctx.queue.submit([enc.finish()]);
    let padded = map_read(ctx, &staging)?;
    let tight = (w * bytes_per_pixel) as usize;
    let mut out = Vec::with_capacity(tight * (h * depth) as usize);
    for r in padded.chunks_exact(row as usize) {
        out.extend_from_slice(&r[..tight]);
    }
    Ok(out)
}
