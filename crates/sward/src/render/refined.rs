//! Paper §6: deformed clumps drawn with their refined meshes, one instance
//! per pool slot up to the pool's high-water mark (an indirect draw whose
//! instance count the collision pass maintains on the GPU).

use crate::gpu::layout;
use crate::render::common::{self, TargetState};
use crate::render::grass::{grass_bindings, grass_entries, grass_sampler};
use crate::render::textures::GrassTextures;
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
        let mut entries = grass_entries().to_vec();
        let v = wgpu::ShaderStages::VERTEX;
        entries.push(layout::uniform(4, v));
        entries.push(layout::storage(5, v, true));
        entries.push(layout::storage(6, v, true));
        entries.push(layout::storage(7, v, true));
        let group = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("sward refined mesh bind group layout"),
            entries: &entries,
        });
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
        let mut bindings = grass_bindings(frame, clumps, textures, &sampler).to_vec();
        bindings.extend(layout::buffer_entries(
            4,
            &[sim.params_buffer(), &sim.pool.info, &sim.pool.vertices, visible_slots],
        ));
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("sward refined mesh bind group"),
            layout: &group,
            entries: &bindings,
        });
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
