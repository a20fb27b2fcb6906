//! Paper §6: the undeformed clumps as instanced quads, pulled from the clump
//! buffer: one draw per contiguous range of visible tiles (the paper's
//! culling), or one indirect draw of the GPU-culled instance list.

use crate::render::common::{self, GroupLayout, Slot, TargetState};
use crate::render::textures::GrassTextures;
use std::ops::Range;

/// Trilinear, clamped sampler of the clump textures. No anisotropy: it
/// costs lavapipe more than the rest of the frame and grass hides its lack.
pub fn grass_sampler(device: &wgpu::Device) -> wgpu::Sampler {
    device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("sward grass sampler"),
        address_mode_u: wgpu::AddressMode::ClampToEdge,
        address_mode_v: wgpu::AddressMode::ClampToEdge,
        mag_filter: wgpu::FilterMode::Linear,
        min_filter: wgpu::FilterMode::Linear,
        mipmap_filter: wgpu::MipmapFilterMode::Linear,
        ..Default::default()
    })
}

/// Slots 0-3 of both grass passes (`grass.wgsl`, `refined.wgsl`): frame,
/// clumps, clump textures, sampler.
pub fn grass_slots() -> Vec<Slot> {
    vec![
        common::frame_slot(),
        Slot::storage::<crate::Clump>(true),
        Slot::float_texture(wgpu::TextureViewDimension::D2Array),
        Slot::Sampler(wgpu::SamplerBindingType::Filtering),
    ]
}

/// Resources 0-3 matching [`grass_slots`].
pub fn grass_resources<'a>(
    frame: &'a wgpu::Buffer,
    clumps: &'a wgpu::Buffer,
    textures: &'a GrassTextures,
    sampler: &'a wgpu::Sampler,
) -> Vec<wgpu::BindingResource<'a>> {
    vec![
        frame.as_entire_binding(),
        clumps.as_entire_binding(),
        wgpu::BindingResource::TextureView(&textures.view),
        wgpu::BindingResource::Sampler(sampler),
    ]
}

/// The index list of one clump: `quads` crossed quads of two triangles
/// each, or of the outline's fan when `trimmed`. Vertex `k` of quad `i` is
/// index `i * n + k` (n = 4 corners or the outline's vertices), so the GPU
/// shades each once.
pub fn clump_indices(quads: u32, trimmed: bool) -> Vec<u32> {
    let n = crate::render::outline::OUTLINE_VERTICES as u32;
    let (unique, one): (u32, Vec<u32>) = match trimmed {
        true => (n, (1..n - 1).flat_map(|i| [0, i, i + 1]).collect()),
        false => (4, vec![0, 1, 2, 2, 1, 3]),
    };
    (0..quads)
        .flat_map(|q| one.iter().map(move |k| q * unique + k))
        .collect()
}

/// Pipeline, bind group and clump index list of the quad pass.
pub struct GrassPass {
    pipeline: wgpu::RenderPipeline,
    bind_group: wgpu::BindGroup,
    indices: wgpu::Buffer,
    index_count: u32,
}

impl GrassPass {
    /// Builds the pass. `state.alpha_to_coverage` selects §6.2's
    /// alpha-to-coverage; without it the fragment stage alpha-tests at one
    /// half. It must match the `flags.x` of the frame uniform. `visible` is
    /// the GPU-culled instance list (read when `cull.x` of the frame is 1).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        device: &wgpu::Device,
        frame: &wgpu::Buffer,
        (clumps, trails): (&wgpu::Buffer, &wgpu::Buffer),
        textures: &GrassTextures,
        visible: &wgpu::Buffer,
        lighting: &wgpu::BindGroupLayout,
        state: TargetState,
        (quads, trimmed): (u32, bool),
    ) -> Self {
        let index_list = clump_indices(quads, trimmed);
        let indices = wgpu::util::DeviceExt::create_buffer_init(
            device,
            &wgpu::util::BufferInitDescriptor {
                label: Some("sward clump indices"),
                contents: bytemuck::cast_slice(&index_list),
                usage: wgpu::BufferUsages::INDEX,
            },
        );
        let mut slots = grass_slots();
        slots.push(Slot::storage::<u32>(true));
        slots.push(Slot::storage::<[f32; 4]>(true));
        slots.push(Slot::storage::<crate::field::trail::Trail>(true));
        let group = GroupLayout::new(device, "sward grass", wgpu::ShaderStages::VERTEX_FRAGMENT, &slots);
        let layout = common::lit_layout(device, "sward grass pipeline layout", &group, lighting);
        let pipeline = common::render_pipeline(
            device,
            "sward grass pipeline",
            &crate::shaders::GRASS,
            &layout,
            &[],
            state,
        );
        let sampler = grass_sampler(device);
        let mut resources = grass_resources(frame, clumps, textures, &sampler);
        resources.push(visible.as_entire_binding());
        resources.push(textures.outline_buffer.as_entire_binding());
        resources.push(trails.as_entire_binding());
        let bind_group = group.group(device, &resources);
        Self {
            pipeline,
            bind_group,
            indices,
            index_count: index_list.len() as u32,
        }
    }

    /// Indices per clump (see [`clump_indices`]).
    pub fn index_count(&self) -> u32 {
        self.index_count
    }

    fn bind(&self, pass: &mut wgpu::RenderPass<'_>, lighting: &wgpu::BindGroup) {
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.set_bind_group(1, lighting, &[]);
        pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
    }

    /// Draws the clumps of `ranges` (clump index ranges), the instance
    /// index being the clump index.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, lighting: &wgpu::BindGroup, ranges: &[Range<u32>]) {
        self.bind(pass, lighting);
        for r in ranges {
            pass.draw_indexed(0..self.index_count, 0, r.clone());
        }
    }

    /// Draws the GPU-culled instance list: `args` (wgpu's
    /// `DrawIndexedIndirectArgs`) from the cull kernel.
    pub fn draw_indirect(&self, pass: &mut wgpu::RenderPass<'_>, lighting: &wgpu::BindGroup, args: &wgpu::Buffer) {
        self.bind(pass, lighting);
        pass.draw_indexed_indirect(args, 0);
    }
}
