//! What the host renders into: formats, sample count and depth convention,
//! checked against the device before any pipeline is made.

use crate::{Error, GpuContext, Result};

/// How the host's depth buffer maps distance to depth.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DepthConvention {
    /// 0 at the near plane, 1 at the far plane (or at infinity); nearer
    /// fragments pass with `Less`. Clear depth to 1.
    #[default]
    Standard,
    /// 1 at the near plane, 0 at the far plane (or at infinity); nearer
    /// fragments pass with `Greater`. Clear depth to 0. Better precision far away.
    ReverseZ,
}

impl DepthConvention {
    /// Whether near is 1.
    pub fn is_reverse(self) -> bool {
        self == DepthConvention::ReverseZ
    }

    /// The depth the host clears to (the far value).
    pub fn far_depth(self) -> f32 {
        match self {
            DepthConvention::Standard => 1.0,
            DepthConvention::ReverseZ => 0.0,
        }
    }
}

/// The host's render targets the grass is drawn into.
///
/// Projections with an infinite far plane work with either convention;
/// sward reads the planes from the host's matrices.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Targets {
    /// Colour format: any renderable float-output format, e.g.
    /// `Rgba8UnormSrgb`, `Bgra8UnormSrgb`, `Rgba8Unorm` (sRGB encoded by the
    /// grass shader) or `Rgba16Float` (linear radiance; tonemapping is the host's).
    pub color: wgpu::TextureFormat,
    /// Depth format: `Depth32Float`, `Depth24Plus`, `Depth24PlusStencil8`…
    pub depth: wgpu::TextureFormat,
    /// Samples per pixel, 1, 2, 4 or 8; alpha-to-coverage needs more than one.
    pub samples: u32,
    /// Standard or reverse-Z depth.
    pub depth_convention: DepthConvention,
}

impl Default for Targets {
    /// sward's own frame: `Rgba8UnormSrgb`, `Depth32Float`, 4x MSAA, standard depth.
    fn default() -> Self {
        Self {
            color: crate::render::targets::COLOR_FORMAT,
            depth: crate::render::targets::DEPTH_FORMAT,
            samples: 4,
            depth_convention: DepthConvention::Standard,
        }
    }
}

impl Targets {
    /// Whether the grass shader must encode sRGB itself: 8-bit unorm
    /// colour without the hardware's sRGB encoding.
    pub fn encodes_srgb(&self) -> bool {
        use wgpu::TextureFormat as F;
        matches!(self.color, F::Rgba8Unorm | F::Bgra8Unorm | F::Rgb10a2Unorm)
    }

    /// Checks the targets against the device (and its adapter, when the
    /// host gave one, for adapter-specific sample counts): each failure
    /// names the format and the count.
    pub fn validate(&self, ctx: &GpuContext) -> Result<()> {
        let features = ctx.device.features();
        let color = self.color;
        if color.is_depth_stencil_format() || color.is_compressed() {
            return Err(target(color, "colour", "not a colour format that can be rendered to"));
        }
        if !matches!(
            color.sample_type(None, Some(features)),
            Some(wgpu::TextureSampleType::Float { .. })
        ) {
            return Err(target(
                color,
                "colour",
                "the grass writes floats; integer targets are not supported",
            ));
        }
        let depth = self.depth;
        if !(depth.is_depth_stencil_format() && depth.has_depth_aspect()) {
            return Err(target(depth, "depth", "not a depth format"));
        }
        if ![1, 2, 4, 8].contains(&self.samples) {
            return Err(Error::invalid(
                "sample count",
                format!("{} samples (use 1, 2, 4 or 8)", self.samples),
            ));
        }
        for (format, role) in [(color, "colour"), (depth, "depth")] {
            let f = self.format_features(ctx, format);
            if !f.allowed_usages.contains(wgpu::TextureUsages::RENDER_ATTACHMENT) {
                return Err(target(format, role, "the device cannot render to it"));
            }
            if !f.flags.sample_count_supported(self.samples) {
                let supported = [1, 2, 4, 8, 16]
                    .into_iter()
                    .filter(|&n| f.flags.sample_count_supported(n))
                    .collect();
                return Err(Error::UnsupportedSampleCount {
                    requested: self.samples,
                    supported,
                    format,
                    adapter: ctx.adapter_info.name.clone(),
                });
            }
        }
        Ok(())
    }

    /// What the device allows for `format`: the adapter's features when it
    /// has them and the device enabled them, else WebGPU's guarantees.
    fn format_features(&self, ctx: &GpuContext, format: wgpu::TextureFormat) -> wgpu::TextureFormatFeatures {
        let features = ctx.device.features();
        match &ctx.adapter {
            Some(a) if features.contains(wgpu::Features::TEXTURE_ADAPTER_SPECIFIC_FORMAT_FEATURES) => {
                a.get_texture_format_features(format)
            }
            _ => format.guaranteed_format_features(features),
        }
    }

    /// Checks a depth view the host hands to the occlusion culling.
    pub fn check_depth_view(&self, view: &wgpu::TextureView) -> Result<()> {
        let t = view.texture();
        let fail = |reason: String| Err(target(t.format(), "depth view", reason));
        if t.format() != self.depth {
            return fail(format!("the layer was made for {:?}", self.depth));
        }
        if t.sample_count() != self.samples {
            return fail(format!(
                "{} samples, the layer was made for {}",
                t.sample_count(),
                self.samples
            ));
        }
        if !t.usage().contains(wgpu::TextureUsages::TEXTURE_BINDING) {
            return fail("the depth texture needs TEXTURE_BINDING usage for the occlusion culling".into());
        }
        Ok(())
    }
}

fn target(format: wgpu::TextureFormat, role: &'static str, reason: impl Into<String>) -> Error {
    Error::UnsupportedTarget {
        format,
        role,
        reason: reason.into(),
    }
}
