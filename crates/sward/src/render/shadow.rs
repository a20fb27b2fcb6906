//! The sun shadow map: depth of the colliders and static meshes seen from
//! the sun, fitted each frame to the near part of the view, sampled by the
//! grass, the terrain and the meshes (`lighting.wgsl`, `sun_shadow`). The
//! baked sun visibility (§6.1) still shadows the static scene at voxel
//! resolution; this adds sharp shadows, the moving colliders' above all.
//! With it go the contact spheres: the colliders' bounding spheres, which
//! darken the sky light beneath them (`contact_occlusion`).

use crate::gpu::layout::{GroupLayout, Slot};
use glam::{Mat4, Vec3, Vec4};
use wgpu::util::DeviceExt;

/// Depth format of the shadow map.
pub const SHADOW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Contact spheres the frame uniform holds (nearest to the eye first).
pub const MAX_CONTACTS: usize = 8;

/// Sun shadows and contact darkening.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadowConfig {
    /// Texels per side of the shadow map.
    pub resolution: u32,
    /// Metres of the view, from the eye, the map covers.
    pub distance: f32,
    /// Darken the sky light under the colliders (their bounding spheres).
    pub contact_darkening: bool,
}

impl Default for ShadowConfig {
    fn default() -> Self {
        Self {
            resolution: 2048,
            distance: 120.0,
            contact_darkening: true,
        }
    }
}

impl ShadowConfig {
    /// Checks the resolution and distance.
    pub fn validate(&self, ctx: &crate::GpuContext) -> crate::Result<()> {
        let max = ctx.device.limits().max_texture_dimension_2d;
        if !(64..=max).contains(&self.resolution) {
            return Err(crate::Error::invalid(
                "shadow map resolution",
                format!("{} (64..={max} on this device)", self.resolution),
            ));
        }
        crate::error::check_range("shadow distance", self.distance, 1.0..=1e4, "m")
    }
}

/// What the lit passes' frame uniform says of the shadow map this frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadowFrame {
    /// Shadow-map clip from world (orthographic, depth 0 near the sun).
    pub light_view_proj: Mat4,
    /// One texel in map coordinates (the PCF step).
    pub texel: f32,
    /// Depth bias in map depth units.
    pub bias: f32,
    /// Contact spheres (centre, radius), nearest to the eye first.
    pub contacts: [Vec4; MAX_CONTACTS],
    /// How many of `contacts` are set.
    pub contact_count: u32,
}

/// A caster: world from object, vertex and index buffers, index count.
pub type Caster<'a> = (Mat4, &'a wgpu::Buffer, &'a wgpu::Buffer, u32);

/// The map, its pipeline and the static casters.
pub struct ShadowMap {
    config: ShadowConfig,
    view: wgpu::TextureView,
    pipeline: wgpu::RenderPipeline,
    group: wgpu::BindGroup,
    light_view_proj: wgpu::Buffer,
    casters: wgpu::Buffer,
    capacity: u32,
    statics: Vec<(Mat4, wgpu::Buffer, wgpu::Buffer, u32)>,
    frame: Option<ShadowFrame>,
    /// The casters' draws and matrices, kept between frames.
    scratch: (Vec<crate::render::colliders::MeshDraw>, Vec<[[f32; 4]; 4]>),
}

impl ShadowMap {
    /// A map for `config` with the scene's static meshes (and ground mesh) as casters, room
    /// for `colliders` more.
    pub fn new(device: &wgpu::Device, config: ShadowConfig, scene: &crate::Scene, colliders: u32) -> Self {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("sward sun shadow map"),
            size: wgpu::Extent3d {
                width: config.resolution,
                height: config.resolution,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: SHADOW_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let view = texture.create_view(&Default::default());
        let mut statics: Vec<_> = scene
            .statics
            .iter()
            .map(|s| {
                let (v, i) = crate::sim::upload_mesh_buffers(device, &s.mesh);
                (s.transform.matrix(), v, i, s.mesh.indices.len() as u32)
            })
            .collect();
        // A ground mesh shades itself (a planet's night side, the ground
        // under a roof); the shadow pass reads positions only.
        if let Some(g) = &scene.ground {
            let vertices: Vec<_> = g
                .mesh
                .positions
                .iter()
                .map(|p| crate::base::collider::ColliderVertex {
                    position: p.to_array(),
                    normal: [0.0; 3],
                })
                .collect();
            let (v, i) = crate::sim::upload_vertex_buffers(device, &vertices, &g.mesh.indices);
            statics.push((Mat4::IDENTITY, v, i, g.mesh.indices.len() as u32));
        }
        let capacity = statics.len() as u32 + colliders.max(1);
        let light_view_proj = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("sward shadow light view-projection"),
            contents: bytemuck::bytes_of(&Mat4::IDENTITY.to_cols_array_2d()),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let casters = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("sward shadow casters"),
            size: capacity as u64 * 64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let layout = GroupLayout::new(
            device,
            "sward shadow",
            wgpu::ShaderStages::VERTEX,
            &[Slot::uniform::<[[f32; 4]; 4]>(), Slot::storage::<[[f32; 4]; 4]>(true)],
        );
        let group = layout.group(
            device,
            &[light_view_proj.as_entire_binding(), casters.as_entire_binding()],
        );
        let pipeline = shadow_pipeline(device, &layout);
        Self {
            config,
            view,
            pipeline,
            group,
            light_view_proj,
            casters,
            capacity,
            statics,
            frame: None,
            scratch: Default::default(),
        }
    }

    /// The map, for the lit passes' bindings.
    pub fn view(&self) -> &wgpu::TextureView {
        &self.view
    }

    /// The last fitted frame (`None` before the first [`ShadowMap::fit`]).
    pub fn frame(&self) -> Option<&ShadowFrame> {
        self.frame.as_ref()
    }

    /// Fits the map to the first `distance` metres of the view (clip from
    /// world `view_proj`, eye `eye`) for a sun toward `sun_dir`, and sets
    /// the contact spheres (nearest to the eye kept). Texel-snapped, so
    /// shadows do not shimmer as the camera moves.
    pub fn fit(
        &mut self,
        queue: &wgpu::Queue,
        view_proj: Mat4,
        eye: Vec3,
        sun_dir: Vec3,
        spheres: impl IntoIterator<Item = Vec4>,
    ) {
        let m = fit_light(view_proj, eye, sun_dir, self.config.distance, self.config.resolution);
        queue.write_buffer(&self.light_view_proj, 0, bytemuck::bytes_of(&m.to_cols_array_2d()));
        let (contacts, count) = match self.config.contact_darkening {
            true => nearest_contacts(eye, spheres),
            false => ([Vec4::ZERO; MAX_CONTACTS], 0),
        };
        self.frame = Some(ShadowFrame {
            light_view_proj: m,
            texel: 1.0 / self.config.resolution as f32,
            bias: 2e-4,
            contacts,
            contact_count: count as u32,
        });
    }

    /// Renders the static meshes and `colliders` into the map: one
    /// instanced draw per distinct mesh (a crowd of one shape is one draw).
    pub fn record<'a>(
        &mut self,
        queue: &wgpu::Queue,
        enc: &mut wgpu::CommandEncoder,
        colliders: impl Iterator<Item = Caster<'a>> + Clone,
    ) {
        let all = self
            .statics
            .iter()
            .map(|(m, v, i, n)| (*m, v, i, *n))
            .chain(colliders.map(shorter))
            .take(self.capacity as usize)
            .map(|(m, v, i, n)| (v, i, n, m.to_cols_array_2d()));
        let (mut draws, mut matrices) = std::mem::take(&mut self.scratch);
        draws.clear();
        matrices.clear();
        crate::render::colliders::instanced(all, &mut draws, &mut matrices);
        if !matrices.is_empty() {
            queue.write_buffer(&self.casters, 0, bytemuck::cast_slice(&matrices));
        }
        let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("sward sun shadow pass"),
            color_attachments: &[],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.group, &[]);
        for d in &draws {
            pass.set_vertex_buffer(0, d.vertices.slice(..));
            pass.set_index_buffer(d.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..d.index_count, 0, d.instances.clone());
        }
        drop(pass);
        self.scratch = (draws, matrices);
    }
}

fn shadow_pipeline(device: &wgpu::Device, group: &GroupLayout) -> wgpu::RenderPipeline {
    let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("sward shadow pipeline layout"),
        bind_group_layouts: &[Some(&group.layout)],
        immediate_size: 0,
    });
    let module = crate::shaders::SHADOW.module(device);
    let attributes = wgpu::vertex_attr_array![0 => Float32x3];
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("sward shadow pipeline"),
        layout: Some(&layout),
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &[Some(crate::render::common::vertex_layout::<
                crate::base::collider::ColliderVertex,
            >(&attributes))],
        },
        primitive: wgpu::PrimitiveState {
            cull_mode: None,
            ..Default::default()
        },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: SHADOW_FORMAT,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::LessEqual),
            stencil: Default::default(),
            bias: wgpu::DepthBiasState {
                constant: 2,
                slope_scale: 2.0,
                clamp: 0.0,
            },
        }),
        multisample: Default::default(),
        fragment: None,
        multiview_mask: None,
        cache: None,
    })
}

/// A caster borrowed for less long (so the colliders' casters chain with
/// the map's own).
fn shorter<'s, 'l: 's>(c: Caster<'l>) -> Caster<'s> {
    c
}

/// The [`MAX_CONTACTS`] spheres nearest `eye`, nearest first (of equally
/// near ones, the first given), and how many there are.
fn nearest_contacts(eye: Vec3, spheres: impl IntoIterator<Item = Vec4>) -> ([Vec4; MAX_CONTACTS], usize) {
    let mut near = [(f32::INFINITY, Vec4::ZERO); MAX_CONTACTS];
    let mut count = 0;
    for s in spheres {
        let d = eye.distance(s.truncate());
        let Some(k) = near[..count]
            .iter()
            .position(|n| d < n.0)
            .or((count < MAX_CONTACTS).then_some(count))
        else {
            continue;
        };
        near.copy_within(k..MAX_CONTACTS - 1, k + 1);
        near[k] = (d, s);
        count = (count + 1).min(MAX_CONTACTS);
    }
    (near.map(|n| n.1), count)
}

/// The sun's orthographic clip from world over the first `distance` metres
/// of the view `view_proj` seen from `eye`: the slice's corners bound in
/// light space, the box grown toward the sun so casters above it count,
/// its x and y snapped to whole texels.
pub fn fit_light(view_proj: Mat4, eye: Vec3, sun_dir: Vec3, distance: f32, resolution: u32) -> Mat4 {
    let inv = view_proj.inverse();
    let sun = sun_dir.normalize();
    // The view's pyramid cut at `distance` along its axis: it holds every
    // point of the view within `distance` of the eye.
    let ray = |x: f32, y: f32| (inv.project_point3(Vec3::new(x, y, 0.5)) - eye).normalize_or_zero();
    let forward = ray(0.0, 0.0);
    let corner = |x: f32, y: f32| {
        let dir = ray(x, y);
        eye + dir * (distance / dir.dot(forward).max(0.05))
    };
    let corners = [
        eye,
        corner(-1.0, -1.0),
        corner(1.0, -1.0),
        corner(-1.0, 1.0),
        corner(1.0, 1.0),
    ];
    let up = if sun.y.abs() > 0.99 { Vec3::Z } else { Vec3::Y };
    let light_view = glam::camera::rh::view::look_to_mat4(Vec3::ZERO, -sun, up);
    let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
    for c in &corners {
        let l = light_view.transform_point3(*c);
        lo = lo.min(l);
        hi = hi.max(l);
    }
    // A square footprint snapped to texels: the same world point stays on
    // the same texel as the view turns and moves.
    let extent = (hi.x - lo.x).max(hi.y - lo.y).max(1.0);
    // Snapping moves the centre by up to half a texel: a texel of margin
    // on each side keeps the slice's extreme points inside, and the map's
    // texel stays the snapping step.
    let texel = extent / (resolution.max(3) - 2) as f32;
    let centre = ((lo + hi) * 0.5 / texel).round() * texel;
    let half = 0.5 * texel * resolution as f32;
    // Light space looks down -z: near is the largest z. Casters up to
    // 100 m toward the sun cast into the slice.
    let (near, far) = (-(hi.z + 100.0), -lo.z + 1.0);
    let proj = glam::camera::rh::proj::directx::orthographic(
        centre.x - half,
        centre.x + half,
        centre.y - half,
        centre.y + half,
        near,
        far,
    );
    proj * light_view
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_contacts_match_a_stable_sort() {
        use crate::base::rng::{pcg, rand01};
        let mut h = crate::base::rng::test_seed("nearest contacts");
        let mut next = || {
            h = pcg(h);
            rand01(h)
        };
        for n in [0, 3, MAX_CONTACTS, 40] {
            // Whole-metre distances: many ties, which keep their order.
            let spheres: Vec<Vec4> = (0..n)
                .map(|k| Vec4::new((next() * 8.0).floor(), 0.0, 0.0, k as f32))
                .collect();
            let eye = Vec3::ZERO;
            let mut sorted = spheres.clone();
            sorted.sort_by(|a, b| eye.distance(a.truncate()).total_cmp(&eye.distance(b.truncate())));
            let (near, count) = nearest_contacts(eye, spheres.iter().copied());
            assert_eq!(count, n.min(MAX_CONTACTS));
            assert_eq!(&near[..count], &sorted[..count], "{n} spheres");
        }
    }
}
