//! The terrain pass: the heightfield mesh, and near the eye, where that
//! mesh is coarser than the heightfield (a large terrain), a patch at the
//! heightfield's own spacing, so the ground under the grass is the ground
//! the grass stands on. Where the grass stands only near the eye (a
//! streamed field) the patch is that fine only under the grass, in rings
//! of doubling spacing beyond it ([`Terrain::mesh_patch`]).

use crate::base::camera::Frustum;
use crate::base::geom::Aabb;
use crate::gpu::layout::GroupLayout;
use crate::render::common::{self, TargetState};
use crate::scene::terrain::{GridChunks, MeshChunk, TerrainVertex};
use crate::{LayoutMaps, Scene, Terrain};
use glam::{Mat4, UVec2, Vec2, Vec3};
use std::ops::Range;
use wgpu::util::DeviceExt;

/// Largest number of quads per side of the whole-terrain mesh.
const MAX_QUADS: u32 = 256;
/// Quads per side of the detail patch about the eye.
const PATCH_QUADS: u32 = 512;

/// One mesh's buffers, its chunks, and the runs of its indices in view.
struct Mesh {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    chunks: Vec<MeshChunk>,
    /// Index runs of the chunks in view ([`TerrainPass::cull`]), for the
    /// depth and the colour phase.
    visible: [Vec<Range<u32>>; 2],
}

impl Mesh {
    /// Keeps the chunks in `frustum` whose ring `depth_rings` holds (depth
    /// phase) and all in it (colour phase), neighbours merged into one run.
    fn cull(&mut self, frustum: Option<&Frustum>, depth_rings: u32) {
        for (phase, rings) in [(0, depth_rings), (1, u32::MAX)] {
            let runs = &mut self.visible[phase];
            runs.clear();
            for c in &self.chunks {
                if c.ring > rings || frustum.is_some_and(|f| !f.intersects(&c.bounds)) {
                    continue;
                }
                match runs.last_mut() {
                    Some(r) if r.end == c.indices.start => r.end = c.indices.end,
                    _ => runs.push(c.indices.clone()),
                }
            }
        }
    }

    fn draw(&self, pass: &mut wgpu::RenderPass<'_>, phase: TerrainPhase) {
        let runs = &self.visible[(phase == TerrainPhase::Colour) as usize];
        if runs.is_empty() {
            return;
        }
        pass.set_vertex_buffer(0, self.vertices.slice(..));
        pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
        for r in runs {
            pass.draw_indexed(r.clone(), 0, 0..1);
        }
    }
}

/// The patch about the eye, rebuilt before the eye leaves the middle of
/// its finest ring.
struct Detail {
    mesh: Mesh,
    /// Sample index of its lower corner; `None` until first placed.
    corner: Option<UVec2>,
    rect: (Vec2, Vec2),
    /// Metres its skirt hangs down.
    skirt: f32,
    /// Samples either side of its centre at the heightfield's spacing.
    fine: u32,
    /// Whether the depth phase draws only the finest ring: the ground
    /// under the grass, where that stands only near the eye.
    fine_only: bool,
}

/// The terrain's two passes: its depth before the grass, its colour after.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TerrainPhase {
    /// Depth only (an occluder for the culling, and for the grass's depth
    /// test): drawn with the meshes, before the grass. Only the ground the
    /// grass stands on: terrain beyond all grass hides none of it.
    Depth,
    /// Shaded after the grass, which covers most of the ground, so most of
    /// the terrain's samples fail the depth test before they are shaded or
    /// written: at equal depth where the depth pass drew it, nearer than
    /// what is there elsewhere (writing its depth).
    Colour,
}

/// Pipelines, meshes and bind group of the terrain.
pub struct TerrainPass {
    depth: wgpu::RenderPipeline,
    colour: wgpu::RenderPipeline,
    group: wgpu::BindGroup,
    whole: Mesh,
    /// Quads per side (x, z) of the whole-terrain mesh.
    whole_quads: UVec2,
    /// The whole mesh's vertices (their heights bound its chunks).
    whole_vertices: Vec<TerrainVertex>,
    /// The whole mesh's indices without the quads under the placed patch.
    holed_indices: Vec<u32>,
    detail: Option<Detail>,
    /// Whether the whole mesh is drawn in the depth phase.
    whole_depth: bool,
}

/// The extent at a terrain point (x, z) from `maps`, which cover the terrain:
/// the grass floor's share of the ground colour there.
fn extent_on<'a>(scene: &'a Scene, maps: &'a LayoutMaps) -> impl Fn(Vec2) -> f32 + 'a {
    move |p| maps.extent_at((p - scene.terrain.origin) / scene.terrain.size)
}

fn mesh(device: &wgpu::Device, verts: &[TerrainVertex], idx: &[u32], chunks: Vec<MeshChunk>) -> Mesh {
    let init = |label, contents: &[u8], usage| {
        device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents,
            usage: usage | wgpu::BufferUsages::COPY_DST,
        })
    };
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
        chunks,
        visible: [Vec::new(), Vec::new()],
    }
}

/// The whole mesh's indices, chunk by chunk, without its quads that lie
/// inside `hole` (ground rectangle).
fn whole_indices(
    t: &Terrain,
    n: UVec2,
    verts: &[TerrainVertex],
    hole: Option<(Vec2, Vec2)>,
    indices: &mut Vec<u32>,
) -> Vec<MeshChunk> {
    let quad = t.size / n.as_vec2();
    let keep = |i: u32, j: u32| {
        let a = t.origin + UVec2::new(i, j).as_vec2() * quad;
        !hole.is_some_and(|(lo, hi)| a.cmpge(lo).all() && (a + quad).cmple(hi).all())
    };
    let mut chunks = Vec::new();
    indices.clear();
    let grid = GridChunks {
        quads: n,
        first: 0,
        ring: 0,
    };
    grid.emit(verts, keep, indices, &mut chunks);
    chunks
}

/// Samples either side of the patch's centre at the heightfield's spacing
/// for grass standing within `reach` metres of the eye (`None`: grass
/// everywhere, the whole patch fine). The eye may stray a quarter of that
/// from the centre before the patch follows it.
fn fine_samples(terrain: &Terrain, reach: Option<f32>) -> u32 {
    match reach {
        Some(r) => ((r / terrain.cell_size().min_element()) * 4.0 / 3.0).ceil() as u32,
        None => PATCH_QUADS,
    }
}

/// The detail patch of a terrain whose whole mesh is coarser than its
/// heightfield (`None` otherwise), for grass within `reach` of the eye: a
/// placeholder of the right size, placed at the first follow.
fn detail(device: &wgpu::Device, scene: &Scene, reach: Option<f32>) -> Option<Detail> {
    let t = &scene.terrain;
    let coarse = scene.ground.is_none() && (t.resolution.0 - 1 > MAX_QUADS || t.resolution.1 - 1 > MAX_QUADS);
    coarse.then(|| {
        let fine = fine_samples(t, reach);
        let patch = t.mesh_patch(UVec2::ZERO, PATCH_QUADS, fine, 0.0, |_| 0.0);
        // Deep enough to hide where the coarse mesh lies below the patch.
        let (lo, hi) = t.height_range(t.origin, t.origin + t.size);
        Detail {
            mesh: mesh(device, &patch.vertices, &patch.indices, patch.chunks),
            corner: None,
            rect: patch.rect,
            skirt: ((hi - lo) * 0.1).clamp(0.5, 20.0),
            fine,
            fine_only: reach.is_some(),
        }
    })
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
        let group = GroupLayout::new(
            device,
            "sward terrain",
            wgpu::ShaderStages::VERTEX_FRAGMENT,
            &[common::frame_slot()],
        );
        let t = &scene.terrain;
        let whole_quads = match &scene.ground {
            Some(_) => UVec2::ZERO,
            None => UVec2::new(t.resolution.0 - 1, t.resolution.1 - 1)
                .min(UVec2::splat(MAX_QUADS))
                .max(UVec2::ONE),
        };
        let (verts, mut idx) = match &scene.ground {
            Some(g) => ground_vertices(g, &scene.maps),
            None => t.mesh(MAX_QUADS, extent_on(scene, &scene.maps)),
        };
        let chunks = match &scene.ground {
            // A ground mesh is one chunk: it is rarely much larger than the view.
            Some(_) => {
                let points: Vec<Vec3> = verts.iter().map(|v| Vec3::from(v.position)).collect();
                vec![MeshChunk {
                    indices: 0..idx.len() as u32,
                    bounds: Aabb::of_points(&points),
                    ring: 0,
                }]
            }
            None => whole_indices(t, whole_quads, &verts, None, &mut idx),
        };
        let mut whole = mesh(device, &verts, &idx, chunks);
        whole.cull(None, 0);
        let layout = common::lit_layout(device, "sward terrain pipeline layout", &group.layout, lighting);
        let attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32];
        let buffers = [Some(common::vertex_layout::<TerrainVertex>(&attributes))];
        let module = crate::shaders::TERRAIN.module(device);
        let make = |phase: TerrainPhase| {
            let opaque = TargetState::opaque(samples);
            let (label, entry, write_mask, compare) = match phase {
                TerrainPhase::Depth => (
                    "sward terrain depth pipeline",
                    "fs_depth",
                    wgpu::ColorWrites::empty(),
                    wgpu::CompareFunction::Less,
                ),
                // Equal where the depth pass drew it, nearer elsewhere.
                TerrainPhase::Colour => (
                    "sward terrain colour pipeline",
                    "fs_main",
                    wgpu::ColorWrites::ALL,
                    wgpu::CompareFunction::LessEqual,
                ),
            };
            let targets = [Some(wgpu::ColorTargetState {
                write_mask,
                ..opaque.color_targets()[0].clone().expect("one colour target")
            })];
            let depth_stencil = opaque.depth_stencil().map(|d| wgpu::DepthStencilState {
                depth_compare: Some(compare),
                ..d
            });
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers: &buffers,
                },
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil,
                multisample: opaque.multisample(),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some(entry),
                    compilation_options: Default::default(),
                    targets: &targets,
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        Self {
            depth: make(TerrainPhase::Depth),
            colour: make(TerrainPhase::Colour),
            group: group.group(device, &[frame.as_entire_binding()]),
            whole,
            whole_quads,
            whole_vertices: verts,
            holed_indices: idx,
            detail: detail(device, scene, None),
            whole_depth: true,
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
        self.whole_vertices = verts;
        if let Some(d) = &mut self.detail {
            d.corner = None;
        }
    }

    /// Moves the detail patch (when there is one) to `eye`: rebuilt before
    /// the eye leaves the middle of its finest ring, and the whole-terrain
    /// mesh leaves out its quads under it. `reach`: metres about the eye
    /// within which grass stands (a streamed field's), `None` for grass
    /// everywhere; the patch is made again when it changes. `maps` give the
    /// ground colour (the field's edited maps, or the scene's).
    pub fn follow(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        maps: &LayoutMaps,
        eye: glam::Vec3,
        reach: Option<f32>,
    ) {
        let t = &scene.terrain;
        let wanted = (fine_samples(t, reach), reach.is_some());
        if self.detail.as_ref().is_some_and(|d| (d.fine, d.fine_only) != wanted) {
            self.detail = detail(device, scene, reach);
        }
        let Some(d) = &mut self.detail else { return };
        let cell = t.cell_size();
        let eye = Vec2::new(eye.x, eye.z);
        let stray = cell * (0.4 * (PATCH_QUADS / 2) as f32).min(0.25 * d.fine as f32);
        let centre = (d.rect.0 + d.rect.1) * 0.5;
        if d.corner.is_some() && ((eye - centre).abs() / stray).max_element() < 1.0 {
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
        let patch = t.mesh_patch(corner, PATCH_QUADS, d.fine, d.skirt, extent_on(scene, maps));
        queue.write_buffer(&d.mesh.vertices, 0, bytemuck::cast_slice(&patch.vertices));
        queue.write_buffer(&d.mesh.indices, 0, bytemuck::cast_slice(&patch.indices));
        d.mesh.chunks = patch.chunks;
        d.corner = Some(corner);
        d.rect = patch.rect;
        self.leave_out_of_whole(queue, t, patch.rect);
    }

    /// The whole mesh without its quads two of its quads inside `rect` (the
    /// placed patch): where the two overlap, a ray cannot pass between them
    /// to the sky.
    fn leave_out_of_whole(&mut self, queue: &wgpu::Queue, t: &Terrain, rect: (Vec2, Vec2)) {
        let n = self.whole_quads;
        let quad = t.size / n.as_vec2();
        let hole = (rect.0 + 2.0 * quad, rect.1 - 2.0 * quad);
        let verts = &self.whole_vertices;
        self.whole.chunks = whole_indices(t, n, verts, Some(hole), &mut self.holed_indices);
        queue.write_buffer(&self.whole.indices, 0, bytemuck::cast_slice(&self.holed_indices));
    }

    /// Keeps for [`TerrainPass::draw`] the chunks of the meshes that lie in
    /// the view of `view_proj`: flying over a large terrain, most of the
    /// patch about the eye and of the whole mesh is behind or beside it.
    pub fn cull(&mut self, view_proj: Mat4) {
        let frustum = Frustum::from_view_proj(view_proj);
        let placed = self.detail.as_mut().filter(|d| d.corner.is_some());
        // Grass near the eye only: its ground is the patch's finest ring.
        self.whole_depth = placed.as_ref().is_none_or(|d| !d.fine_only);
        if let Some(d) = placed {
            d.mesh.cull(Some(&frustum), if d.fine_only { 0 } else { u32::MAX });
        }
        self.whole.cull(Some(&frustum), u32::MAX);
    }

    /// Draws the terrain (and the patch about the eye, once placed) in
    /// `phase`: the depth of the ground under the grass, or the colour of
    /// all of it where it is in front.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, lighting: &wgpu::BindGroup, phase: TerrainPhase) {
        pass.set_bind_group(0, &self.group, &[]);
        pass.set_bind_group(1, lighting, &[]);
        pass.set_pipeline(match phase {
            TerrainPhase::Depth => &self.depth,
            TerrainPhase::Colour => &self.colour,
        });
        if self.whole_depth || phase == TerrainPhase::Colour {
            self.whole.draw(pass, phase);
        }
        if let Some(d) = self.detail.as_ref().filter(|d| d.corner.is_some()) {
            d.mesh.draw(pass, phase);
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
