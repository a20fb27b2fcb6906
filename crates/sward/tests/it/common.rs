//! Shared test helpers.

use glam::{Vec2, Vec3};
use sward::{GpuContext, LayoutMaps, Scene, Terrain};

/// A GPU context, or `None` (test skipped) when no adapter exists and
/// `SWARD_REQUIRE_GPU` is not `1`.
pub fn gpu() -> Option<GpuContext> {
    let _ = env_logger::builder().is_test(true).try_init();
    match GpuContext::new_headless() {
        Ok(ctx) => Some(ctx),
        Err(e) => {
            if std::env::var("SWARD_REQUIRE_GPU").as_deref() == Ok("1") {
                panic!("SWARD_REQUIRE_GPU=1 but no GPU context: {e}");
            }
            eprintln!("skipping GPU test: {e}");
            None
        }
    }
}

/// A fresh seed per run (printed, so a failure can be reproduced with
/// `SWARD_TEST_SEED`).
pub fn fresh_seed(test: &str) -> u32 {
    let seed = std::env::var("SWARD_TEST_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| {
            let t = std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .unwrap();
            (t.as_nanos() as u32) ^ sward::field::generate::pcg(test.len() as u32)
        });
    eprintln!("{test}: seed {seed} (rerun with SWARD_TEST_SEED={seed})");
    seed
}

/// Uniform numbers in [0, 1) from `seed`: each the PCG hash of the last.
pub fn random_stream(seed: u32) -> impl FnMut() -> f32 {
    let mut h = seed;
    move || {
        h = sward::field::generate::pcg(h);
        sward::field::generate::rand01(h)
    }
}

/// A scene over flat or hilly ground with the given maps.
pub fn scene_with(terrain: Terrain, maps: LayoutMaps) -> Scene {
    let mut scene = Scene::default_scene(1);
    scene.terrain = terrain;
    scene.maps = maps;
    scene
}

/// Random but smooth maps from a seed.
pub fn random_maps(seed: u32, res: u32) -> LayoutMaps {
    use sward::scene::noise::fbm;
    LayoutMaps::from_fn((res, res), |uv| {
        let e = fbm(uv * 6.0, 3, seed);
        let a = fbm(uv * 3.0, 2, seed ^ 9) * 6.3;
        let m = fbm(uv * 4.0 + 1.0, 2, seed ^ 17);
        (e * 1.4 - 0.2, Vec3::new(a.cos() * 0.4, 1.0, a.sin() * 0.4), m)
    })
}

/// Random hills from a seed, 24 m square.
pub fn random_terrain(seed: u32) -> Terrain {
    Terrain::rolling_hills(Vec2::splat(24.0), 2.0, 33, seed).unwrap()
}

/// Runs a test kernel (`main`, auto layout) with `buffers` at their
/// bindings of group 0, over `groups` workgroups, and waits.
pub fn run_probe(ctx: &GpuContext, kernel: &sward::shaders::Kernel, buffers: &[(u32, &wgpu::Buffer)], groups: u32) {
    let device = &ctx.device;
    let module = kernel.module(device);
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(kernel.name),
        layout: None,
        module: &module,
        entry_point: Some("main"),
        compilation_options: Default::default(),
        cache: None,
    });
    let entries: Vec<wgpu::BindGroupEntry> = buffers
        .iter()
        .map(|(binding, b)| wgpu::BindGroupEntry {
            binding: *binding,
            resource: b.as_entire_binding(),
        })
        .collect();
    let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(kernel.name),
        layout: &pipeline.get_bind_group_layout(0),
        entries: &entries,
    });
    let mut enc = device.create_command_encoder(&Default::default());
    {
        let mut pass = enc.begin_compute_pass(&Default::default());
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bind, &[]);
        pass.dispatch_workgroups(groups, 1, 1);
    }
    ctx.queue.submit([enc.finish()]);
    ctx.wait_idle().unwrap();
}

/// `kernel` (a test kernel: `main`, 64 threads a group) on `threads`
/// threads over the bytes `cases` (binding 1), writing `results` `vec4`s
/// (binding 2), with the uniform `uniform` at binding 0 where given; the
/// results read back.
pub fn probe_vec4s(
    ctx: &GpuContext,
    kernel: &sward::shaders::Kernel,
    uniform: Option<&[u8]>,
    cases: &[u8],
    threads: usize,
    results: usize,
) -> Vec<[f32; 4]> {
    use wgpu::util::DeviceExt;
    let device = &ctx.device;
    let uniform = uniform.map(|bytes| {
        device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("probe uniform"),
            contents: bytes,
            usage: wgpu::BufferUsages::UNIFORM,
        })
    });
    let input = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("probe cases"),
        contents: cases,
        usage: wgpu::BufferUsages::STORAGE,
    });
    let out = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("probe results"),
        size: results as u64 * 16,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let mut buffers = vec![(1, &input), (2, &out)];
    if let Some(u) = &uniform {
        buffers.push((0, u));
    }
    run_probe(ctx, kernel, &buffers, (threads as u32).div_ceil(64));
    sward::gpu::readback::read_pod(ctx, &out, results).unwrap()
}

/// The demo host at `rc` and a grass layer over `field` drawing into it
/// (`lc`: simulation, culling, alpha-to-coverage).
pub fn host(
    ctx: &GpuContext,
    scene: &Scene,
    field: sward::Field,
    textures: sward::render::GrassTextures,
    rc: sward::RendererConfig,
    lc: sward::LayerConfig,
) -> (sward::Renderer, sward::GrassLayer) {
    let r = sward::Renderer::new(ctx, scene, rc).unwrap();
    let layer = sward::GrassLayer::from_parts(ctx, scene, field, textures, r.layer_targets(), lc).unwrap();
    (r, layer)
}

/// A layer configuration without collisions.
pub fn no_sim() -> sward::LayerConfig {
    sward::LayerConfig {
        sim: None,
        ..Default::default()
    }
}

/// Renders one frame at `time` (a 1/60 s step) and waits for its statistics.
pub fn render(
    ctx: &GpuContext,
    scene: &Scene,
    r: &mut sward::Renderer,
    layer: &mut sward::GrassLayer,
    camera: &sward::Camera,
    time: f32,
    options: sward::FrameOptions,
) -> sward::FrameStats {
    let n = r
        .render_frame(ctx, scene, layer, camera, time, 1.0 / 60.0, options)
        .unwrap();
    let (i, stats) = layer.wait_for_stats().unwrap();
    assert_eq!(i, n, "the statistics are the frame's own");
    stats
}

/// Whether two clumps stand and turn alike: up vectors within 0.1 degree,
/// yaw within one step of its 12 bits (a GPU's rounding can cross a step).
pub fn same_orientation(a: &sward::field::Clump, b: &sward::field::Clump) -> bool {
    let turn = (a.yaw() - b.yaw()).abs();
    let turn = turn.min(std::f32::consts::TAU - turn);
    a.up().dot(b.up()) > 0.99999 && turn < 2e-3
}

/// GPU clumps against the CPU port's: the same clumps, in the same order,
/// within float rounding (the tolerances of the generation test).
pub fn assert_matches_cpu(gpu: &[sward::Clump], cpu: &[sward::Clump], what: &str) {
    assert_eq!(gpu.len(), cpu.len(), "{what}: the CPU's count is the GPU's");
    for (i, (g, c)) in gpu.iter().zip(cpu).enumerate() {
        let m = format!("{what}, clump {i}: gpu {g:?} cpu {c:?}");
        assert!(g.root().distance(c.root()) < 1e-3, "{m}");
        assert!(same_orientation(g, c), "{m}");
        assert!((g.size() - c.size()).abs().max_element() < 2e-3, "{m}");
        assert!((g.lean() - c.lean()).abs().max_element() < 2e-3, "{m}");
        assert_eq!((g.info, g.slot), (c.info, c.slot), "{m}");
    }
}
