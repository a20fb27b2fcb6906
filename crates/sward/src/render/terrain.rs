//! The terrain pass: the heightfield mesh.

use crate::render::common::{self, TargetState};
use crate::scene::terrain::TerrainVertex;
use crate::Scene;
use wgpu::util::DeviceExt;

/// Largest number of quads per side of the terrain mesh.
const MAX_QUADS: u32 = 256;

/// Pipeline, mesh and bind group of the terrain.
pub struct TerrainPass {
    pipeline: wgpu::RenderPipeline,
    bind_group: wgpu::BindGroup,
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
}

impl TerrainPass {
    /// Builds the mesh of the scene's terrain and its pipeline.
    pub fn new(
        device: &wgpu::Device,
        frame: &wgpu::Buffer,
        lighting: &wgpu::BindGroupLayout,
        scene: &Scene,
        samples: u32,
    ) -> Self {
        let (verts, idx) = scene.terrain.mesh(MAX_QUADS, |p| scene.extent_at(p));
        let vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("sward terrain vertices"),
            contents: bytemuck::cast_slice(&verts),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let indices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("sward terrain indices"),
            contents: bytemuck::cast_slice(&idx),
            usage: wgpu::BufferUsages::INDEX,
        });
        let (group, bind_group) =
            common::frame_group(device, "sward terrain", wgpu::ShaderStages::VERTEX_FRAGMENT, frame);
        let layout = common::lit_layout(device, "sward terrain pipeline layout", &group.layout, lighting);
        let attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32];
        let buffers = [Some(common::vertex_layout::<TerrainVertex>(&attributes))];
        let state = TargetState::opaque(samples);
        let pipeline = common::render_pipeline(
            device,
            "sward terrain pipeline",
            &crate::shaders::TERRAIN,
            &layout,
            &buffers,
            state,
        );
        Self {
            pipeline,
            bind_group,
            vertices,
            indices,
            index_count: idx.len() as u32,
        }
    }

    /// Draws the terrain.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, lighting: &wgpu::BindGroup) {
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.set_bind_group(1, lighting, &[]);
        pass.set_vertex_buffer(0, self.vertices.slice(..));
        pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..self.index_count, 0, 0..1);
    }
}
