//! Group 1 of every lit pass: the lighting volumes and their sampler.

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
}

/// What the frame uniform says of bound volumes.
#[derive(Clone, Copy, Debug)]
struct VolumeFields {
    min: glam::Vec3,
    size: glam::Vec3,
    self_occlusion: f32,
    translucency: f32,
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
            ],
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
        let placeholder = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("sward lighting placeholder volume"),
            size: wgpu::Extent3d {
                width: 1,
                height: 1,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D3,
            format: wgpu::TextureFormat::Rgba16Float,
            usage: wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let view = placeholder.create_view(&Default::default());
        let group = Self::make(device, &layout, &sampler, [&view, &view, &view, &view]);
        Self {
            layout,
            group,
            sampler,
            volumes: None,
        }
    }

    fn make(
        device: &wgpu::Device,
        layout: &GroupLayout,
        sampler: &wgpu::Sampler,
        views: [&wgpu::TextureView; 4],
    ) -> wgpu::BindGroup {
        let mut resources: Vec<wgpu::BindingResource> =
            views.iter().map(|v| wgpu::BindingResource::TextureView(v)).collect();
        resources.push(wgpu::BindingResource::Sampler(sampler));
        layout.group(device, &resources)
    }

    /// Binds baked volumes.
    pub fn set(&mut self, device: &wgpu::Device, volumes: &LightingVolumes) {
        let v = &volumes.views;
        self.group = Self::make(device, &self.layout, &self.sampler, [&v[0], &v[1], &v[2], &v[3]]);
        self.volumes = Some(VolumeFields {
            min: volumes.min,
            size: volumes.size,
            self_occlusion: volumes.self_occlusion,
            translucency: volumes.translucency,
        });
    }

    /// Writes the bound volumes' placement and strengths into `uniform`
    /// (nothing with the placeholders: the constant ambient lights).
    pub fn fill_uniform(&self, uniform: &mut crate::render::FrameUniform) {
        if let Some(l) = self.volumes {
            uniform.volume_min = l.min.extend(0.0).to_array();
            uniform.volume_inv_size = l.size.recip().extend(0.0).to_array();
            uniform.volumes_on = 1.0;
            uniform.self_occlusion = l.self_occlusion;
            uniform.translucency = l.translucency;
        }
    }
}
