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
/// (indices into the pass's instance list) drawn with it. Holds its own
/// handles (reference counted), so a host can keep its list of draws
/// from frame to frame and allocate nothing.
#[derive(Clone, Debug)]
pub struct MeshDraw {
    /// Vertex buffer ([`ColliderVertex`]).
    pub vertices: wgpu::Buffer,
    /// Index buffer (u32).
    pub indices: wgpu::Buffer,
    /// Indices to draw.
    pub index_count: u32,
    /// Its instances.
    pub instances: std::ops::Range<u32>,
}

/// Groups `meshes` (each with its instance) by shared vertex and index
/// buffers: one instanced draw per distinct mesh, so a herd of one shape is
/// one draw. Appends the draws and the instances, reordered to match the
/// draws' ranges (a mesh's instances keep their order). Walks `meshes`
/// twice (count, then place) and allocates only when the lists grow.
pub fn instanced<'a, T: Copy, I>(meshes: I, draws: &mut Vec<MeshDraw>, instances: &mut Vec<T>)
where
    I: IntoIterator<Item = (&'a wgpu::Buffer, &'a wgpu::Buffer, u32, T)> + Clone,
{
    let first_draw = draws.len();
    let find = |draws: &[MeshDraw], v: &wgpu::Buffer, i: &wgpu::Buffer| {
        draws[first_draw..]
            .iter()
            .position(|d| d.vertices == *v && d.indices == *i)
            .map(|d| first_draw + d)
    };
    let mut fill = None;
    for (v, i, n, inst) in meshes.clone() {
        let d = find(draws, v, i).unwrap_or_else(|| {
            draws.push(MeshDraw {
                vertices: v.clone(),
                indices: i.clone(),
                index_count: n,
                instances: 0..0,
            });
            draws.len() - 1
        });
        draws[d].instances.end += 1;
        fill.get_or_insert(inst);
    }
    let Some(fill) = fill else { return };
    // Each draw's range starts where the last one's ends; `end` then
    // counts the placed instances up.
    let mut at = instances.len() as u32;
    for d in &mut draws[first_draw..] {
        let count = d.instances.end;
        d.instances = at..at;
        at += count;
    }
    instances.resize(at as usize, fill);
    for (v, i, _, inst) in meshes {
        let d = find(draws, v, i).expect("counted above");
        let r = &mut draws[d].instances;
        instances[r.end as usize] = inst;
        r.end += 1;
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
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, lighting: &wgpu::BindGroup, meshes: &[MeshDraw]) {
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

/// A collider mesh's draw levels: the mesh itself and clustered ones, with
/// cells of 1/24, 1/12, 1/6 and 1/3 of its bounding sphere's diameter.
pub struct MeshLods {
    /// Object-space bounding sphere radius.
    pub radius: f32,
    /// (vertices, indices, index count) of the clustered levels, finest
    /// first; a level no coarser than the one before is left out (its
    /// entry repeats the finer one).
    pub levels: [(wgpu::Buffer, wgpu::Buffer, u32); LOD_PARTS.len()],
}

/// Cells across the bounding sphere's diameter of each clustered level.
pub const LOD_PARTS: [f32; 4] = [24.0, 12.0, 6.0, 3.0];

/// Pixels a clustered level's cells may span: a level is drawn while its
/// cells are at most this wide on screen, so a vertex moves by at most
/// half of that (the mesh is lit per vertex, so its facets barely show).
pub const LOD_CELL_PIXELS: f32 = 8.0;

impl MeshLods {
    /// The clustered levels of `mesh`.
    pub fn new(device: &wgpu::Device, mesh: &ColliderMesh) -> Self {
        let radius = mesh.bounding_sphere().1;
        let mut finer: Option<(wgpu::Buffer, wgpu::Buffer, u32)> = None;
        let levels = LOD_PARTS.map(|parts| {
            let (v, i) = clustered(mesh, 2.0 * radius / parts);
            let n = i.len() as u32;
            let level = match finer.take() {
                Some(f) if f.2 <= n => f,
                _ => {
                    let (vb, ib) = crate::sim::upload_vertex_buffers(device, &v, &i);
                    (vb, ib, n)
                }
            };
            finer = Some(level.clone());
            level
        });
        Self { radius, levels }
    }

    /// The level for a bounding sphere `radius_px` pixels across on screen:
    /// the coarsest whose cells span at most [`LOD_CELL_PIXELS`]; `None`
    /// for the full mesh.
    pub fn level(&self, radius_px: f32) -> Option<&(wgpu::Buffer, wgpu::Buffer, u32)> {
        lod_level(radius_px).map(|k| &self.levels[k])
    }
}

/// The index into [`MeshLods::levels`] for a bounding sphere `radius_px`
/// pixels across on screen (`None`: the full mesh).
pub fn lod_level(radius_px: f32) -> Option<usize> {
    let cells_px = |parts: f32| 2.0 * radius_px / parts;
    (0..LOD_PARTS.len())
        .rev()
        .find(|&k| cells_px(LOD_PARTS[k]) <= LOD_CELL_PIXELS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearer_colliders_get_finer_levels() {
        assert_eq!(lod_level(2.0), Some(3));
        assert_eq!(lod_level(200.0), None);
        let mut last = Some(3);
        for px in 1..120 {
            let k = lod_level(px as f32);
            // None (the full mesh) is the finest of all.
            assert!(
                k.is_none_or(|k| last.is_some_and(|l| k <= l)),
                "{px} px: {k:?} after {last:?}"
            );
            if let Some(k) = k {
                assert!(2.0 * px as f32 / LOD_PARTS[k] <= LOD_CELL_PIXELS);
            }
            last = k;
        }
    }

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
        // Averages of the mesh's vertices, which lie just outside the
        // sphere it holds (its faces touch it).
        let outer = ball.positions.iter().map(|p| p.length()).fold(0.0, f32::max);
        assert!((0.5..0.52).contains(&outer));
        for p in &v {
            let r = Vec3::from(p.position).length();
            assert!(
                (0.38..=outer).contains(&r),
                "a clustered vertex at {r} m from the centre"
            );
        }
        for t in i.chunks_exact(3) {
            assert!(t[0] != t[1] && t[1] != t[2] && t[0] != t[2]);
        }
    }
}
