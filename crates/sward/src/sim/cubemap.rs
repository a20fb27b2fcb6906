//! Paper §5.2 (after \[KLRS04\]): distance cube maps of colliders.
//!
//! Each collider's mesh is projected onto the six faces of its object-space
//! bounding cube. A texel holds, for the nearest surface along the face's
//! axis, the distance from the cube plane and the object normal there
//! (distance, normal xyz as the bits of four `f32` in an `Rgba32Uint` texel:
//! wgpu's GL backend cannot render to `Rgba32Float`, every backend can to
//! `Rgba32Uint`, and the bits are the same). Empty texels hold [`EMPTY_TEXEL`].
//! Because eq. (1) transforms the tested vertex into object space, a rigid
//! collider's map never changes: it is rendered once. An animated collider
//! (vertices replaced through the API) is rendered again each frame it changes.

use crate::base::collider::{ColliderMesh, ColliderVertex};
use crate::gpu::layout::{GroupLayout, Slot};
use glam::Vec3;
use wgpu::util::DeviceExt;

/// Distance stored where a face sees no surface.
pub use crate::shaders::constants::EMPTY_TEXEL;
/// Texel format: the bits of distance, normal xyz (`f32` each).
pub const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Uint;

/// Projection frames (axis into the cube, u, v) of the six faces.
/// Mirrors `face_axis`, `face_u`, `face_v` in `shaders/collision.wgsl`.
pub const FACES: [[Vec3; 3]; 6] = [
    [Vec3::X, Vec3::Z, Vec3::Y],
    [Vec3::NEG_X, Vec3::NEG_Z, Vec3::Y],
    [Vec3::Y, Vec3::X, Vec3::Z],
    [Vec3::NEG_Y, Vec3::X, Vec3::NEG_Z],
    [Vec3::Z, Vec3::NEG_X, Vec3::Y],
    [Vec3::NEG_Z, Vec3::X, Vec3::Y],
];

/// The texture array of every collider's six faces (`layers` layers of
/// `res`² texels) and its `D2Array` view.
pub fn array_texture(device: &wgpu::Device, res: u32, layers: u32) -> (wgpu::Texture, wgpu::TextureView) {
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("sward distance cube maps"),
        size: wgpu::Extent3d {
            width: res,
            height: res,
            depth_or_array_layers: layers,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    let view = texture.create_view(&wgpu::TextureViewDescriptor {
        label: Some("sward distance cube maps view"),
        dimension: Some(wgpu::TextureViewDimension::D2Array),
        ..Default::default()
    });
    (texture, view)
}

/// Eq. (2): d_i, the depth of face coordinate `z` behind the face's
/// stored distance; the point is inside along the face's axis when < 0.
pub fn eq2_face_depth(stored: f32, z: f32) -> f32 {
    stored - z
}

/// Eq. (1): object-space point to face `i`'s projection space: x, y in
/// [-1, 1] across the face, z the distance from the face's plane.
pub fn eq1_to_face(i: usize, p: Vec3, center: Vec3, half: f32) -> Vec3 {
    let l = p - center;
    let [a, u, v] = FACES[i];
    Vec3::new(l.dot(u) / half, l.dot(v) / half, l.dot(a) + half)
}

/// Texel (column, row) of face coordinates, as the collision kernel computes it.
pub fn texel(f: Vec3, res: u32) -> (u32, u32) {
    let x = ((f.x * 0.5 + 0.5) * res as f32) as u32;
    let y = ((0.5 - f.y * 0.5) * res as f32) as u32;
    (x.min(res - 1), y.min(res - 1))
}

/// Uniform of one face render. Mirrors `struct FaceUniform` in `shaders/cubemap.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct FaceUniform {
    /// Cube centre and half edge.
    pub cube: [f32; 4],
    /// Face index.
    pub face: u32,
    /// Padding.
    pub _pad0: u32,
    /// Padding.
    pub _pad1: u32,
    /// Padding.
    pub _pad2: u32,
}

/// Offset between face uniforms (dynamic offsets must be 256-aligned).
const FACE_STRIDE: u64 = 256;

/// Pipeline of the cube-map faces.
pub struct CubeMapPass {
    pipeline: wgpu::RenderPipeline,
    layout: GroupLayout,
    depth: wgpu::TextureView,
    resolution: u32,
}

impl CubeMapPass {
    /// A pass rendering faces of `resolution` texels.
    pub fn new(device: &wgpu::Device, resolution: u32) -> Self {
        let layout = GroupLayout::new(
            device,
            "sward cube map",
            wgpu::ShaderStages::VERTEX,
            &[Slot::dynamic_uniform::<FaceUniform>()],
        );
        let pl = crate::gpu::pipeline::single_group_layout(device, "sward cube map pipeline layout", &layout.layout);
        let module = crate::shaders::CUBEMAP.module(device);
        let attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("sward cube map pipeline"),
            layout: Some(&pl),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<ColliderVertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &attributes,
                })],
            },
            primitive: wgpu::PrimitiveState {
                cull_mode: None,
                ..Default::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: wgpu::TextureFormat::Depth32Float,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(FORMAT.into())],
            }),
            multiview_mask: None,
            cache: None,
        });
        let depth = device
            .create_texture(&wgpu::TextureDescriptor {
                label: Some("sward cube map depth"),
                size: wgpu::Extent3d {
                    width: resolution,
                    height: resolution,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Depth32Float,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            })
            .create_view(&Default::default());
        Self {
            pipeline,
            layout,
            depth,
            resolution,
        }
    }

    /// Records the six faces of `mesh` into layers `6 * index ..` of `maps`.
    /// `stamps` (query set, index) writes timestamp `index` at the start of
    /// the first face when `first`, `index + 1` at the end of the last when `last`.
    #[allow(clippy::too_many_arguments)]
    pub fn record(
        &self,
        device: &wgpu::Device,
        enc: &mut wgpu::CommandEncoder,
        maps: &wgpu::Texture,
        index: u32,
        mesh: &ColliderMesh,
        vertices: &wgpu::Buffer,
        indices: &wgpu::Buffer,
        stamps: Option<(&wgpu::QuerySet, u32, bool, bool)>,
    ) {
        let bind = self.face_uniforms(device, mesh);
        for face in 0..6u32 {
            let view = maps.create_view(&wgpu::TextureViewDescriptor {
                label: Some("sward cube map face"),
                dimension: Some(wgpu::TextureViewDimension::D2),
                base_array_layer: index * 6 + face,
                array_layer_count: Some(1),
                ..Default::default()
            });
            let timestamps = stamps.and_then(|(query_set, i, first, last)| {
                let begin = (first && face == 0).then_some(i);
                let end = (last && face == 5).then_some(i + 1);
                (begin.is_some() || end.is_some()).then_some(wgpu::RenderPassTimestampWrites {
                    query_set,
                    beginning_of_pass_write_index: begin,
                    end_of_pass_write_index: end,
                })
            });
            let mut pass = self.begin_face(enc, &view, timestamps);
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &bind, &[(face as u64 * FACE_STRIDE) as u32]);
            pass.set_vertex_buffer(0, vertices.slice(..));
            pass.set_index_buffer(indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..mesh.indices.len() as u32, 0, 0..1);
        }
    }

    /// The six faces' uniforms (one `FACE_STRIDE` apart) around `mesh`'s
    /// bounding cube, bound one at a time by dynamic offset.
    fn face_uniforms(&self, device: &wgpu::Device, mesh: &ColliderMesh) -> wgpu::BindGroup {
        let (center, half) = mesh.bounding_cube();
        let mut bytes = vec![0u8; (FACE_STRIDE * 6) as usize];
        for face in 0..6 {
            let u = FaceUniform {
                cube: center.extend(half).to_array(),
                face,
                ..Default::default()
            };
            let o = (face as u64 * FACE_STRIDE) as usize;
            bytes[o..o + std::mem::size_of::<FaceUniform>()].copy_from_slice(bytemuck::bytes_of(&u));
        }
        let uniforms = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("sward cube map face uniforms"),
            contents: &bytes,
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let face_uniform = wgpu::BufferBinding {
            buffer: &uniforms,
            offset: 0,
            size: wgpu::BufferSize::new(std::mem::size_of::<FaceUniform>() as u64),
        };
        self.layout
            .group(device, &[wgpu::BindingResource::Buffer(face_uniform)])
    }

    /// The render pass of one face: cleared to "no surface" texels.
    fn begin_face<'e>(
        &self,
        enc: &'e mut wgpu::CommandEncoder,
        view: &wgpu::TextureView,
        timestamp_writes: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) -> wgpu::RenderPass<'e> {
        enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("sward cube map face pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    // A uint target clears to integers: the bits of the floats.
                    load: wgpu::LoadOp::Clear(wgpu::Color {
                        r: EMPTY_TEXEL.to_bits() as f64,
                        g: 0.0f32.to_bits() as f64,
                        b: 1.0f32.to_bits() as f64,
                        a: 0.0f32.to_bits() as f64,
                    }),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes,
            occlusion_query_set: None,
            multiview_mask: None,
        })
    }

    /// Texels per face side.
    pub fn resolution(&self) -> u32 {
        self.resolution
    }
}

/// CPU ports: ray-cast faces and the eq. (1)-(5) lookup.
pub mod cpu {
    use super::*;

    /// Face `face` of `mesh`'s distance cube map by ray casting through texel
    /// centres (row-major, `[distance, nx, ny, nz]`; the normal is the
    /// interpolated vertex normal at the hit).
    pub fn render_face(mesh: &ColliderMesh, face: usize, res: u32) -> Vec<[f32; 4]> {
        let (center, half) = mesh.bounding_cube();
        let [axis, u, v] = FACES[face];
        let mut out = vec![[EMPTY_TEXEL, 0.0, 0.0, 1.0]; (res * res) as usize];
        for row in 0..res {
            for col in 0..res {
                let x = ((col as f32 + 0.5) / res as f32) * 2.0 - 1.0;
                let y = 1.0 - ((row as f32 + 0.5) / res as f32) * 2.0;
                let origin = center + u * (x * half) + v * (y * half) - axis * half;
                let mut best = (f32::INFINITY, Vec3::Z);
                for t in mesh.indices.chunks_exact(3) {
                    let [a, b, c] = [t[0], t[1], t[2]].map(|i| i as usize);
                    if let Some((d, w1, w2)) = crate::base::geom::ray_triangle(
                        origin,
                        axis,
                        mesh.positions[a],
                        mesh.positions[b],
                        mesh.positions[c],
                    ) {
                        if d < best.0 {
                            let n = mesh.normals[a] * (1.0 - w1 - w2) + mesh.normals[b] * w1 + mesh.normals[c] * w2;
                            best = (d, n.normalize_or(Vec3::Y));
                        }
                    }
                }
                if best.0.is_finite() {
                    out[(row * res + col) as usize] = [best.0, best.1.x, best.1.y, best.1.z];
                }
            }
        }
        out
    }

    /// A collider's six faces on the CPU (from the GPU's texels, or ray cast).
    #[derive(Clone, Debug, PartialEq)]
    pub struct CubeMap {
        /// Cube centre (object space).
        pub center: Vec3,
        /// Cube half edge.
        pub half: f32,
        /// Texels per face side.
        pub resolution: u32,
        /// Six faces of `resolution`² texels.
        pub faces: Vec<Vec<[f32; 4]>>,
    }

    impl CubeMap {
        /// Eq. (1)-(3): `d(v)` and the object normal of the face giving it,
        /// when the object-space point lies inside; `None` outside.
        pub fn inside(&self, p: Vec3) -> Option<(f32, Vec3)> {
            let mut best = (f32::NEG_INFINITY, Vec3::Y);
            for (i, face) in self.faces.iter().enumerate() {
                let f = eq1_to_face(i, p, self.center, self.half);
                if f.x.abs() >= 1.0 || f.y.abs() >= 1.0 {
                    return None;
                }
                let (x, y) = texel(f, self.resolution);
                let t = face[(y * self.resolution + x) as usize];
                let d = eq2_face_depth(t[0], f.z);
                if d >= 0.0 {
                    return None;
                }
                if d > best.0 {
                    best = (d, Vec3::new(t[1], t[2], t[3]));
                }
            }
            Some(best)
        }
    }
}
