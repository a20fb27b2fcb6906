//! Paper §6: deformed clumps drawn with their refined meshes, one instance
//! per pool slot. With GPU culling each slot is drawn at its level of
//! detail ([`crate::render::refined_lod`]): one indexed indirect draw
//! per level, its instance count appended by the cull kernel; without it,
//! every slot up to the pool's high-water mark at the full level (an
//! indirect draw whose instance count the collision pass maintains).

use crate::gpu::layout::{self, GroupLayout, Slot};
use crate::render::common::{self, TargetState};
use crate::render::grass::{grass_resources, grass_sampler, grass_slots};
use crate::render::refined_lod::{LevelIndices, LEVELS};
use crate::render::textures::GrassTextures;
use crate::sim::gpu_types::{SimParams, SlotInfo};
use crate::sim::Simulation;
use wgpu::util::DeviceExt;

/// Pipelines (one per level of detail), index buffer and bind group of the
/// refined-mesh pass.
pub struct RefinedPass {
    pipelines: Vec<wgpu::RenderPipeline>,
    bind_group: wgpu::BindGroup,
    index_buffer: wgpu::Buffer,
    /// The sections of `index_buffer`.
    pub indices: LevelIndices,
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
        let pipelines = (0..LEVELS)
            .map(|level| {
                common::render_pipeline_with(
                    device,
                    &format!("sward refined mesh pipeline, level {level}"),
                    &crate::shaders::REFINED,
                    &layout,
                    &[],
                    state,
                    (wgpu::PrimitiveTopology::TriangleList, &[("LEVEL", level as f64)]),
                )
            })
            .collect();
        let sampler = grass_sampler(device);
        let mut resources = grass_resources(frame, clumps, textures, &sampler);
        resources.extend(layout::buffers(&[
            sim.params_buffer(),
            &sim.pool.info,
            &sim.pool.vertices,
            visible_slots,
        ]));
        let bind_group = group.group(device, &resources);
        let config = sim.config();
        let indices = LevelIndices::new(config.rows, config.cols);
        let index_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("sward refined mesh indices"),
            contents: bytemuck::cast_slice(&indices.indices),
            usage: wgpu::BufferUsages::INDEX,
        });
        Self {
            pipelines,
            bind_group,
            index_buffer,
            indices,
        }
    }

    /// Draws the refined meshes: with `per_level`, the GPU-culled lists of
    /// every level of detail (`args` holds one indexed indirect draw per
    /// level, 20 bytes apart); else the simulation's draw of every slot up
    /// to the high-water mark, at the full level.
    pub fn draw(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        lighting: &wgpu::BindGroup,
        args: &wgpu::Buffer,
        per_level: bool,
    ) {
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.set_bind_group(1, lighting, &[]);
        pass.set_index_buffer(self.index_buffer.slice(..), wgpu::IndexFormat::Uint32);
        let levels = if per_level { LEVELS } else { 1 };
        for level in 0..levels {
            pass.set_pipeline(&self.pipelines[level as usize]);
            pass.draw_indexed_indirect(args, level as u64 * 20);
        }
    }
}
