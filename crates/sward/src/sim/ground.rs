//! The ground the collision keeps the refined meshes' free vertices above
//! (issue 31): `GROUND_CLEARANCE` over the terrain's heightfield under each
//! vertex, read by the collision pass from a texture (`ground_heights` in
//! `shaders/collide.wgsl`). Without one (a ground mesh's field, or a
//! simulation given no terrain), the plane through each clump's root
//! across its up vector. That plane is tangent at the root only: where the
//! terrain bends away within a blade's reach (7 cm over 58 cm on the
//! rolling hills), a collider resting on the real ground held the blades
//! under it inside itself, up on the plane.

use crate::gpu::GpuContext;
use crate::scene::terrain::Terrain;
use crate::Result;
use glam::{Vec2, Vec3};
use std::borrow::Cow;

/// Texture format of the heights: metres, as the heightfield holds them.
pub const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Float;

/// The heightfield as the collision reads it: `terrain` itself, or
/// resampled (bilinearly) to at most `max_side` samples a side when the
/// device's 2D textures are smaller than it.
pub fn fitted(terrain: &Terrain, max_side: u32) -> Result<Cow<'_, Terrain>> {
    let (w, h) = terrain.resolution;
    if w <= max_side && h <= max_side {
        return Ok(Cow::Borrowed(terrain));
    }
    let res = (w.min(max_side).max(2), h.min(max_side).max(2));
    let mut heights = Vec::with_capacity((res.0 * res.1) as usize);
    for j in 0..res.1 {
        for i in 0..res.0 {
            let u = Vec2::new(i as f32 / (res.0 - 1) as f32, j as f32 / (res.1 - 1) as f32);
            heights.push(terrain.height(terrain.origin + u * terrain.size));
        }
    }
    Terrain::from_heights(terrain.origin, terrain.size, res, heights).map(Cow::Owned)
}

/// The heights as a texture (`ground_heights`, binding 11 of the
/// collision pass); a single zero texel for none.
pub fn texture(ctx: &GpuContext, ground: Option<&Terrain>) -> Result<(wgpu::Texture, wgpu::TextureView)> {
    let (size, heights) = match ground {
        Some(t) => ((t.resolution.0, t.resolution.1), &t.heights[..]),
        None => ((1, 1), &[0.0f32][..]),
    };
    let bytes = size.0 as u64 * size.1 as u64 * 4;
    ctx.allocate("the collision's ground heights", bytes, || {
        let texture = wgpu::util::DeviceExt::create_texture_with_data(
            &ctx.device,
            &ctx.queue,
            &wgpu::TextureDescriptor {
                label: Some("sward collision ground heights"),
                size: wgpu::Extent3d {
                    width: size.0,
                    height: size.1,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: FORMAT,
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            },
            wgpu::util::TextureDataOrder::LayerMajor,
            bytemuck::cast_slice(heights),
        );
        let view = texture.create_view(&wgpu::TextureViewDescriptor {
            label: Some("sward collision ground heights view"),
            ..Default::default()
        });
        (texture, view)
    })
}

/// Where a clump's free vertices stay: `GROUND_CLEARANCE` above the
/// heightfield under them, or above the plane through `root` across `up`
/// when there is none. Mirrors `lift_above_ground` in `shaders/collide.wgsl`.
#[derive(Clone, Copy, Debug)]
pub struct ClumpGround<'a> {
    /// The clump's root.
    pub root: Vec3,
    /// Its up vector (the ground's normal at the root).
    pub up: Vec3,
    /// The heightfield, when the simulation has one ([`fitted`]).
    pub heights: Option<&'a Terrain>,
}

impl ClumpGround<'_> {
    /// `p` lifted to the clearance where it is below it, and how far below
    /// it was (at most 0: at or above): straight up over a heightfield,
    /// along `up` over the plane.
    pub fn lift(&self, p: Vec3) -> (Vec3, f32) {
        let clearance = crate::shaders::constants::GROUND_CLEARANCE;
        match self.heights {
            Some(t) => {
                let below = t.height(Vec2::new(p.x, p.z)) + clearance - p.y;
                (p + Vec3::Y * below.max(0.0), below)
            }
            None => {
                let below = clearance - (p - self.root).dot(self.up);
                (p + self.up * below.max(0.0), below)
            }
        }
    }
}
