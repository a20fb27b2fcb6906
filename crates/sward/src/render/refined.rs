//! Paper §6: deformed clumps drawn with their refined meshes, one instance
//! per pool slot up to the pool's high-water mark (an indirect draw whose
//! instance count the collision pass maintains on the GPU).

use crate::gpu::layout::{self, GroupLayout, Slot};
use crate::render::common::{self, TargetState};
use crate::render::grass::{grass_resources, grass_sampler, grass_slots};
use crate::render::textures::GrassTextures;
use crate::sim::gpu_types::{SimParams, SlotInfo};
use crate::sim::Simulation;

/// Pipeline and bind group of the refined-mesh pass.
pub struct RefinedPass {
    pipeline: wgpu::RenderPipeline,
    bind_group: wgpu::BindGroup,
}

impl RefinedPass {
    /// Builds the pass over `sim`'s pool; state as for the quad pass.
    /// `visible_slots` is the GPU-culled slot list (read when `cull.x` is 1).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        device: &wgpu::Device,
        frame: &wgpu::Buffer,
        clumps: &wgpu::Buffer,
        textures: &GrassTextures,
        sim: &Simulation,
        visible_slots: &wgpu::Buffer,
        lighting: &wgpu::BindGroupLayout,
        state: TargetState,
    ) -> Self {
        let mut slots = grass_slots();
        slots.extend([
            Slot::uniform::<SimParams>(),
            Slot::storage::<SlotInfo>(true),
            Slot::storage::<[f32; 4]>(true),
            Slot::storage::<u32>(true),
        ]);
        let group = GroupLayout::new(
            device,
            "sward refined mesh",
            wgpu::ShaderStages::VERTEX_FRAGMENT,
            &slots,
        );
        let layout = common::lit_layout(device, "sward refined mesh pipeline layout", &group, lighting);
        let pipeline = common::render_pipeline(
            device,
            "sward refined mesh pipeline",
            &crate::shaders::REFINED,
            &layout,
            &[],
            state,
        );
        let sampler = grass_sampler(device);
        let mut resources = grass_resources(frame, clumps, textures, &sampler);
        resources.extend(layout::buffers(&[
            sim.params_buffer(),
            &sim.pool.info,
            &sim.pool.vertices,
            visible_slots,
        ]));
        let bind_group = group.group(device, &resources);
        Self { pipeline, bind_group }
    }

    /// Draws the refined meshes of `args`: the simulation's draw over every
    /// slot up to the high-water mark, or the GPU-culled slot list's.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, lighting: &wgpu::BindGroup, args: &wgpu::Buffer) {
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.set_bind_group(1, lighting, &[]);
        pass.draw_indirect(args, 0);
    }
}
