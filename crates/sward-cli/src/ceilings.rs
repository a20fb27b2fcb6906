//! The card's ceilings, measured once so each kernel's time can be
//! stated against its floor: the bandwidth of a buffer-copy kernel and the
//! fill rate of the raster path at the frame's format and sample count.

use sward::gpu::layout::{self, GroupLayout, Slot};
use sward::gpu::GpuTimer;
use sward::render::targets::COLOR_FORMAT;
use sward::shaders::Kernel;
use sward::{Error, GpuContext, Result};

/// Buffer-copy bandwidth of a compute kernel.
const CEILING_COPY: Kernel = Kernel {
    name: "ceiling_copy.wgsl",
    body: include_str!("ceiling_copy.wgsl"),
};
/// Fill rate of full-screen triangles.
const CEILING_FILL: Kernel = Kernel {
    name: "ceiling_fill.wgsl",
    body: include_str!("ceiling_fill.wgsl"),
};
use wgpu::util::DeviceExt;

/// A copy kernel's bandwidth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bandwidth {
    /// Bytes read plus bytes written per dispatch.
    pub bytes_moved: u64,
    /// Median GPU milliseconds per dispatch.
    pub ms: f64,
}

impl Bandwidth {
    /// Gigabytes per second.
    pub fn gb_per_s(&self) -> f64 {
        self.bytes_moved as f64 / (self.ms * 1e6)
    }
}

/// A fill-rate measurement.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FillRate {
    /// Pixels shaded (width x height x layers) per pass.
    pub pixels: u64,
    /// Samples per pixel.
    pub samples: u32,
    /// Median GPU milliseconds per pass.
    pub ms: f64,
}

impl FillRate {
    /// Shaded pixels per second, in billions.
    pub fn gpixels_per_s(&self) -> f64 {
        self.pixels as f64 / (self.ms * 1e6)
    }

    /// Written samples per second, in billions.
    pub fn gsamples_per_s(&self) -> f64 {
        self.gpixels_per_s() * self.samples as f64
    }
}

fn no_timestamps(ctx: &GpuContext) -> Error {
    Error::InvalidParameter {
        name: "ceiling measurement",
        reason: format!("{} has no timestamp queries", ctx.adapter_info.name),
    }
}

#[cfg(test)]
/// CPU reference of `ceiling_copy.wgsl`: the copy is the input.
pub fn cpu_copy(src: &[[u32; 4]]) -> Vec<[u32; 4]> {
    src.to_vec()
}

#[cfg(test)]
/// Runs `ceiling_copy.wgsl` over `src` once and returns the destination (tests).
pub fn copy_once(ctx: &GpuContext, src: &[[u32; 4]]) -> Result<Vec<[u32; 4]>> {
    let (pipeline, group, dst) = copy_setup(ctx, bytemuck::cast_slice(src))?;
    let mut enc = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("sward ceiling copy"),
    });
    {
        let mut pass = enc.begin_compute_pass(&Default::default());
        record_copy(&mut pass, &pipeline, &group, src.len() as u32);
    }
    ctx.queue.submit([enc.finish()]);
    sward::gpu::readback::read_pod(ctx, &dst, src.len())
}

fn copy_setup(ctx: &GpuContext, bytes: &[u8]) -> Result<(wgpu::ComputePipeline, wgpu::BindGroup, wgpu::Buffer)> {
    ctx.check_buffer_size("the bandwidth test buffer", bytes.len() as u64)?;
    ctx.checked("creating the bandwidth test", || {
        let device = &ctx.device;
        let group_layout = GroupLayout::new(
            device,
            "sward ceiling copy",
            wgpu::ShaderStages::COMPUTE,
            &[Slot::storage::<[u32; 4]>(true), Slot::storage::<[u32; 4]>(false)],
        );
        let pipeline = sward::gpu::pipeline::compute_pipeline(
            device,
            "sward ceiling copy pipeline",
            &group_layout,
            &CEILING_COPY.module(device),
            &[],
        );
        let src = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("sward ceiling copy source"),
            contents: bytes,
            usage: wgpu::BufferUsages::STORAGE,
        });
        let dst = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("sward ceiling copy destination"),
            size: bytes.len() as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let group = group_layout.group(device, &layout::buffers(&[&src, &dst]));
        (pipeline, group, dst)
    })
}

fn record_copy(pass: &mut wgpu::ComputePass<'_>, pipeline: &wgpu::ComputePipeline, group: &wgpu::BindGroup, n: u32) {
    pass.set_pipeline(pipeline);
    pass.set_bind_group(0, group, &[]);
    let groups = n.div_ceil(256);
    let (x, y) = sward::sim::passes::dispatch_size(groups);
    pass.dispatch_workgroups(x, y, 1);
}

/// Median GPU milliseconds of the pass `record` encodes (given the
/// timestamp writes of pass 0), over `runs` timed runs after one untimed.
fn median_pass_ms(
    ctx: &GpuContext,
    runs: u32,
    mut record: impl FnMut(&mut wgpu::CommandEncoder, &mut GpuTimer),
) -> Result<f64> {
    if !ctx.has_timestamps() {
        return Err(no_timestamps(ctx));
    }
    let mut timer = GpuTimer::new(ctx, 1);
    let mut times = Vec::new();
    for run in 0..=runs {
        timer.begin_frame();
        let mut enc = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("sward ceiling"),
        });
        record(&mut enc, &mut timer);
        timer.resolve(&mut enc);
        ctx.queue.submit([enc.finish()]);
        let t = timer.read(ctx)?;
        if run > 0 {
            times.push(t[0].ms);
        }
    }
    Ok(crate::summary::median(&times))
}

/// Bandwidth of copying `bytes` (rounded to 16) per dispatch: median of
/// `runs` timed passes after one untimed.
pub fn copy_bandwidth(ctx: &GpuContext, bytes: u64, runs: u32) -> Result<Bandwidth> {
    if !ctx.has_timestamps() {
        return Err(no_timestamps(ctx));
    }
    let n = (bytes / 16).max(1) as usize;
    let (pipeline, group, _dst) = copy_setup(ctx, &vec![0u8; n * 16])?;
    let ms = median_pass_ms(ctx, runs, |enc, timer| {
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("sward ceiling copy pass"),
            timestamp_writes: timer.compute_pass("copy"),
        });
        record_copy(&mut pass, &pipeline, &group, n as u32);
    })?;
    Ok(Bandwidth {
        bytes_moved: 2 * 16 * n as u64,
        ms,
    })
}

/// Records `layers` full-screen triangles into `targets` (cleared first).
fn record_fill(
    enc: &mut wgpu::CommandEncoder,
    targets: &sward::render::targets::FrameTargets,
    pipeline: &wgpu::RenderPipeline,
    layers: u32,
    timestamp_writes: Option<wgpu::RenderPassTimestampWrites<'_>>,
) {
    let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("sward ceiling fill pass"),
        color_attachments: &[Some(
            targets.color_attachment(wgpu::LoadOp::Clear(wgpu::Color::BLACK), false),
        )],
        depth_stencil_attachment: None,
        timestamp_writes,
        occlusion_query_set: None,
        multiview_mask: None,
    });
    pass.set_pipeline(pipeline);
    pass.draw(0..3, 0..layers);
}

/// Fill rate of `layers` full-screen triangles into a `width` x `height`
/// target of the frame's colour format with `samples` per pixel.
pub fn fill_rate(
    ctx: &GpuContext,
    (width, height): (u32, u32),
    samples: u32,
    layers: u32,
    runs: u32,
) -> Result<FillRate> {
    if !ctx.has_timestamps() {
        return Err(no_timestamps(ctx));
    }
    let targets = sward::render::targets::FrameTargets::new(ctx, width, height, samples)?;
    let pipeline = ctx.checked("creating the fill-rate test", || fill_pipeline(&ctx.device, samples))?;
    let ms = median_pass_ms(ctx, runs, |enc, timer| {
        record_fill(enc, &targets, &pipeline, layers, timer.render_pass("fill"))
    })?;
    Ok(FillRate {
        pixels: width as u64 * height as u64 * layers as u64,
        samples,
        ms,
    })
}

fn fill_pipeline(device: &wgpu::Device, samples: u32) -> wgpu::RenderPipeline {
    let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("sward ceiling fill layout"),
        bind_group_layouts: &[],
        immediate_size: 0,
    });
    let module = CEILING_FILL.module(device);
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("sward ceiling fill pipeline"),
        layout: Some(&layout),
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: Default::default(),
        depth_stencil: None,
        multisample: wgpu::MultisampleState {
            count: samples,
            ..Default::default()
        },
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("fs_main"),
            compilation_options: Default::default(),
            targets: &[Some(COLOR_FORMAT.into())],
        }),
        multiview_mask: None,
        cache: None,
    })
}

#[cfg(test)]
/// Renders the fill test once into a 1-sample target and returns its pixels (tests).
pub fn fill_once(ctx: &GpuContext, (width, height): (u32, u32)) -> Result<Vec<u8>> {
    let targets = sward::render::targets::FrameTargets::new(ctx, width, height, 1)?;
    let pipeline = ctx.checked("creating the fill-rate test", || fill_pipeline(&ctx.device, 1))?;
    let mut enc = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("sward ceiling fill"),
    });
    record_fill(&mut enc, &targets, &pipeline, 1, None);
    ctx.queue.submit([enc.finish()]);
    sward::gpu::readback::read_rgba8(ctx, &targets.resolved)
}

/// The ceiling kernels do what they claim: the copy kernel copies every
/// word, the fill test covers every pixel.
#[cfg(test)]
mod tests {
    use sward::base::rng::pcg;

    /// A GPU context, or `None` (skipped) without an adapter unless `SWARD_REQUIRE_GPU=1`.
    fn gpu() -> Option<sward::GpuContext> {
        match sward::GpuContext::new_headless() {
            Ok(ctx) => Some(ctx),
            Err(e) if std::env::var("SWARD_REQUIRE_GPU").as_deref() != Ok("1") => {
                eprintln!("skipping GPU test: {e}");
                None
            }
            Err(e) => panic!("SWARD_REQUIRE_GPU=1 but no GPU context: {e}"),
        }
    }

    /// A fresh seed per run, printed.
    fn fresh_seed(test: &str) -> u32 {
        let t = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap();
        let seed = t.as_nanos() as u32 ^ pcg(test.len() as u32);
        eprintln!("{test}: seed {seed}");
        seed
    }

    #[test]
    fn copy_kernel_copies_random_words() {
        let Some(ctx) = gpu() else { return };
        let seed = fresh_seed("copy_kernel_copies_random_words");
        // Not a multiple of the workgroup: the tail must be copied too.
        let src: Vec<[u32; 4]> = (0..70_001u32)
            .map(|i| [0, 1, 2, 3].map(|k| pcg(seed ^ (i * 4 + k))))
            .collect();
        assert_eq!(super::copy_once(&ctx, &src).unwrap(), super::cpu_copy(&src));
    }

    #[test]
    fn fill_test_covers_every_pixel() {
        let Some(ctx) = gpu() else { return };
        let rgba = super::fill_once(&ctx, (67, 45)).unwrap();
        let srgb = |c: f32| {
            (if c <= 0.0031308 {
                12.92 * c
            } else {
                1.055 * c.powf(1.0 / 2.4) - 0.055
            } * 255.0)
                .round() as i32
        };
        let want = [srgb(0.25), srgb(0.5), srgb(0.75)];
        for px in rgba.chunks_exact(4) {
            for c in 0..3 {
                assert!((px[c] as i32 - want[c]).abs() <= 1, "pixel {px:?}, want {want:?}");
            }
        }
    }
}
