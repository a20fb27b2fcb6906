//! Group 1 of every lit pass: the lighting volumes and their sampler, the
//! sun shadow map and its comparison sampler.

use crate::gpu::layout::{GroupLayout, Slot};
use crate::lighting::LightingVolumes;

/// Bind group layout and group of the lighting volumes, and the frame
/// uniform's lighting fields that go with them.
pub struct LightBindings {
    /// Layout (4 x 3D texture, 1 filtering sampler).
    pub layout: GroupLayout,
    /// The current group (1^3 placeholders until volumes are set).
    pub group: wgpu::BindGroup,
    sampler: wgpu::Sampler,
    /// Placement and strengths of the bound volumes (`None`: placeholders).
    volumes: Option<VolumeFields>,
    volume_views: [wgpu::TextureView; 4],
    shadow_view: wgpu::TextureView,
    shadow_sampler: wgpu::Sampler,
    /// This frame's shadow fields (`None`: no shadow map bound).
    shadow: Option<crate::render::shadow::ShadowFrame>,
}

/// What the frame uniform says of bound volumes.
#[derive(Clone, Copy, Debug)]
struct VolumeFields {
    min: glam::Vec3,
    size: glam::Vec3,
    self_occlusion: f32,
    translucency: f32,
    environment: crate::lighting::sh::ShRgb,
    ambient: crate::lighting::AmbientModel,
    sky_centre: [f32; 4],
}

impl LightBindings {
    /// Layout and a placeholder group.
    pub fn new(device: &wgpu::Device) -> Self {
        let volume = Slot::float_texture(wgpu::TextureViewDimension::D3);
        let layout = GroupLayout::new(
            device,
            "sward lighting",
            wgpu::ShaderStages::VERTEX_FRAGMENT,
            &[
                volume,
                volume,
                volume,
                volume,
                Slot::Sampler(wgpu::SamplerBindingType::Filtering),
                Slot::Texture {
                    sample_type: wgpu::TextureSampleType::Depth,
                    dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                Slot::Sampler(wgpu::SamplerBindingType::Comparison),
            ],
        );
        let shadow_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("sward shadow comparison sampler"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            compare: Some(wgpu::CompareFunction::LessEqual),
            ..Default::default()
        });
        let shadow_view = placeholder(
            device,
            "sward shadow placeholder",
            wgpu::TextureDimension::D2,
            crate::render::shadow::SHADOW_FORMAT,
        );
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("sward lighting volume sampler"),
            address_mode_u: wgpu::AddressMode::ClampToEdge,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            address_mode_w: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let view = placeholder(
            device,
            "sward lighting placeholder volume",
            wgpu::TextureDimension::D3,
            wgpu::TextureFormat::Rgba16Float,
        );
        let volume_views = [view.clone(), view.clone(), view.clone(), view];
        let group = make(device, &layout, &sampler, &volume_views, &shadow_view, &shadow_sampler);
        Self {
            layout,
            group,
            sampler,
            volumes: None,
            volume_views,
            shadow_view,
            shadow_sampler,
            shadow: None,
        }
    }

    fn rebuild(&mut self, device: &wgpu::Device) {
        let s = &*self;
        self.group = make(
            device,
            &s.layout,
            &s.sampler,
            &s.volume_views,
            &s.shadow_view,
            &s.shadow_sampler,
        );
    }

    /// Binds the sun shadow map (its fields come each frame, [`LightBindings::set_shadow_frame`]).
    pub fn set_shadow_map(&mut self, device: &wgpu::Device, view: &wgpu::TextureView) {
        self.shadow_view = view.clone();
        self.rebuild(device);
    }

    /// This frame's shadow-map fields, written by [`LightBindings::fill_uniform`].
    pub fn set_shadow_frame(&mut self, frame: Option<crate::render::shadow::ShadowFrame>) {
        self.shadow = frame;
    }

    /// Binds baked volumes.
    pub fn set(&mut self, device: &wgpu::Device, volumes: &LightingVolumes) {
        self.volume_views = volumes.views.clone();
        self.rebuild(device);
        self.volumes = Some(VolumeFields {
            min: volumes.min,
            size: volumes.size,
            self_occlusion: volumes.self_occlusion,
            translucency: volumes.translucency,
            environment: volumes.environment,
            ambient: volumes.ambient,
            sky_centre: volumes.sky_centre,
        });
    }

    /// Writes the bound volumes' placement and strengths into `uniform`
    /// (nothing with the placeholders: the constant ambient lights).
    pub fn fill_uniform(&self, uniform: &mut crate::render::FrameUniform) {
        uniform.set_shadow(self.shadow.as_ref());
        if let Some(l) = self.volumes {
            uniform.volume_min = l.min.extend(0.0).to_array();
            uniform.volume_inv_size = l.size.recip().extend(0.0).to_array();
            uniform.volumes_on = 1.0;
            uniform.self_occlusion = l.self_occlusion;
            uniform.translucency = l.translucency;
            uniform.ambient_model = (l.ambient == crate::lighting::AmbientModel::OcclusionTimesEnvironment) as u32;
            // Per channel the four coefficients [Y00, Y1x, Y1y, Y1z].
            uniform.environment_sh = std::array::from_fn(|ch| l.environment.coeffs.map(|c| c[ch]));
            uniform.sky_centre = l.sky_centre;
        }
    }
}

fn make(
    device: &wgpu::Device,
    layout: &GroupLayout,
    sampler: &wgpu::Sampler,
    volumes: &[wgpu::TextureView; 4],
    shadow: &wgpu::TextureView,
    shadow_sampler: &wgpu::Sampler,
) -> wgpu::BindGroup {
    let mut resources: Vec<wgpu::BindingResource> = volumes.iter().map(wgpu::BindingResource::TextureView).collect();
    resources.push(wgpu::BindingResource::Sampler(sampler));
    resources.push(wgpu::BindingResource::TextureView(shadow));
    resources.push(wgpu::BindingResource::Sampler(shadow_sampler));
    layout.group(device, &resources)
}

/// A 1x1(x1) texture's view bound until the real one is set.
fn placeholder(
    device: &wgpu::Device,
    label: &str,
    dimension: wgpu::TextureDimension,
    format: wgpu::TextureFormat,
) -> wgpu::TextureView {
    device
        .create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d {
                width: 1,
                height: 1,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension,
            format,
            usage: wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        })
        .create_view(&Default::default())
}
