//! Signed distance volumes of the collider shapes (issue 31), the default
//! collider model: for each voxel of a shape's object-space bounding cube
//! (one voxel wider on each side) the distance from its centre to the mesh,
//! negative inside by the mesh's winding number. Baked on the GPU once per
//! distinct mesh (`shaders/distance_volume_bake.wgsl`), shared like its
//! cube map by every rigid collider of that mesh; the collision pass reads
//! it trilinearly and moves a vertex found inside out along the distance's
//! gradient (`push_out_of_volume` in `shaders/collide.wgsl`). Unlike the
//! six views of a cube map it sees every surface of a concave shape (a
//! torus's hole, an arch's underside), and its distance is the distance to
//! the surface, not along a face's axis. The paper's cube maps stay as a
//! model for comparison ([`super::ColliderModel`]).
//!
//! A volume's voxels are about [`VOXEL_TARGET`] wide where the shape allows:
//! small shapes take `SimConfig::volume_resolution`³ voxels in the volume
//! texture, larger ones (an arch, a torus, a capsule) up to
//! `SimConfig::fine_volume_resolution`³ in the fine volume texture
//! ([`shape_resolution`]). Trilinear interpolation across a convex edge
//! overestimates the distance inside by up to about 0.3 voxel, so at 10 cm
//! voxels (a 3.3 m arch at 32³) blades stood up to 4 cm inside its walls.

use crate::base::collider::ColliderMesh;
use crate::gpu::layout::{GroupLayout, Slot};
use glam::{UVec3, Vec3};
use wgpu::util::DeviceExt;

/// Voxel format: the signed distance in object units.
pub const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Float;

/// Metres outside the surface (by the volume) a pushed vertex lands, so it
/// is not found inside again by rounding. Mirrors `VOLUME_SKIN` in the kernels.
pub use crate::shaders::constants::VOLUME_SKIN;

/// Newton steps onto the surface a pushed vertex takes at most.
pub use crate::shaders::constants::VOLUME_STEPS;

/// Voxel edge a shape's volume aims at, object units (metres): at about
/// 3.4 cm the contact sweep's arch keeps 0.2 % of its contact vertices
/// more than 1 mm inside and none more than 1 cm (at 10 cm, 2.8 % and 1.8 %).
pub const VOXEL_TARGET: f32 = 0.035;

/// Voxels per side of the volume of a shape whose bounding cube has half
/// edge `cube_half`: voxels of about [`VOXEL_TARGET`], at least `coarse`
/// (the volume texture's) and at most `fine`, a multiple of 4.
pub fn shape_resolution(cube_half: f32, coarse: u32, fine: u32) -> u32 {
    // The volume spans the cube and a voxel either side: res - 2 voxels over it.
    let wanted = (2.0 * cube_half / VOXEL_TARGET).ceil() as u32 + 2;
    wanted.next_multiple_of(4).clamp(coarse, fine.max(coarse))
}

/// Half edge of a shape's volume: its bounding cube's and a voxel more.
/// Mirrors `volume_half` in `shaders/distance_volume.wgsl`.
pub fn volume_half(cube_half: f32, res: u32) -> f32 {
    cube_half * res as f32 / (res - 2) as f32
}

/// Object-space centre of voxel `id`. Mirrors `voxel_centre`.
pub fn voxel_centre(id: UVec3, center: Vec3, half: f32, res: u32) -> Vec3 {
    let h = volume_half(half, res);
    center - Vec3::splat(h) + (id.as_vec3() + 0.5) * (2.0 * h / res as f32)
}

/// Voxel coordinates of object point `o` (voxel centres at whole numbers).
/// Mirrors `volume_coords`.
pub fn volume_coords(o: Vec3, center: Vec3, half: f32, res: u32) -> Vec3 {
    let h = volume_half(half, res);
    (o - (center - Vec3::splat(h))) * (res as f32 / (2.0 * h)) - 0.5
}

/// Uniform of one bake. Mirrors `struct BakeParams` in `shaders/distance_volume_bake.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct BakeParams {
    /// Object-space bounding cube: centre, half edge.
    pub cube: [f32; 4],
    /// Voxels per side.
    pub res: u32,
    /// Floats per row of the output buffer (rows padded to 256 bytes).
    pub row: u32,
    /// Triangles of the mesh.
    pub triangles: u32,
    /// Padding.
    pub _pad: u32,
}

/// The 3D texture of every shape's volume (`shapes` volumes of `res`³
/// voxels stacked along depth) and its view.
pub fn volume_texture(device: &wgpu::Device, label: &str, res: u32, shapes: u32) -> (wgpu::Texture, wgpu::TextureView) {
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width: res,
            height: res,
            depth_or_array_layers: res * shapes,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D3,
        format: FORMAT,
        usage: wgpu::TextureUsages::COPY_DST | wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    let view = texture.create_view(&wgpu::TextureViewDescriptor {
        label: Some(&format!("{label} view")),
        ..Default::default()
    });
    (texture, view)
}

/// The bake's pipeline and bind group layout.
pub struct VolumePass {
    pipeline: wgpu::ComputePipeline,
    layout: GroupLayout,
}

/// Floats per row of a bake's output at `res` voxels a side: rows of 256
/// bytes' multiples, as a buffer-to-texture copy needs.
fn row(res: u32) -> u32 {
    (res * 4).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) / 4
}

impl VolumePass {
    /// The bake's pipeline.
    pub fn new(device: &wgpu::Device) -> Self {
        let layout = GroupLayout::new(
            device,
            "sward distance volume bake",
            wgpu::ShaderStages::COMPUTE,
            &[
                Slot::uniform::<BakeParams>(),
                Slot::storage::<f32>(true),
                Slot::storage::<u32>(true),
                Slot::storage::<f32>(false),
            ],
        );
        let module = crate::shaders::DISTANCE_VOLUME_BAKE.module(device);
        let pipeline = crate::gpu::pipeline::compute_pipeline(
            device,
            "sward distance volume bake pipeline",
            &layout.layout,
            &module,
            &[],
        );
        Self { pipeline, layout }
    }

    /// Records the bake of `mesh` (its GPU `vertices` and `indices`) at
    /// `res`³ voxels in `pass`, into a buffer of its own, returned: copy it
    /// into the shape's slot with [`VolumePass::copy`] after the pass.
    pub fn bake(
        &self,
        device: &wgpu::Device,
        pass: &mut wgpu::ComputePass<'_>,
        (mesh, vertices, indices): (&ColliderMesh, &wgpu::Buffer, &wgpu::Buffer),
        res: u32,
    ) -> wgpu::Buffer {
        let (center, half) = mesh.bounding_cube();
        let row = row(res);
        let params = BakeParams {
            cube: center.extend(half).to_array(),
            res,
            row,
            triangles: (mesh.indices.len() / 3) as u32,
            _pad: 0,
        };
        let output = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("sward distance volume bake output"),
            size: (row * res * res * 4) as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("sward distance volume bake params"),
            contents: bytemuck::bytes_of(&params),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let group = self.layout.group_labelled(
            device,
            "sward distance volume bake bind group",
            &[
                uniform.as_entire_binding(),
                vertices.as_entire_binding(),
                indices.as_entire_binding(),
                output.as_entire_binding(),
            ],
        );
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &group, &[]);
        let n = res.div_ceil(4);
        pass.dispatch_workgroups(n, n, n);
        output
    }

    /// Copies a bake's `output` of `res`³ voxels into the `volumes`
    /// texture from depth `z` (its slot's first slice).
    pub fn copy(
        &self,
        enc: &mut wgpu::CommandEncoder,
        output: &wgpu::Buffer,
        volumes: &wgpu::Texture,
        z: u32,
        res: u32,
    ) {
        enc.copy_buffer_to_texture(
            wgpu::TexelCopyBufferInfo {
                buffer: output,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(row(res) * 4),
                    rows_per_image: Some(res),
                },
            },
            wgpu::TexelCopyTextureInfo {
                texture: volumes,
                mip_level: 0,
                origin: wgpu::Origin3d { x: 0, y: 0, z },
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::Extent3d {
                width: res,
                height: res,
                depth_or_array_layers: res,
            },
        );
    }
}

/// CPU ports of the bake and of the collision pass's lookup.
pub mod cpu {
    use super::*;

    /// `n / d`, 0 where `d` is 0. Mirrors `safe_ratio`.
    fn safe_ratio(n: f32, d: f32) -> f32 {
        if d == 0.0 {
            0.0
        } else {
            n / d
        }
    }

    /// The point of triangle `abc` nearest `p`. Mirrors `closest_on_triangle`.
    pub fn closest_on_triangle(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Vec3 {
        let (ab, ac, ap) = (b - a, c - a, p - a);
        let (d1, d2) = (ab.dot(ap), ac.dot(ap));
        if d1 <= 0.0 && d2 <= 0.0 {
            return a;
        }
        let bp = p - b;
        let (d3, d4) = (ab.dot(bp), ac.dot(bp));
        if d3 >= 0.0 && d4 <= d3 {
            return b;
        }
        let vc = d1 * d4 - d3 * d2;
        if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
            return a + ab * safe_ratio(d1, d1 - d3);
        }
        let cp = p - c;
        let (d5, d6) = (ab.dot(cp), ac.dot(cp));
        if d6 >= 0.0 && d5 <= d6 {
            return c;
        }
        let vb = d5 * d2 - d1 * d6;
        if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
            return a + ac * safe_ratio(d2, d2 - d6);
        }
        let va = d3 * d6 - d5 * d4;
        if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
            return b + (c - b) * safe_ratio(d4 - d3, (d4 - d3) + (d5 - d6));
        }
        let sum = va + vb + vc;
        a + ab * safe_ratio(vb, sum) + ac * safe_ratio(vc, sum)
    }

    /// Signed solid angle of triangle `abc` seen from `p`. Mirrors `solid_angle`.
    pub fn solid_angle(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> f32 {
        let (x, y, z) = (a - p, b - p, c - p);
        let (lx, ly, lz) = (x.length(), y.length(), z.length());
        let num = x.dot(y.cross(z));
        let den = lx * ly * lz + x.dot(y) * lz + y.dot(z) * lx + z.dot(x) * ly;
        2.0 * num.atan2(den)
    }

    /// Signed distance from `p` to `mesh`: negative where its winding
    /// number's magnitude exceeds 1/2. One voxel of the bake.
    pub fn signed_distance(mesh: &ColliderMesh, p: Vec3) -> f32 {
        let mut nearest = f32::MAX;
        let mut winding = 0.0;
        for t in mesh.indices.chunks_exact(3) {
            let [a, b, c] = [t[0], t[1], t[2]].map(|i| mesh.positions[i as usize]);
            let q = closest_on_triangle(p, a, b, c) - p;
            nearest = nearest.min(q.dot(q));
            winding += solid_angle(p, a, b, c);
        }
        let d = nearest.sqrt();
        // |winding| / (4 pi) > 1/2, as the kernel's 6.2831853.
        if winding.abs() > std::f32::consts::TAU {
            -d
        } else {
            d
        }
    }

    /// Unit `v`, or up where `v` has no length. Mirrors `direction_or_up`.
    fn direction_or_up(v: Vec3) -> Vec3 {
        let l = v.length();
        if l > 0.0 {
            v / l
        } else {
            Vec3::Y
        }
    }

    /// A shape's volume on the CPU (from the GPU's voxels, or baked here).
    #[derive(Clone, Debug, PartialEq)]
    pub struct DistanceVolume {
        /// Bounding cube centre (object space).
        pub center: Vec3,
        /// Bounding cube half edge (the volume is a voxel wider a side).
        pub half: f32,
        /// Voxels per side.
        pub resolution: u32,
        /// `resolution`³ signed distances, x fastest, then y, then z.
        pub voxels: Vec<f32>,
    }

    /// The bake of `mesh` at `res`³ voxels. Mirrors `distance_volume_bake.wgsl`.
    pub fn bake(mesh: &ColliderMesh, res: u32) -> DistanceVolume {
        let (center, half) = mesh.bounding_cube();
        let mut voxels = Vec::with_capacity((res * res * res) as usize);
        for z in 0..res {
            for y in 0..res {
                for x in 0..res {
                    let p = voxel_centre(UVec3::new(x, y, z), center, half, res);
                    voxels.push(signed_distance(mesh, p));
                }
            }
        }
        DistanceVolume {
            center,
            half,
            resolution: res,
            voxels,
        }
    }

    impl DistanceVolume {
        fn voxel(&self, i: UVec3) -> f32 {
            let r = self.resolution;
            self.voxels[((i.z * r + i.y) * r + i.x) as usize]
        }

        /// Trilinear distance and its gradient (object units) at object
        /// point `o`; `None` outside the voxel centres' box (outside the
        /// shape: its cube lies a voxel inside). Mirrors `volume_sample`.
        pub fn sample(&self, o: Vec3) -> Option<(f32, Vec3)> {
            let r = self.resolution;
            let g = volume_coords(o, self.center, self.half, r);
            if g.cmplt(Vec3::ZERO).any() || g.cmpgt(Vec3::splat((r - 1) as f32)).any() {
                return None;
            }
            let i0 = g.floor().as_uvec3().min(UVec3::splat(r - 2));
            let f = g - i0.as_vec3();
            let d = |x, y, z| self.voxel(i0 + UVec3::new(x, y, z));
            let lerp = |a: f32, b: f32, t: f32| a + (b - a) * t;
            let (d000, d100, d010, d110) = (d(0, 0, 0), d(1, 0, 0), d(0, 1, 0), d(1, 1, 0));
            let (d001, d101, d011, d111) = (d(0, 0, 1), d(1, 0, 1), d(0, 1, 1), d(1, 1, 1));
            let value = lerp(
                lerp(lerp(d000, d100, f.x), lerp(d010, d110, f.x), f.y),
                lerp(lerp(d001, d101, f.x), lerp(d011, d111, f.x), f.y),
                f.z,
            );
            let gx = lerp(
                lerp(d100 - d000, d110 - d010, f.y),
                lerp(d101 - d001, d111 - d011, f.y),
                f.z,
            );
            let gy = lerp(
                lerp(d010 - d000, d110 - d100, f.x),
                lerp(d011 - d001, d111 - d101, f.x),
                f.z,
            );
            let gz = lerp(
                lerp(d001 - d000, d101 - d100, f.x),
                lerp(d011 - d010, d111 - d110, f.x),
                f.y,
            );
            let voxel = 2.0 * volume_half(self.half, r) / r as f32;
            Some((value, Vec3::new(gx, gy, gz) / voxel))
        }

        /// A point inside moved out along the gradient, Newton steps onto
        /// the surface and `skin` (object units) past it; `None` outside.
        /// Mirrors `push_out_of_volume`.
        pub fn push_out(&self, o: Vec3, skin: f32) -> Option<Vec3> {
            let (mut d, mut g) = self.sample(o)?;
            if d >= 0.0 {
                return None;
            }
            let mut o = o;
            for _ in 0..VOLUME_STEPS {
                o -= direction_or_up(g) * (d - skin);
                match self.sample(o) {
                    Some((d2, g2)) if d2 < 0.5 * skin => (d, g) = (d2, g2),
                    _ => break,
                }
            }
            Some(o)
        }
    }
}
