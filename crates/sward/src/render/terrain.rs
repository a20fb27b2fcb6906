//! The terrain pass: the heightfield mesh, and near the eye, where that
//! mesh is coarser than the heightfield (a large terrain), a patch at the
//! heightfield's own spacing, so the ground under the grass is the ground
//! the grass stands on.

use crate::gpu::layout::{GroupLayout, Slot};
use crate::render::common::{self, TargetState};
use crate::scene::terrain::TerrainVertex;
use crate::{LayoutMaps, Scene};
use glam::{UVec2, Vec2};
use wgpu::util::DeviceExt;

/// Largest number of quads per side of the whole-terrain mesh.
const MAX_QUADS: u32 = 256;
/// Quads per side of the detail patch about the eye.
const PATCH_QUADS: u32 = 512;

/// One mesh and the bind group it is drawn with (its hole rectangle).
struct Mesh {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
    hole: wgpu::Buffer,
    group: wgpu::BindGroup,
}

/// The patch about the eye, rebuilt when the eye has moved a fifth of its
/// side from the centre.
struct Detail {
    mesh: Mesh,
    /// Sample index of its lower corner; `None` until first placed.
    corner: Option<UVec2>,
    rect: (Vec2, Vec2),
    /// Metres its skirt hangs down.
    skirt: f32,
}

/// The terrain's two passes: its depth before the grass, its colour after.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TerrainPhase {
    /// Depth only (an occluder for the culling, and for the grass's depth
    /// test): drawn with the meshes, before the grass.
    Depth,
    /// Shaded, where the depth test at equal depth finds the terrain still
    /// in front: after the grass, which covers most of it, so most of the
    /// terrain's samples are never shaded or written.
    Colour,
}

/// Pipelines of one phase: without the hole test (the detail patch, or a
/// whole mesh without one) and with it (the whole mesh around a placed
/// detail patch drops its fragments over it).
struct PhasePipelines {
    plain: wgpu::RenderPipeline,
    holed: wgpu::RenderPipeline,
}

/// Pipelines, meshes and bind groups of the terrain.
pub struct TerrainPass {
    depth: PhasePipelines,
    colour: PhasePipelines,
    whole: Mesh,
    detail: Option<Detail>,
}

/// The extent at a terrain point (x, z) from `maps`, which cover the terrain:
/// the grass floor's share of the ground colour there.
fn extent_on<'a>(scene: &'a Scene, maps: &'a LayoutMaps) -> impl Fn(Vec2) -> f32 + 'a {
    move |p| maps.extent_at((p - scene.terrain.origin) / scene.terrain.size)
}

/// A hole rectangle (min x, min z, max x, max z) the fragment stage drops;
/// this one is empty.
const NO_HOLE: [f32; 4] = [1.0, 1.0, -1.0, -1.0];

fn mesh(
    device: &wgpu::Device,
    layout: &GroupLayout,
    frame: &wgpu::Buffer,
    verts: &[TerrainVertex],
    idx: &[u32],
) -> Mesh {
    let init = |label, contents: &[u8], usage| {
        device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents,
            usage: usage | wgpu::BufferUsages::COPY_DST,
        })
    };
    let hole = init(
        "sward terrain hole",
        bytemuck::bytes_of(&NO_HOLE),
        wgpu::BufferUsages::UNIFORM,
    );
    let group = layout.group(device, &[frame.as_entire_binding(), hole.as_entire_binding()]);
    Mesh {
        vertices: init(
            "sward terrain vertices",
            bytemuck::cast_slice(verts),
            wgpu::BufferUsages::VERTEX,
        ),
        indices: init(
            "sward terrain indices",
            bytemuck::cast_slice(idx),
            wgpu::BufferUsages::INDEX,
        ),
        index_count: idx.len() as u32,
        hole,
        group,
    }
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
        let slots = [common::frame_slot(), Slot::uniform::<[f32; 4]>()];
        let group = GroupLayout::new(device, "sward terrain", wgpu::ShaderStages::VERTEX_FRAGMENT, &slots);
        let (verts, idx) = match &scene.ground {
            Some(g) => ground_vertices(g, &scene.maps),
            None => scene.terrain.mesh(MAX_QUADS, extent_on(scene, &scene.maps)),
        };
        let whole = mesh(device, &group, frame, &verts, &idx);
        let t = &scene.terrain;
        let coarse = scene.ground.is_none() && (t.resolution.0 - 1 > MAX_QUADS || t.resolution.1 - 1 > MAX_QUADS);
        let detail = coarse.then(|| {
            // A placeholder of the right size, placed at the first frame.
            let (v, i, rect) = t.mesh_patch(UVec2::ZERO, PATCH_QUADS, 0.0, |_| 0.0);
            // Deep enough to hide where the coarse mesh lies below the patch.
            let (lo, hi) = t.height_range(t.origin, t.origin + t.size);
            Detail {
                mesh: mesh(device, &group, frame, &v, &i),
                corner: None,
                rect,
                skirt: ((hi - lo) * 0.1).clamp(0.5, 20.0),
            }
        });
        let layout = common::lit_layout(device, "sward terrain pipeline layout", &group.layout, lighting);
        let attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32];
        let buffers = [Some(common::vertex_layout::<TerrainVertex>(&attributes))];
        // The colour pass tests at equal depth and writes none.
        let state = TargetState {
            depth: false,
            ..TargetState::opaque(samples)
        };
        let module = crate::shaders::TERRAIN.module(device);
        let make = |label: &str, hole: u32, phase: TerrainPhase| {
            let constants = [("HOLE", hole as f64)];
            let options = wgpu::PipelineCompilationOptions {
                constants: &constants,
                ..Default::default()
            };
            let (entry, write_mask, depth) = match phase {
                TerrainPhase::Depth => ("fs_depth", wgpu::ColorWrites::empty(), TargetState::opaque(samples)),
                TerrainPhase::Colour => ("fs_main", wgpu::ColorWrites::ALL, state),
            };
            let targets = [Some(wgpu::ColorTargetState {
                write_mask,
                ..depth.color_targets()[0].clone().expect("one colour target")
            })];
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs_main"),
                    compilation_options: options.clone(),
                    buffers: &buffers,
                },
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil: depth.depth_stencil(),
                multisample: depth.multisample(),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some(entry),
                    compilation_options: options,
                    targets: &targets,
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let phase = |p: TerrainPhase, name: &str| PhasePipelines {
            plain: make(&format!("sward terrain {name} pipeline"), 0, p),
            holed: make(&format!("sward terrain {name} pipeline with a hole"), 1, p),
        };
        Self {
            depth: phase(TerrainPhase::Depth, "depth"),
            colour: phase(TerrainPhase::Colour, "colour"),
            whole,
            detail,
        }
    }

    /// Takes the ground colour's grass-floor share again from `maps` (a
    /// field's edited layout maps, issue 18), so erased grass leaves soil
    /// and painted grass a grass floor. A heightfield's meshes only: a
    /// ground mesh is not edited at run time. The detail patch is rebuilt
    /// at the next [`TerrainPass::follow`].
    pub fn refresh_extent(&mut self, queue: &wgpu::Queue, scene: &Scene, maps: &LayoutMaps) {
        if scene.ground.is_some() {
            return;
        }
        let (verts, _) = scene.terrain.mesh(MAX_QUADS, extent_on(scene, maps));
        queue.write_buffer(&self.whole.vertices, 0, bytemuck::cast_slice(&verts));
        if let Some(d) = &mut self.detail {
            d.corner = None;
        }
    }

    /// Moves the detail patch (when there is one) to `eye`: rebuilt once the
    /// eye is a fifth of its side from its centre, and the whole-terrain
    /// mesh drops its fragments over it. `maps` give the ground colour (the
    /// field's edited maps, or the scene's).
    pub fn follow(&mut self, queue: &wgpu::Queue, scene: &Scene, maps: &LayoutMaps, eye: glam::Vec3) {
        let Some(d) = &mut self.detail else { return };
        let t = &scene.terrain;
        let cell = t.cell_size();
        let eye = Vec2::new(eye.x, eye.z);
        let half = cell * (PATCH_QUADS / 2) as f32;
        let centre = (d.rect.0 + d.rect.1) * 0.5;
        if d.corner.is_some() && ((eye - centre).abs() / half).max_element() < 0.4 {
            return;
        }
        // The corner mesh_patch would use: the patch stays inside the terrain.
        let samples = UVec2::new(t.resolution.0 - 1, t.resolution.1 - 1);
        let max = (samples - UVec2::splat(PATCH_QUADS).min(samples)).as_vec2();
        let corner = ((eye - t.origin) / cell - (PATCH_QUADS / 2) as f32)
            .round()
            .clamp(Vec2::ZERO, max)
            .as_uvec2();
        if d.corner == Some(corner) {
            return;
        }
        let (v, i, rect) = t.mesh_patch(corner, PATCH_QUADS, d.skirt, extent_on(scene, maps));
        queue.write_buffer(&d.mesh.vertices, 0, bytemuck::cast_slice(&v));
        queue.write_buffer(&d.mesh.indices, 0, bytemuck::cast_slice(&i));
        // The whole mesh stops two of its quads inside the patch: where the
        // two overlap, a ray cannot pass between them to the sky.
        let band = 2.0 * t.size / MAX_QUADS as f32;
        let hole = [
            rect.0.x + band.x,
            rect.0.y + band.y,
            rect.1.x - band.x,
            rect.1.y - band.y,
        ];
        queue.write_buffer(&self.whole.hole, 0, bytemuck::bytes_of(&hole));
        d.corner = Some(corner);
        d.rect = rect;
    }

    /// Draws the terrain (and the patch about the eye, once placed) in
    /// `phase`: its depth, or its colour where that depth is still in front.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, lighting: &wgpu::BindGroup, phase: TerrainPhase) {
        pass.set_bind_group(1, lighting, &[]);
        let p = match phase {
            TerrainPhase::Depth => &self.depth,
            TerrainPhase::Colour => &self.colour,
        };
        let placed = self.detail.as_ref().filter(|d| d.corner.is_some()).map(|d| &d.mesh);
        let whole = if placed.is_some() { &p.holed } else { &p.plain };
        for (m, pipeline) in std::iter::once((&self.whole, whole)).chain(placed.map(|d| (d, &p.plain))) {
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &m.group, &[]);
            pass.set_vertex_buffer(0, m.vertices.slice(..));
            pass.set_index_buffer(m.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..m.index_count, 0, 0..1);
        }
    }
}

/// A ground mesh as terrain vertices: each triangle's corners with the
/// normal its clumps stand along there ([`crate::scene::ground_mesh::GroundMesh::corner_normals`])
/// and the extent map at the corner's map coordinate.
fn ground_vertices(g: &crate::scene::Ground, maps: &crate::scene::LayoutMaps) -> (Vec<TerrainVertex>, Vec<u32>) {
    let m = &g.mesh;
    let normals = m.corner_normals(g.smooth_angle);
    let bounds = m.bounds();
    let mut verts = Vec::with_capacity(m.indices.len());
    for t in 0..m.triangle_count() {
        for k in 0..3 {
            let i = m.indices[3 * t + k] as usize;
            let mut bary = glam::Vec3::ZERO;
            bary[k] = 1.0;
            let uv = m.map_coord_in(t, bary, g.mapping, &bounds);
            let uv = match g.mapping {
                crate::scene::ground_mesh::LayoutMapping::UvRepeat => uv - uv.floor(),
                _ => uv.clamp(Vec2::ZERO, Vec2::ONE),
            };
            verts.push(TerrainVertex {
                position: m.positions[i].to_array(),
                normal: normals[3 * t + k].to_array(),
                extent: maps.extent_at(uv),
            });
        }
    }
    let idx = (0..verts.len() as u32).collect();
    (verts, idx)
}
