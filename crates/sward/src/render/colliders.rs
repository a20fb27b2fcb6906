//! Colliders drawn as lit meshes.

use crate::render::common::{self, TargetState};
use crate::sim::collider::ColliderVertex;
use crate::sim::Simulation;

/// Pipeline and bind group of the collider meshes.
pub struct ColliderPass {
    pipeline: wgpu::RenderPipeline,
    bind_group: wgpu::BindGroup,
}

impl ColliderPass {
    /// Builds the pass reading `sim`'s collider records.
    pub fn new(device: &wgpu::Device, frame: &wgpu::Buffer, sim: &Simulation, samples: u32) -> Self {
        let group = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("sward collider bind group layout"),
            entries: &[
                common::frame_entry(wgpu::ShaderStages::VERTEX_FRAGMENT),
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::VERTEX,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Storage { read_only: true },
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
            ],
        });
        let layout = common::single_group_layout(device, "sward collider pipeline layout", &group);
        let attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
        let buffers = [Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<ColliderVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &attributes,
        })];
        let state = TargetState {
            samples,
            alpha_to_coverage: false,
            depth: true,
        };
        let pipeline = common::render_pipeline(
            device,
            "sward collider pipeline",
            &crate::shaders::COLLIDER,
            &layout,
            &buffers,
            state,
        );
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("sward collider bind group"),
            layout: &group,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: frame.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: sim.collider_buffer().as_entire_binding(),
                },
            ],
        });
        Self { pipeline, bind_group }
    }

    /// Draws every collider (instance index = collider index).
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, sim: &Simulation) {
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bind_group, &[]);
        for (j, (mesh, _, v, i)) in sim.collider_meshes().enumerate() {
            pass.set_vertex_buffer(0, v.slice(..));
            pass.set_index_buffer(i.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..mesh.indices.len() as u32, 0, j as u32..j as u32 + 1);
        }
    }
}
