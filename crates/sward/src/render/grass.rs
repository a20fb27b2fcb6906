//! Paper §6: the undeformed clumps as instanced quads, pulled from the clump
//! buffer: one draw per contiguous range of visible tiles (the paper's
//! culling), or one indirect draw of the GPU-culled instance list.

use crate::render::common::{self, GroupLayout, Slot, TargetState};
use crate::render::textures::GrassTextures;
use std::ops::Range;

/// Trilinear, clamped sampler of the clump textures. No anisotropy: it
/// costs lavapipe more than the rest of the frame and grass hides its lack.
pub fn grass_sampler(device: &wgpu::Device) -> wgpu::Sampler {
    device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("sward grass sampler"),
        address_mode_u: wgpu::AddressMode::ClampToEdge,
        address_mode_v: wgpu::AddressMode::ClampToEdge,
        mag_filter: wgpu::FilterMode::Linear,
        min_filter: wgpu::FilterMode::Linear,
        mipmap_filter: wgpu::MipmapFilterMode::Linear,
        ..Default::default()
    })
}

/// Slots 0-3 of both grass passes (`grass.wgsl`, `refined.wgsl`): frame,
/// clumps, clump textures, sampler.
pub fn grass_slots() -> Vec<Slot> {
    vec![
        common::frame_slot(),
        Slot::storage::<crate::Clump>(true),
        Slot::float_texture(wgpu::TextureViewDimension::D2Array),
        Slot::Sampler(wgpu::SamplerBindingType::Filtering),
    ]
}

/// Resources 0-3 matching [`grass_slots`].
pub fn grass_resources<'a>(
    frame: &'a wgpu::Buffer,
    clumps: &'a wgpu::Buffer,
    textures: &'a GrassTextures,
    sampler: &'a wgpu::Sampler,
) -> Vec<wgpu::BindingResource<'a>> {
    vec![
        frame.as_entire_binding(),
        clumps.as_entire_binding(),
        wgpu::BindingResource::TextureView(&textures.view),
        wgpu::BindingResource::Sampler(sampler),
    ]
}

/// Pipeline and bind group of the quad pass.
pub struct GrassPass {
    pipeline: wgpu::RenderPipeline,
    bind_group: wgpu::BindGroup,
}

impl GrassPass {
    /// Builds the pass. `state.alpha_to_coverage` selects §6.2's
    /// alpha-to-coverage; without it the fragment stage alpha-tests at one
    /// half. It must match the `flags.x` of the frame uniform. `visible` is
    /// the GPU-culled instance list (read when `cull.x` of the frame is 1).
    pub fn new(
        device: &wgpu::Device,
        frame: &wgpu::Buffer,
        clumps: &wgpu::Buffer,
        textures: &GrassTextures,
        visible: &wgpu::Buffer,
        lighting: &wgpu::BindGroupLayout,
        state: TargetState,
    ) -> Self {
        let mut slots = grass_slots();
        slots.push(Slot::storage::<u32>(true));
        let group = GroupLayout::new(device, "sward grass", wgpu::ShaderStages::VERTEX_FRAGMENT, &slots);
        let layout = common::lit_layout(device, "sward grass pipeline layout", &group, lighting);
        let pipeline = common::render_pipeline(
            device,
            "sward grass pipeline",
            &crate::shaders::GRASS,
            &layout,
            &[],
            state,
        );
        let sampler = grass_sampler(device);
        let mut resources = grass_resources(frame, clumps, textures, &sampler);
        resources.push(visible.as_entire_binding());
        let bind_group = group.group(device, &resources);
        Self { pipeline, bind_group }
    }

    /// Draws the clumps of `ranges` (clump index ranges) as quads: six
    /// vertices per quad of an instance (`quads` crossed quads), the
    /// instance index being the clump index.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, lighting: &wgpu::BindGroup, ranges: &[Range<u32>], quads: u32) {
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.set_bind_group(1, lighting, &[]);
        for r in ranges {
            pass.draw(0..6 * quads, r.clone());
        }
    }

    /// Draws the GPU-culled instance list: `args` from the cull kernel.
    pub fn draw_indirect(&self, pass: &mut wgpu::RenderPass<'_>, lighting: &wgpu::BindGroup, args: &wgpu::Buffer) {
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.set_bind_group(1, lighting, &[]);
        pass.draw_indirect(args, 0);
    }
}
