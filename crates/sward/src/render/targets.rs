//! Offscreen frame targets: multisampled colour and depth, resolved colour.

use crate::{Error, GpuContext, Result};

/// Colour format of the frame (sRGB, so PNGs come out as displayed).
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
/// Depth format.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The textures one frame renders into.
pub struct FrameTargets {
    /// Multisampled colour (`None` without MSAA: then `resolved` is drawn directly).
    pub msaa_color: Option<wgpu::TextureView>,
    /// Single-sample colour, readable (`COPY_SRC`) and sampleable
    /// (`TEXTURE_BINDING`, so a viewer can draw it to its window).
    pub resolved: wgpu::Texture,
    /// View of `resolved`.
    pub resolved_view: wgpu::TextureView,
    /// Depth, with the MSAA sample count (also read by the depth pyramid).
    pub depth: wgpu::TextureView,
    /// The depth texture.
    pub depth_texture: wgpu::Texture,
    /// Samples per pixel.
    pub samples: u32,
    /// Whether `depth` can be sampled (the depth pyramid reads it). Not for
    /// multisampled depth on wgpu's GL backend: a sampleable one there
    /// leaves the frame black.
    pub depth_sampleable: bool,
}

/// Sample counts the adapter supports for both frame formats.
pub fn supported_sample_counts(ctx: &GpuContext) -> Option<Vec<u32>> {
    if !ctx
        .device
        .features()
        .contains(wgpu::Features::TEXTURE_ADAPTER_SPECIFIC_FORMAT_FEATURES)
    {
        // Without the feature the device allows what WebGPU guarantees.
        return Some(vec![1, 4]);
    }
    let adapter = ctx.adapter.as_ref()?;
    let c = adapter.get_texture_format_features(COLOR_FORMAT).flags;
    let d = adapter.get_texture_format_features(DEPTH_FORMAT).flags;
    Some(
        [1, 2, 4, 8, 16]
            .into_iter()
            .filter(|&n| c.sample_count_supported(n) && d.sample_count_supported(n))
            .collect(),
    )
}

/// Checks that `samples` is 1, 2, 4 or 8 and supported by the adapter.
pub fn check_sample_count(ctx: &GpuContext, samples: u32) -> Result<()> {
    if ![1, 2, 4, 8].contains(&samples) {
        return Err(Error::invalid("msaa", format!("{samples} samples (use 1, 2, 4 or 8)")));
    }
    if let Some(supported) = supported_sample_counts(ctx) {
        if !supported.contains(&samples) {
            return Err(Error::UnsupportedSampleCount {
                requested: samples,
                supported,
                format: COLOR_FORMAT,
                adapter: ctx.adapter_info.name.clone(),
            });
        }
    }
    Ok(())
}

/// Checks a frame size against the device's largest 2D texture.
pub fn check_frame_size(ctx: &GpuContext, width: u32, height: u32) -> Result<()> {
    let max = ctx.device.limits().max_texture_dimension_2d;
    if width == 0 || height == 0 || width > max || height > max {
        return Err(Error::TooLarge {
            what: "the frame".into(),
            requested: format!("{width} x {height} px"),
            limit: format!("1..={max} px per side"),
        });
    }
    Ok(())
}

impl FrameTargets {
    /// Targets of `width` x `height` with `samples` per pixel.
    pub fn new(ctx: &GpuContext, width: u32, height: u32, samples: u32) -> Result<Self> {
        check_sample_count(ctx, samples)?;
        check_frame_size(ctx, width, height)?;
        let size = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let make = |label, format, sample_count, usage| {
            ctx.device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size,
                mip_level_count: 1,
                sample_count,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let attach = wgpu::TextureUsages::RENDER_ATTACHMENT;
        let bytes = width as u64 * height as u64 * 4 * (1 + 2 * samples as u64 - (samples == 1) as u64);
        let what = format!("the {width} x {height} frame targets at {samples}x MSAA");
        let sampleable = samples == 1 || ctx.adapter_info.backend != wgpu::Backend::Gl;
        ctx.allocate(&what, bytes, || Self::create(make, attach, samples, sampleable))
    }

    fn create(
        make: impl Fn(&'static str, wgpu::TextureFormat, u32, wgpu::TextureUsages) -> wgpu::Texture,
        attach: wgpu::TextureUsages,
        samples: u32,
        depth_sampleable: bool,
    ) -> Self {
        let resolved = make(
            "sward frame colour",
            COLOR_FORMAT,
            1,
            attach | wgpu::TextureUsages::COPY_SRC | wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let msaa_color = (samples > 1)
            .then(|| make("sward frame colour (MSAA)", COLOR_FORMAT, samples, attach).create_view(&Default::default()));
        // Sampled by the depth pyramid; copied out by tests (single sample).
        let mut depth_usage = attach;
        if depth_sampleable {
            depth_usage |= wgpu::TextureUsages::TEXTURE_BINDING;
        }
        if samples == 1 {
            depth_usage |= wgpu::TextureUsages::COPY_SRC;
        }
        let depth_texture = make("sward frame depth", DEPTH_FORMAT, samples, depth_usage);
        let depth = depth_texture.create_view(&Default::default());
        Self {
            msaa_color,
            resolved_view: resolved.create_view(&Default::default()),
            resolved,
            depth,
            depth_texture,
            samples,
            depth_sampleable,
        }
    }

    /// Colour attachment: the MSAA target (resolved into `resolved` when
    /// `resolve` is set), or `resolved` itself without MSAA.
    pub fn color_attachment(
        &self,
        load: wgpu::LoadOp<wgpu::Color>,
        resolve: bool,
    ) -> wgpu::RenderPassColorAttachment<'_> {
        let (view, resolve_target) = match &self.msaa_color {
            Some(msaa) => (msaa, resolve.then_some(&self.resolved_view)),
            None => (&self.resolved_view, None),
        };
        wgpu::RenderPassColorAttachment {
            view,
            depth_slice: None,
            resolve_target,
            ops: wgpu::Operations {
                load,
                store: wgpu::StoreOp::Store,
            },
        }
    }

    /// Depth attachment.
    pub fn depth_attachment(&self, load: wgpu::LoadOp<f32>) -> wgpu::RenderPassDepthStencilAttachment<'_> {
        wgpu::RenderPassDepthStencilAttachment {
            view: &self.depth,
            depth_ops: Some(wgpu::Operations {
                load,
                store: wgpu::StoreOp::Store,
            }),
            stencil_ops: None,
        }
    }
}
