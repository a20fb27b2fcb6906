//! A minimal host of the grass layer: its own device, an `Rgba16Float`
//! colour target with reverse-Z depth and an infinite far plane, its own
//! unlit red box standing in the meadow, an invisible ball (a collider the
//! host does not draw) pushing a trail through the grass in front of it,
//! and the grass drawn inside its render pass. Writes `target/embed.png`
//! (tonemapped to sRGB). `cargo run --release -p sward --example embed`
use glam::{Mat4, Vec2, Vec3};
use sward::base::collider::ColliderMesh;
use sward::{DepthConvention, FrameInput, GrassLayer, LayerConfig, LayoutMaps, Scene, Targets, Terrain};

/// The host's own geometry, unlit: a colour per vertex.
const HOST_WGSL: &str = "
@group(0) @binding(0) var<uniform> clip_from_world: mat4x4<f32>;
struct Out { @builtin(position) clip: vec4<f32>, @location(0) color: vec3<f32> }
@vertex fn vs_main(@location(0) p: vec3<f32>, @location(1) color: vec3<f32>) -> Out {
    return Out(clip_from_world * vec4<f32>(p, 1.0), color);
}
@fragment fn fs_main(in: Out) -> @location(0) vec4<f32> { return vec4<f32>(in.color, 1.0); }";

/// The red box: centre and half extents (m).
pub const BOX_CENTER: Vec3 = Vec3::new(0.0, 0.6, 0.0);
pub const BOX_HALF: Vec3 = Vec3::new(0.6, 0.6, 0.6);

pub struct Host {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub layer: GrassLayer,
    pub targets: Targets,
    pub size: (u32, u32),
    resolved: wgpu::Texture,
    /// Views of the colour (multisampled, or the resolved one without
    /// MSAA), resolved colour and depth targets, made once.
    views: [wgpu::TextureView; 3],
    box_pipeline: wgpu::RenderPipeline,
    box_group: wgpu::BindGroup,
    box_uniform: wgpu::Buffer,
    box_vertices: wgpu::Buffer,
    ball: sward::sim::ColliderId,
    /// Whether the grass is drawn (tests compare against the box alone).
    pub draw_grass: bool,
    /// Whether the layer culls against the host's depth (not for
    /// multisampled depth on wgpu's GL backend, which cannot sample it).
    occlusion: bool,
}

fn texture(
    device: &wgpu::Device,
    size: (u32, u32),
    format: wgpu::TextureFormat,
    samples: u32,
    usage: wgpu::TextureUsages,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some("embed host target"),
        size: wgpu::Extent3d {
            width: size.0,
            height: size.1,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: samples,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    })
}

impl Host {
    /// A device of the host's own, its targets and the grass layer on them.
    pub fn new(size: (u32, u32), targets: Targets) -> sward::Result<Self> {
        let (adapter, device, queue) = open_device()?;
        let scene = meadow()?;
        let mut layer = GrassLayer::new(&device, &queue, Some(&adapter), &scene, targets, LayerConfig::default())?;
        let ball = layer.add_collider(ColliderMesh::sphere(0.35, 16)?)?;
        // The depth is sampled by the layer's occlusion culling.
        let occlusion = targets.samples == 1 || adapter.get_info().backend != wgpu::Backend::Gl;
        let (resolved, views) = create_targets(&device, size, targets, occlusion);
        let box_pipeline = create_box_pipeline(&device, targets);
        let (box_uniform, box_group) = create_camera_uniform(&device, &box_pipeline);
        let box_vertices = create_box_vertices(&device)?;
        Ok(Self {
            views,
            resolved,
            device,
            queue,
            layer,
            targets,
            size,
            box_pipeline,
            box_group,
            box_uniform,
            box_vertices,
            ball,
            draw_grass: true,
            occlusion,
        })
    }

    /// The host's camera: view and projection for its depth convention.
    pub fn camera(&self) -> (Mat4, Mat4, Vec3) {
        use glam::camera::rh::proj::directx as proj;
        let eye = Vec3::new(0.3, 1.3, 4.2);
        let view = glam::camera::rh::view::look_at_mat4(eye, Vec3::new(0.0, 0.5, 0.0), Vec3::Y);
        let aspect = self.size.0 as f32 / self.size.1 as f32;
        let proj = match self.targets.depth_convention {
            DepthConvention::ReverseZ => proj::perspective_infinite_reverse(0.9, aspect, 0.05),
            DepthConvention::Standard => proj::perspective(0.9, aspect, 0.05, 100.0),
        };
        (view, proj, eye)
    }

    /// Records and submits frame `n` (at n / 60 s); never waits for the GPU.
    pub fn frame(&mut self, n: u32) -> sward::Result<()> {
        let (view, proj, eye) = self.camera();
        let t = n as f32 / 60.0;
        let ball = Mat4::from_translation(Vec3::new(-1.5 + 3.0 * (n as f32 / 30.0).min(1.0), 0.3, 1.2));
        self.layer.set_transform(self.ball, ball)?;
        self.layer.prepare(&FrameInput {
            view,
            proj,
            eye,
            time: t,
            // No time has passed before the first frame: nothing is simulated.
            dt: if n == 0 { 0.0 } else { 1.0 / 60.0 },
            ..Default::default()
        })?;
        self.queue
            .write_buffer(&self.box_uniform, 0, bytemuck::bytes_of(&(proj * view)));
        let mut enc = self.device.create_command_encoder(&Default::default());
        self.layer.record_compute(&mut enc)?;
        let (color, resolved, depth) = (&self.views[0], &self.views[1], &self.views[2]);
        let msaa = self.targets.samples > 1;
        {
            let far = self.targets.depth_convention.far_depth();
            let mut p = begin_pass(&mut enc, color, None, depth, Some(far));
            p.set_pipeline(&self.box_pipeline);
            p.set_bind_group(0, &self.box_group, &[]);
            p.set_vertex_buffer(0, self.box_vertices.slice(..));
            p.draw(0..42, 0..1);
        }
        // Occlusion culling reads the host's depth after its opaque geometry.
        self.layer.record_culling(&mut enc, self.occlusion.then_some(depth))?;
        {
            let mut p = begin_pass(&mut enc, color, msaa.then_some(resolved), depth, None);
            if self.draw_grass {
                self.layer.draw(&mut p)?;
            }
        }
        self.layer.end_frame(&mut enc)?;
        self.queue.submit([enc.finish()]);
        // The frame's statistics read back from now on.
        self.layer.submitted();
        Ok(())
    }

    /// A pass that loads the host's colour and depth (the one the grass is
    /// drawn in), for tests that drive the layer's calls themselves.
    pub fn grass_pass<'a>(&self, enc: &'a mut wgpu::CommandEncoder) -> wgpu::RenderPass<'a> {
        let msaa = self.targets.samples > 1;
        begin_pass(
            enc,
            &self.views[0],
            msaa.then_some(&self.views[1]),
            &self.views[2],
            None,
        )
    }

    /// The resolved frame as sRGB RGBA8 (Reinhard-tonemapped from HDR; waits for the GPU).
    pub fn read_srgb8(&self) -> sward::Result<Vec<u8>> {
        let ctx = self.layer.context();
        let bpp = self.targets.color.block_copy_size(None).unwrap_or(4);
        let bytes = sward::gpu::readback::read_texture_level(ctx, &self.resolved, 0, wgpu::TextureAspect::All, bpp)?;
        let encode = |x: f32| {
            (255.0
                * if x <= 0.0031308 {
                    12.92 * x
                } else {
                    1.055 * x.powf(1.0 / 2.4) - 0.055
                })
            .round() as u8
        };
        Ok(match self.targets.color {
            wgpu::TextureFormat::Rgba16Float => bytes
                .chunks_exact(8)
                .flat_map(|p| {
                    let x = |c: usize| {
                        half::f16::from_bits(u16::from_le_bytes([p[2 * c], p[2 * c + 1]]))
                            .to_f32()
                            .max(0.0)
                    };
                    [0, 1, 2].map(|c| encode(x(c) / (1.0 + x(c)))).into_iter().chain([255])
                })
                .collect(),
            wgpu::TextureFormat::Bgra8UnormSrgb | wgpu::TextureFormat::Bgra8Unorm => {
                bytes.chunks_exact(4).flat_map(|p| [p[2], p[1], p[0], 255]).collect()
            }
            _ => bytes.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2], 255]).collect(),
        })
    }
}

/// The host's adapter and device, with timestamp queries where the adapter
/// has them (the layer then times its passes on the GPU).
fn open_device() -> sward::Result<(wgpu::Adapter, wgpu::Device, wgpu::Queue)> {
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapter =
        pollster::block_on(wgpu::util::initialize_adapter_from_env_or_default(&instance, None)).map_err(|e| {
            sward::Error::Gpu {
                during: "finding an adapter".into(),
                message: e.to_string(),
            }
        })?;
    let features = adapter.features() & wgpu::Features::TIMESTAMP_QUERY;
    let desc = wgpu::DeviceDescriptor {
        required_features: features,
        ..Default::default()
    };
    let (device, queue) = pollster::block_on(adapter.request_device(&desc)).map_err(|e| sward::Error::Gpu {
        during: "creating a device".into(),
        message: e.to_string(),
    })?;
    Ok((adapter, device, queue))
}

/// The layer's scene: the default scene's grass on a flat 12 m square,
/// grown everywhere at full extent, straight up, half messy.
fn meadow() -> sward::Result<Scene> {
    let mut scene = Scene::default_scene(1);
    scene.terrain = Terrain::flat(Vec2::splat(12.0))?;
    scene.maps = LayoutMaps::uniform((8, 8), 1.0, Vec3::Y, 0.5);
    Ok(scene)
}

/// The resolved colour texture (read back at the end) and the views of
/// [`Host::views`]: the drawn colour, the resolved colour and the depth.
fn create_targets(
    device: &wgpu::Device,
    size: (u32, u32),
    targets: Targets,
    occlusion: bool,
) -> (wgpu::Texture, [wgpu::TextureView; 3]) {
    let Targets { color, samples, .. } = targets;
    let attach = wgpu::TextureUsages::RENDER_ATTACHMENT;
    // The depth is sampled by the layer's occlusion culling.
    let sampled = if occlusion {
        wgpu::TextureUsages::TEXTURE_BINDING
    } else {
        wgpu::TextureUsages::empty()
    };
    let depth = texture(device, size, targets.depth, samples, attach | sampled);
    let resolved = texture(device, size, color, 1, attach | wgpu::TextureUsages::COPY_SRC);
    let view = |t: &wgpu::Texture| t.create_view(&Default::default());
    let drawn = match samples {
        1 => view(&resolved),
        _ => view(&texture(device, size, color, samples, attach)),
    };
    let views = [drawn, view(&resolved), view(&depth)];
    (resolved, views)
}

/// The host's unlit pipeline, on the same targets as the grass: its colour
/// format and samples, and a depth test for its depth convention.
fn create_box_pipeline(device: &wgpu::Device, targets: Targets) -> wgpu::RenderPipeline {
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("embed box shader"),
        source: wgpu::ShaderSource::Wgsl(HOST_WGSL.into()),
    });
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("embed box pipeline"),
        layout: None,
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: 24,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3],
            })],
        },
        primitive: Default::default(),
        depth_stencil: Some(wgpu::DepthStencilState {
            format: targets.depth,
            depth_write_enabled: Some(true),
            depth_compare: Some(match targets.depth_convention {
                DepthConvention::ReverseZ => wgpu::CompareFunction::Greater,
                DepthConvention::Standard => wgpu::CompareFunction::Less,
            }),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: wgpu::MultisampleState {
            count: targets.samples,
            ..Default::default()
        },
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("fs_main"),
            compilation_options: Default::default(),
            targets: &[Some(targets.color.into())],
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// The box shader's `clip_from_world` (written each frame) and its bind group.
fn create_camera_uniform(device: &wgpu::Device, pipeline: &wgpu::RenderPipeline) -> (wgpu::Buffer, wgpu::BindGroup) {
    let uniform = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("embed box uniform"),
        size: 64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("embed box bind group"),
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: uniform.as_entire_binding(),
        }],
    });
    (uniform, group)
}

/// The host's geometry, as triangles of position and colour.
fn create_box_vertices(device: &wgpu::Device) -> sward::Result<wgpu::Buffer> {
    use wgpu::util::DeviceExt;
    // A dark soil ground under the meadow, and the red box on it.
    let (soil, red) = ([0.05, 0.03, 0.015], [1.0, 0.0, 0.0]);
    let ground = [[-6.0, 0.0, -6.0], [6.0, 0.0, -6.0], [6.0, 0.0, 6.0], [-6.0, 0.0, 6.0]];
    let mut vertices: Vec<[f32; 6]> = [0, 1, 2, 0, 2, 3].map(|i| vert(ground[i], soil)).to_vec();
    let cube = ColliderMesh::cuboid(BOX_HALF)?;
    let at = |i: &u32| (cube.positions[*i as usize] + BOX_CENTER).to_array();
    vertices.extend(cube.indices.iter().map(|i| vert(at(i), red)));
    Ok(device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("embed box vertices"),
        contents: bytemuck::cast_slice(&vertices),
        usage: wgpu::BufferUsages::VERTEX,
    }))
}

fn vert(p: [f32; 3], c: [f32; 3]) -> [f32; 6] {
    [p[0], p[1], p[2], c[0], c[1], c[2]]
}

/// A pass into the host's targets: cleared to sky blue and `clear` depth, or loaded.
fn begin_pass<'a>(
    enc: &'a mut wgpu::CommandEncoder,
    color: &wgpu::TextureView,
    resolve_target: Option<&wgpu::TextureView>,
    depth: &wgpu::TextureView,
    clear: Option<f32>,
) -> wgpu::RenderPass<'a> {
    let sky = wgpu::Color {
        r: 0.3,
        g: 0.45,
        b: 0.8,
        a: 1.0,
    };
    let ops = |c| wgpu::Operations {
        load: c,
        store: wgpu::StoreOp::Store,
    };
    enc.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("embed host pass"),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: color,
            depth_slice: None,
            resolve_target,
            ops: ops(clear.map_or(wgpu::LoadOp::Load, |_| wgpu::LoadOp::Clear(sky))),
        })],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: depth,
            depth_ops: Some(wgpu::Operations {
                load: clear.map_or(wgpu::LoadOp::Load, wgpu::LoadOp::Clear),
                store: wgpu::StoreOp::Store,
            }),
            stencil_ops: None,
        }),
        ..Default::default()
    })
}

#[allow(dead_code)]
fn main() -> sward::Result<()> {
    let targets = Targets {
        color: wgpu::TextureFormat::Rgba16Float,
        depth: wgpu::TextureFormat::Depth32Float,
        samples: 4,
        depth_convention: DepthConvention::ReverseZ,
    };
    let mut host = Host::new((480, 270), targets)?;
    for n in 0..40 {
        host.frame(n)?;
    }
    if let Ok((frame, stats)) = host.layer.wait_for_stats() {
        println!(
            "frame {frame}: {} of {} clumps drawn, {} deformed",
            stats.drawn_clumps,
            stats.clumps,
            stats.sim.map_or(0, |s| s.deformed)
        );
    }
    let rgba = host.read_srgb8()?;
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/embed.png");
    sward::scene::image_io::write_png_rgba(&path, host.size.0, host.size.1, &rgba)?;
    println!("-> {}", path.display());
    Ok(())
}
