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
        let (group, bind_group) = common::frame_group(device, "sward sky", wgpu::ShaderStages::FRAGMENT, frame);
        let layout = common::single_group_layout(device, "sward sky pipeline layout", &group.layout);
        let state = TargetState {
            depth: false,
            ..TargetState::opaque(samples)
        };
        let pipeline = common::render_pipeline(device, "sward sky pipeline", &crate::shaders::SKY, &layout, &[], state);
        Self { pipeline, bind_group }
    }

    /// Draws the full-screen sky where depth is still clear; depth is not written.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>) {
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.draw(0..3, 0..1);
    }
}
