//! The sky background pass.

use crate::render::common::{self, TargetState};

/// Pipeline and bind group of the sky.
pub struct SkyPass {
    pipeline: wgpu::RenderPipeline,
    bind_group: wgpu::BindGroup,
}

impl SkyPass {
    /// Builds the pass reading `frame` (the frame uniform).
    pub fn new(device: &wgpu::Device, frame: &wgpu::Buffer, samples: u32) -> Self {
        let group = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("sward sky bind group layout"),
            entries: &[common::frame_entry(wgpu::ShaderStages::FRAGMENT)],
        });
        let layout = common::single_group_layout(device, "sward sky pipeline layout", &group);
        let state = TargetState {
            depth: false,
            ..TargetState::opaque(samples)
        };
        let pipeline = common::render_pipeline(device, "sward sky pipeline", &crate::shaders::SKY, &layout, &[], state);
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("sward sky bind group"),
            layout: &group,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: frame.as_entire_binding(),
            }],
        });
        Self { pipeline, bind_group }
    }

    /// Draws the full-screen sky where depth is still clear; depth is not written.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>) {
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.draw(0..3, 0..1);
    }
}
