//! Debug overlay of the coarse phase (paper Figure 8): octree leaves that
//! are possibly colliding in red, recovering in green.

use crate::base::geom::Aabb;
use crate::render::common::{self, TargetState};
use crate::sim::coarse::NodeState;
use crate::{Field, Simulation};
use glam::Vec3;
use wgpu::util::DeviceExt;

/// One line vertex. Mirrors `VsIn` in `shaders/debug_lines.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct LineVertex {
    /// World position.
    pub position: [f32; 3],
    /// Linear RGB.
    pub color: [f32; 3],
}

/// Colour of a leaf state, `None` for leaves not drawn.
pub fn state_color(s: NodeState) -> Option<Vec3> {
    match s {
        NodeState::PossiblyColliding => Some(Vec3::new(1.0, 0.05, 0.02)),
        NodeState::Recovering => Some(Vec3::new(0.05, 1.0, 0.1)),
        NodeState::NonColliding => None,
    }
}

/// The 12 edges of a box as 24 line vertices.
pub fn box_lines(b: &Aabb, color: Vec3, out: &mut Vec<LineVertex>) {
    let c = |i: u32| {
        Vec3::new(
            [b.min.x, b.max.x][(i & 1) as usize],
            [b.min.y, b.max.y][(i >> 1 & 1) as usize],
            [b.min.z, b.max.z][(i >> 2) as usize],
        )
    };
    for (a, e) in [
        (0, 1),
        (2, 3),
        (4, 5),
        (6, 7),
        (0, 2),
        (1, 3),
        (4, 6),
        (5, 7),
        (0, 4),
        (1, 5),
        (2, 6),
        (3, 7),
    ] {
        for v in [a, e] {
            out.push(LineVertex {
                position: c(v).to_array(),
                color: color.to_array(),
            });
        }
    }
}

/// Pipeline of the overlay.
pub struct TileOverlay {
    pipeline: wgpu::RenderPipeline,
    bind_group: wgpu::BindGroup,
}

impl TileOverlay {
    /// Builds the line pipeline.
    pub fn new(device: &wgpu::Device, frame: &wgpu::Buffer, samples: u32) -> Self {
        let (group, bind_group) = common::frame_group(device, "sward debug lines", wgpu::ShaderStages::VERTEX, frame);
        let layout = common::single_group_layout(device, "sward debug lines pipeline layout", &group.layout);
        let attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
        let buffers = [Some(common::vertex_layout::<LineVertex>(&attributes))];
        let state = TargetState::opaque(samples);
        let pipeline = common::render_pipeline_with(
            device,
            "sward debug lines pipeline",
            &crate::shaders::DEBUG_LINES,
            &layout,
            &buffers,
            state,
            (wgpu::PrimitiveTopology::LineList, &[]),
        );
        Self { pipeline, bind_group }
    }

    /// Line vertices of the colliding and recovering leaves.
    pub fn lines(field: &Field, sim: &Simulation) -> Vec<LineVertex> {
        let mut out = Vec::new();
        for (node, state) in sim.leaf_states() {
            if let Some(color) = state_color(state) {
                box_lines(&field.octree.nodes[node as usize].bounds, color, &mut out);
            }
        }
        out
    }

    /// Draws `lines` (uploaded into a fresh buffer).
    pub fn draw(&self, device: &wgpu::Device, pass: &mut wgpu::RenderPass<'_>, lines: &[LineVertex]) {
        if lines.is_empty() {
            return;
        }
        let buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("sward debug lines"),
            contents: bytemuck::cast_slice(lines),
            usage: wgpu::BufferUsages::VERTEX,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.set_vertex_buffer(0, buf.slice(..));
        pass.draw(0..lines.len() as u32, 0..1);
    }
}
