//! Copies the renderer's resolved frame onto the window's surface texture
//! with a full-screen triangle (a copy would need equal sizes and formats;
//! the window may be any size and BGRA).

use sward::gpu::layout::{GroupLayout, Slot};

/// The blit pipeline for one target format.
pub struct Blit {
    pipeline: wgpu::RenderPipeline,
    layout: GroupLayout,
    sampler: wgpu::Sampler,
}

impl Blit {
    /// A pipeline writing `format`; encodes sRGB itself when `format` is not sRGB.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("sward view blit.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("blit.wgsl").into()),
        });
        let layout = GroupLayout::new(
            device,
            "sward view blit",
            wgpu::ShaderStages::FRAGMENT,
            &[
                Slot::float_texture(wgpu::TextureViewDimension::D2),
                Slot::Sampler(wgpu::SamplerBindingType::Filtering),
            ],
        );
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("sward view blit pipeline layout"),
            bind_group_layouts: &[Some(&layout.layout)],
            immediate_size: 0,
        });
        let constants = [("encode_srgb", if format.is_srgb() { 0.0 } else { 1.0 })];
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("sward view blit pipeline"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: Default::default(),
            depth_stencil: None,
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: wgpu::PipelineCompilationOptions {
                    constants: &constants,
                    ..Default::default()
                },
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("sward view blit sampler"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        Self {
            pipeline,
            layout,
            sampler,
        }
    }

    /// Records the blit of `frame` onto `target` (cleared first).
    pub fn draw(
        &self,
        device: &wgpu::Device,
        enc: &mut wgpu::CommandEncoder,
        frame: &wgpu::TextureView,
        target: &wgpu::TextureView,
    ) {
        // A bind group per frame: the frame view changes when the renderer is
        // resized or rebuilt, and creating one costs microseconds.
        let group = self.layout.group(
            device,
            &[
                wgpu::BindingResource::TextureView(frame),
                wgpu::BindingResource::Sampler(&self.sampler),
            ],
        );
        let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("sward view blit pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &group, &[]);
        pass.draw(0..3, 0..1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sward::GpuContext;

    fn gpu() -> Option<GpuContext> {
        match GpuContext::new_headless() {
            Ok(ctx) => Some(ctx),
            Err(e) if std::env::var("SWARD_REQUIRE_GPU").as_deref() != Ok("1") => {
                eprintln!("skipping: no GPU ({e})");
                None
            }
            Err(e) => panic!("SWARD_REQUIRE_GPU=1 but no GPU: {e}"),
        }
    }

    fn texture(ctx: &GpuContext, format: wgpu::TextureFormat, size: u32) -> wgpu::Texture {
        ctx.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("blit test texture"),
            size: wgpu::Extent3d {
                width: size,
                height: size,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::COPY_SRC
                | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        })
    }

    /// The window shows the frame's bytes whether or not its format is sRGB,
    /// upright and opaque.
    #[test]
    fn blit_keeps_the_frame_bytes_upright_on_srgb_and_plain_targets() {
        let Some(ctx) = gpu() else { return };
        let n = 4u32;
        let src = texture(&ctx, sward::render::targets::COLOR_FORMAT, n);
        // Rows of distinct values, alpha not opaque (coverage).
        let pixels: Vec<u8> = (0..n * n)
            .flat_map(|i| [(i * 16) as u8, (255 - i * 9) as u8, (40 + i * 5) as u8, 7])
            .collect();
        ctx.queue.write_texture(
            src.as_image_copy(),
            &pixels,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(4 * n),
                rows_per_image: None,
            },
            src.size(),
        );
        for format in [wgpu::TextureFormat::Rgba8UnormSrgb, wgpu::TextureFormat::Rgba8Unorm] {
            let dst = texture(&ctx, format, n);
            let blit = Blit::new(&ctx.device, format);
            let mut enc = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("blit test encoder"),
            });
            let view = src.create_view(&Default::default());
            blit.draw(&ctx.device, &mut enc, &view, &dst.create_view(&Default::default()));
            ctx.queue.submit([enc.finish()]);
            let out = sward::gpu::readback::read_rgba8(&ctx, &dst).unwrap();
            for (i, (a, b)) in out.chunks(4).zip(pixels.chunks(4)).enumerate() {
                for c in 0..3 {
                    assert!(a[c].abs_diff(b[c]) <= 1, "{format:?} pixel {i}: {a:?} vs {b:?}");
                }
                assert_eq!(a[3], 255, "{format:?} pixel {i} is opaque");
            }
        }
    }
}
