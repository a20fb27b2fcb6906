//! The hierarchical depth pyramid of the occluders (occlusion
//! culling of tiles, paper §6): level 0 is the farthest sample depth of each
//! pixel after terrain, static meshes and colliders are drawn; each level
//! above keeps the farthest of its 2 x 2 parents.

use crate::gpu::layout::{GroupLayout, Slot};
use crate::gpu::pipeline::compute_pipeline;
use crate::gpu::GpuContext;
use crate::shaders;

/// Format of the pyramid.
pub const HIZ_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Float;

/// Levels of a pyramid over `width` x `height` (down to 1 x 1).
pub fn level_count(width: u32, height: u32) -> u32 {
    32 - width.max(height).max(1).leading_zeros()
}

/// Pipelines of the two kernels, made once per sample count.
pub struct HiZPipelines {
    seed: wgpu::ComputePipeline,
    reduce: wgpu::ComputePipeline,
    seed_layout: GroupLayout,
    reduce_layout: GroupLayout,
}

/// A pyramid level as a storage texture.
fn level_slot(access: wgpu::StorageTextureAccess) -> Slot {
    Slot::StorageTexture {
        access,
        format: HIZ_FORMAT,
        dimension: wgpu::TextureViewDimension::D2,
    }
}

impl HiZPipelines {
    /// Compiles `hiz_seed.wgsl` for `samples` per pixel of a standard
    /// (`reverse_z` false: 0 near) or reverse-Z depth, and `hiz_reduce.wgsl`.
    pub fn new(device: &wgpu::Device, samples: u32, reverse_z: bool) -> Self {
        let mut src = shaders::HIZ_SEED.source();
        if samples == 1 {
            src = src.replace("texture_multisampled_2d<f32>", "texture_2d<f32>");
        }
        let seed_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(shaders::HIZ_SEED.name),
            source: wgpu::ShaderSource::Wgsl(src.into()),
        });
        let depth = Slot::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable: false },
            dimension: wgpu::TextureViewDimension::D2,
            multisampled: samples > 1,
        };
        let compute = wgpu::ShaderStages::COMPUTE;
        let seed_layout = GroupLayout::new(
            device,
            "sward hi-z seed",
            compute,
            &[depth, level_slot(wgpu::StorageTextureAccess::WriteOnly)],
        );
        let reduce_layout = GroupLayout::new(
            device,
            "sward hi-z reduce",
            compute,
            &[
                level_slot(wgpu::StorageTextureAccess::ReadOnly),
                level_slot(wgpu::StorageTextureAccess::WriteOnly),
            ],
        );
        let seed = compute_pipeline(
            device,
            "sward hi-z seed pipeline",
            &seed_layout,
            &seed_module,
            &[("SAMPLES", samples as f64), ("REVERSE_Z", reverse_z as u32 as f64)],
        );
        let reduce = compute_pipeline(
            device,
            "sward hi-z reduce pipeline",
            &reduce_layout,
            &shaders::HIZ_REDUCE.module(device),
            &[],
        );
        Self {
            seed,
            reduce,
            seed_layout,
            reduce_layout,
        }
    }
}

/// The pyramid texture and the bind groups that build it from one depth target.
pub struct HiZ {
    /// `R32Float`, one mip per level (`STORAGE_BINDING | TEXTURE_BINDING | COPY_SRC`).
    pub texture: wgpu::Texture,
    /// View of every level, read by the cull kernel.
    pub view: wgpu::TextureView,
    groups: Vec<wgpu::BindGroup>,
    sizes: Vec<(u32, u32)>,
}

impl HiZ {
    /// A pyramid over `depth` (the frame's depth target of `width` x
    /// `height`). Without a depth (one that cannot be sampled: multisampled
    /// depth on wgpu's GL backend) the pyramid is never built and the cull
    /// kernel's occlusion test is off.
    pub fn new(
        device: &wgpu::Device,
        pipes: &HiZPipelines,
        depth: Option<&wgpu::TextureView>,
        width: u32,
        height: u32,
    ) -> Self {
        let levels = level_count(width, height);
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("sward hi-z pyramid"),
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
            mip_level_count: levels,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: HIZ_FORMAT,
            usage: wgpu::TextureUsages::STORAGE_BINDING
                | wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let level_view = |l| {
            texture.create_view(&wgpu::TextureViewDescriptor {
                label: Some("sward hi-z level"),
                base_mip_level: l,
                mip_level_count: Some(1),
                ..Default::default()
            })
        };
        let group = |layout: &GroupLayout, input: &wgpu::TextureView, output: &wgpu::TextureView| {
            layout.group(
                device,
                &[
                    wgpu::BindingResource::TextureView(input),
                    wgpu::BindingResource::TextureView(output),
                ],
            )
        };
        let views: Vec<wgpu::TextureView> = (0..levels).map(level_view).collect();
        let mut groups = Vec::new();
        if let Some(depth) = depth {
            groups.push(group(&pipes.seed_layout, depth, &views[0]));
            for l in 1..levels as usize {
                groups.push(group(&pipes.reduce_layout, &views[l - 1], &views[l]));
            }
        }
        let sizes = (0..levels)
            .map(|l| ((width >> l).max(1), (height >> l).max(1)))
            .collect();
        Self {
            view: texture.create_view(&wgpu::TextureViewDescriptor {
                label: Some("sward hi-z pyramid (all levels)"),
                ..Default::default()
            }),
            texture,
            groups,
            sizes,
        }
    }

    /// Whether the pyramid is built from a depth target each frame.
    pub fn seeded(&self) -> bool {
        !self.groups.is_empty()
    }

    /// Level-0 size.
    pub fn size(&self) -> (u32, u32) {
        self.sizes[0]
    }

    /// Levels.
    pub fn levels(&self) -> u32 {
        self.sizes.len() as u32
    }

    /// Records the seed and every reduction, one dispatch per level.
    pub fn record(&self, pass: &mut wgpu::ComputePass<'_>, pipes: &HiZPipelines) {
        for (l, (group, &(w, h))) in self.groups.iter().zip(&self.sizes).enumerate() {
            pass.set_pipeline(if l == 0 { &pipes.seed } else { &pipes.reduce });
            pass.set_bind_group(0, group, &[]);
            pass.dispatch_workgroups(w.div_ceil(8), h.div_ceil(8), 1);
        }
    }

    /// Every level read back (tests, tools): (width, height, depths).
    pub fn read(&self, ctx: &GpuContext) -> crate::Result<Vec<cpu::Level>> {
        self.sizes
            .iter()
            .enumerate()
            .map(|(l, &(w, h))| {
                Ok(cpu::Level {
                    width: w,
                    height: h,
                    depth: crate::gpu::readback::read_f32_level(ctx, &self.texture, l as u32)?,
                })
            })
            .collect()
    }
}

/// CPU port of `hiz_seed.wgsl` / `hiz_reduce.wgsl`.
pub mod cpu {
    /// One level of the pyramid, row-major.
    #[derive(Clone, Debug, PartialEq)]
    pub struct Level {
        /// Width in texels.
        pub width: u32,
        /// Height in texels.
        pub height: u32,
        /// Depth per texel.
        pub depth: Vec<f32>,
    }

    impl Level {
        /// Depth at (x, y).
        pub fn at(&self, x: u32, y: u32) -> f32 {
            self.depth[(y * self.width + x) as usize]
        }
    }

    /// The level above `parent` (`hiz_reduce.wgsl`).
    pub fn reduce(parent: &Level) -> Level {
        let (w, h) = ((parent.width / 2).max(1), (parent.height / 2).max(1));
        let mut depth = Vec::with_capacity((w * h) as usize);
        for y in 0..h {
            for x in 0..w {
                let lx = if x == w - 1 { parent.width - 1 } else { 2 * x + 1 };
                let ly = if y == h - 1 { parent.height - 1 } else { 2 * y + 1 };
                let mut z = 0.0f32;
                for py in 2 * y..=ly {
                    for px in 2 * x..=lx {
                        z = z.max(parent.at(px, py));
                    }
                }
                depth.push(z);
            }
        }
        Level {
            width: w,
            height: h,
            depth,
        }
    }

    /// The whole pyramid from level 0 (single-sample depth = `hiz_seed.wgsl`).
    pub fn pyramid(level0: Level) -> Vec<Level> {
        let mut levels = vec![level0];
        while levels.last().map(|l| l.width > 1 || l.height > 1).unwrap_or(false) {
            let next = reduce(levels.last().unwrap());
            levels.push(next);
        }
        levels
    }
}
