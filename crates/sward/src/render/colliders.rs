//! Colliders and static meshes drawn as lit meshes.

use crate::base::collider::{ColliderMesh, ColliderVertex};
use crate::render::common::{self, TargetState};
use glam::{Mat4, Vec3};

/// One drawn mesh instance. Mirrors `struct MeshInstance` in `shaders/collider.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct MeshInstance {
    /// World from object.
    pub world_from_object: [[f32; 4]; 4],
    /// Albedo (linear RGB, w unused).
    pub color: [f32; 4],
}

impl MeshInstance {
    /// An instance at `m` with albedo `color`.
    pub fn new(m: Mat4, color: Vec3) -> Self {
        Self {
            world_from_object: m.to_cols_array_2d(),
            color: color.extend(1.0).to_array(),
        }
    }
}

/// A mesh to draw: vertices, indices, index count, and the instances
/// (indices into the pass's instance list) drawn with it.
pub struct MeshDraw<'a> {
    /// Vertex buffer ([`ColliderVertex`]).
    pub vertices: &'a wgpu::Buffer,
    /// Index buffer (u32).
    pub indices: &'a wgpu::Buffer,
    /// Indices to draw.
    pub index_count: u32,
    /// Its instances.
    pub instances: std::ops::Range<u32>,
}

/// Groups `meshes` (each with its instance) by shared vertex buffer: one
/// instanced draw per distinct mesh, so a herd of one shape is one draw.
/// Returns the instances reordered to match the draws' ranges.
pub fn instanced<'a>(
    meshes: impl IntoIterator<Item = (&'a wgpu::Buffer, &'a wgpu::Buffer, u32, MeshInstance)>,
    draws: &mut Vec<MeshDraw<'a>>,
    instances: &mut Vec<MeshInstance>,
) {
    let mut groups: Vec<(&'a wgpu::Buffer, &'a wgpu::Buffer, u32, Vec<MeshInstance>)> = Vec::new();
    for (v, i, n, inst) in meshes {
        match groups.iter_mut().find(|g| g.0 == v && g.1 == i) {
            Some(g) => g.3.push(inst),
            None => groups.push((v, i, n, vec![inst])),
        }
    }
    for (v, i, n, list) in groups {
        let first = instances.len() as u32;
        instances.extend(list);
        draws.push(MeshDraw {
            vertices: v,
            indices: i,
            index_count: n,
            instances: first..instances.len() as u32,
        });
    }
}

/// Pipeline, instance buffer and bind group of the mesh pass.
pub struct MeshPass {
    pipeline: wgpu::RenderPipeline,
    bind_group: wgpu::BindGroup,
    instances: wgpu::Buffer,
    capacity: u32,
}

impl MeshPass {
    /// A pass for up to `capacity` instances; group 1 is the lighting layout.
    pub fn new(
        device: &wgpu::Device,
        frame: &wgpu::Buffer,
        lighting: &wgpu::BindGroupLayout,
        samples: u32,
        capacity: u32,
    ) -> Self {
        let group = common::GroupLayout::new(
            device,
            "sward mesh",
            wgpu::ShaderStages::VERTEX_FRAGMENT,
            &[common::frame_slot(), common::Slot::storage::<MeshInstance>(true)],
        );
        let layout = common::lit_layout(device, "sward mesh pipeline layout", &group.layout, lighting);
        let attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
        let buffers = [Some(common::vertex_layout::<ColliderVertex>(&attributes))];
        let state = TargetState::opaque(samples);
        let pipeline = common::render_pipeline(
            device,
            "sward mesh pipeline",
            &crate::shaders::COLLIDER,
            &layout,
            &buffers,
            state,
        );
        let capacity = capacity.max(1);
        let instances = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("sward mesh instances"),
            size: capacity as u64 * std::mem::size_of::<MeshInstance>() as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = group.group(device, &crate::gpu::layout::buffers(&[frame, &instances]));
        Self {
            pipeline,
            bind_group,
            instances,
            capacity,
        }
    }

    /// Uploads this frame's instances (at most the capacity).
    pub fn update(&self, queue: &wgpu::Queue, instances: &[MeshInstance]) {
        let n = instances.len().min(self.capacity as usize);
        if n > 0 {
            queue.write_buffer(&self.instances, 0, bytemuck::cast_slice(&instances[..n]));
        }
    }

    /// Draws each mesh with its instances (those within the capacity).
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, lighting: &wgpu::BindGroup, meshes: &[MeshDraw<'_>]) {
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.set_bind_group(1, lighting, &[]);
        for m in meshes {
            let instances = m.instances.start..m.instances.end.min(self.capacity);
            if instances.is_empty() {
                continue;
            }
            pass.set_vertex_buffer(0, m.vertices.slice(..));
            pass.set_index_buffer(m.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..m.index_count, 0, instances);
        }
    }
}

/// A collider mesh simplified by vertex clustering: vertices in the same
/// cube of edge `cell` (object space) merge into their mean, with their
/// mean normal; triangles that collapse are dropped. For colliders far
/// off, where a few pixels cannot show the full mesh's facets but the
/// vertex stage (lit per vertex) would still pay for every vertex.
pub fn clustered(mesh: &ColliderMesh, cell: f32) -> (Vec<ColliderVertex>, Vec<u32>) {
    use std::collections::HashMap;
    let mut cluster_of = Vec::with_capacity(mesh.positions.len());
    let mut sums: Vec<(Vec3, Vec3, f32)> = Vec::new();
    let mut by_cell: HashMap<glam::IVec3, u32> = HashMap::new();
    for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
        let key = (*p / cell).floor().as_ivec3();
        let k = *by_cell.entry(key).or_insert_with(|| {
            sums.push((Vec3::ZERO, Vec3::ZERO, 0.0));
            sums.len() as u32 - 1
        });
        let s = &mut sums[k as usize];
        s.0 += *p;
        s.1 += *n;
        s.2 += 1.0;
        cluster_of.push(k);
    }
    let vertices = sums
        .iter()
        .map(|(p, n, w)| ColliderVertex {
            position: (*p / *w).to_array(),
            normal: n.try_normalize().unwrap_or(Vec3::Y).to_array(),
        })
        .collect();
    let mut indices = Vec::new();
    for t in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [0, 1, 2].map(|k| cluster_of[t[k] as usize]);
        if a != b && b != c && a != c {
            indices.extend_from_slice(&[a, b, c]);
        }
    }
    (vertices, indices)
}

/// A collider mesh's draw levels: the mesh itself and two clustered ones
/// (cells of a sixth and a third of its bounding sphere's diameter).
pub struct MeshLods {
    /// Object-space bounding sphere radius.
    pub radius: f32,
    /// (vertices, indices, index count) of the clustered levels.
    pub levels: [(wgpu::Buffer, wgpu::Buffer, u32); 2],
}

/// Bounding-sphere radii in pixels below which the clustered levels are
/// drawn: their cells then span at most about four pixels, and a vertex
/// moves by at most half of that.
pub const LOD_RADIUS_PIXELS: [f32; 2] = [12.0, 6.0];

impl MeshLods {
    /// The clustered levels of `mesh`.
    pub fn new(device: &wgpu::Device, mesh: &ColliderMesh) -> Self {
        let radius = mesh.bounding_sphere().1;
        let levels = [6.0, 3.0].map(|parts| {
            let (v, i) = clustered(mesh, 2.0 * radius / parts);
            let n = i.len() as u32;
            let (vb, ib) = crate::sim::upload_vertex_buffers(device, &v, &i);
            (vb, ib, n)
        });
        Self { radius, levels }
    }

    /// The level for a bounding sphere `radius_px` pixels across on screen:
    /// `None` for the full mesh.
    pub fn level(&self, radius_px: f32) -> Option<&(wgpu::Buffer, wgpu::Buffer, u32)> {
        if radius_px < LOD_RADIUS_PIXELS[1] {
            Some(&self.levels[1])
        } else if radius_px < LOD_RADIUS_PIXELS[0] {
            Some(&self.levels[0])
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clustering_keeps_the_shape_with_fewer_triangles() {
        let ball = ColliderMesh::sphere(0.5, 16).unwrap();
        let (v, i) = clustered(&ball, 1.0 / 6.0);
        assert!(
            i.len() * 3 < ball.indices.len(),
            "{} of {} indices",
            i.len(),
            ball.indices.len()
        );
        assert!(i.iter().all(|&k| (k as usize) < v.len()));
        for p in &v {
            let r = Vec3::from(p.position).length();
            assert!((0.38..=0.5).contains(&r), "a clustered vertex at {r} m from the centre");
        }
        for t in i.chunks_exact(3) {
            assert!(t[0] != t[1] && t[1] != t[2] && t[0] != t[2]);
        }
    }
}
