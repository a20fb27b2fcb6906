//! Pieces every render pipeline shares.

pub use crate::gpu::layout::{GroupLayout, Slot};
pub use crate::gpu::pipeline::{compute_pipeline, single_group_layout};
use crate::render::targets::{COLOR_FORMAT, DEPTH_FORMAT};

/// The slot of the frame uniform (binding 0 of every render pass).
pub fn frame_slot() -> Slot {
    Slot::uniform::<crate::render::FrameUniform>()
}

/// The layout and bind group of a pass that binds only the frame uniform.
pub fn frame_group(
    device: &wgpu::Device,
    label: &str,
    visibility: wgpu::ShaderStages,
    frame: &wgpu::Buffer,
) -> (GroupLayout, wgpu::BindGroup) {
    let layout = GroupLayout::new(device, label, visibility, &[frame_slot()]);
    let group = layout.group(device, &[frame.as_entire_binding()]);
    (layout, group)
}

/// Pipeline state shared by the passes: target formats, depth convention and MSAA.
#[derive(Clone, Copy, Debug)]
pub struct TargetState {
    /// Samples per pixel.
    pub samples: u32,
    /// Alpha-to-coverage (grass only).
    pub alpha_to_coverage: bool,
    /// Whether the pass writes and tests depth.
    pub depth: bool,
    /// Colour format of the target.
    pub color_format: wgpu::TextureFormat,
    /// Depth format of the target.
    pub depth_format: wgpu::TextureFormat,
    /// Reverse-Z depth (1 near, 0 far, `Greater` passes) instead of the
    /// standard (0 near, `Less` passes).
    pub reverse_z: bool,
}

impl TargetState {
    /// An opaque, depth-tested pass with `samples` per pixel into sward's
    /// own frame targets ([`COLOR_FORMAT`], [`DEPTH_FORMAT`], standard depth).
    pub fn opaque(samples: u32) -> Self {
        Self {
            samples,
            alpha_to_coverage: false,
            depth: true,
            color_format: COLOR_FORMAT,
            depth_format: DEPTH_FORMAT,
            reverse_z: false,
        }
    }

    /// Depth-stencil state: the nearer-test and write when `depth`; else a
    /// background: drawn at the far plane only where nothing was (the test
    /// passes at equal depth, no write), so it is rejected behind the terrain.
    pub fn depth_stencil(&self) -> Option<wgpu::DepthStencilState> {
        use wgpu::CompareFunction as C;
        let compare = match (self.reverse_z, self.depth) {
            (false, true) => C::Less,
            (false, false) => C::LessEqual,
            (true, true) => C::Greater,
            (true, false) => C::GreaterEqual,
        };
        Some(wgpu::DepthStencilState {
            format: self.depth_format,
            depth_write_enabled: Some(self.depth),
            depth_compare: Some(compare),
            stencil: Default::default(),
            bias: Default::default(),
        })
    }

    /// Multisample state.
    pub fn multisample(&self) -> wgpu::MultisampleState {
        wgpu::MultisampleState {
            count: self.samples,
            mask: !0,
            alpha_to_coverage_enabled: self.alpha_to_coverage && self.samples > 1,
        }
    }

    /// The colour target.
    pub fn color_targets(&self) -> [Option<wgpu::ColorTargetState>; 1] {
        [Some(wgpu::ColorTargetState {
            format: self.color_format,
            blend: None,
            write_mask: wgpu::ColorWrites::ALL,
        })]
    }
}

/// Builds a triangle-list render pipeline from a kernel's `vs_main` / `fs_main`.
pub fn render_pipeline(
    device: &wgpu::Device,
    label: &str,
    kernel: &crate::shaders::Kernel,
    layout: &wgpu::PipelineLayout,
    buffers: &[Option<wgpu::VertexBufferLayout<'_>>],
    state: TargetState,
) -> wgpu::RenderPipeline {
    render_pipeline_with(
        device,
        label,
        kernel,
        layout,
        buffers,
        state,
        (wgpu::PrimitiveTopology::TriangleList, &[]),
    )
}

/// [`render_pipeline`] with another primitive topology and values of the
/// kernel's pipeline-overridable constants.
pub fn render_pipeline_with(
    device: &wgpu::Device,
    label: &str,
    kernel: &crate::shaders::Kernel,
    layout: &wgpu::PipelineLayout,
    buffers: &[Option<wgpu::VertexBufferLayout<'_>>],
    state: TargetState,
    (topology, constants): (wgpu::PrimitiveTopology, &[(&str, f64)]),
) -> wgpu::RenderPipeline {
    let module = kernel.module(device);
    let options = wgpu::PipelineCompilationOptions {
        constants,
        ..Default::default()
    };
    let targets = state.color_targets();
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs_main"),
            compilation_options: options.clone(),
            buffers,
        },
        primitive: wgpu::PrimitiveState {
            topology,
            cull_mode: None,
            ..Default::default()
        },
        depth_stencil: state.depth_stencil(),
        multisample: state.multisample(),
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("fs_main"),
            compilation_options: options,
            targets: &targets,
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// A pipeline layout with the pass's group 0 and the lighting group 1.
pub fn lit_layout(
    device: &wgpu::Device,
    label: &str,
    group: &wgpu::BindGroupLayout,
    lighting: &wgpu::BindGroupLayout,
) -> wgpu::PipelineLayout {
    device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts: &[Some(group), Some(lighting)],
        immediate_size: 0,
    })
}

/// A per-vertex buffer layout of `T` with `attributes`.
pub fn vertex_layout<T>(attributes: &[wgpu::VertexAttribute]) -> wgpu::VertexBufferLayout<'_> {
    wgpu::VertexBufferLayout {
        array_stride: std::mem::size_of::<T>() as u64,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes,
    }
}
