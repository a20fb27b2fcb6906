//! `sward`: render the responsive grass layer headless, list adapters.

mod bench;
mod bench_report;
mod cull_args;
mod plot;

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use sward::lighting::{env::EnvMap, LightingConfig};
use sward::render::FrameOptions;
use sward::render::GrassImages;
use sward::sim::RecoverMode;
use sward::{Field, FieldConfig, GpuContext, Renderer, RendererConfig, SimConfig, Simulation};

#[derive(Parser)]
#[command(
    name = "sward",
    version,
    about = "Responsive grass for wgpu (Orthmann et al., GPU-based Responsive Grass)",
    after_help = "Adapter choice follows wgpu's variables: WGPU_BACKEND (vulkan, gl, metal, dx12), \
WGPU_ADAPTER_NAME (substring of the adapter name), WGPU_FORCE_FALLBACK_ADAPTER=1 (software), \
WGPU_POWER_PREF (low, high). Log detail: RUST_LOG=info."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene (default: the embedded one) to PNG frames, with collisions and lighting.
    Render(Box<RenderArgs>),
    /// List the GPU adapters wgpu can see.
    Info,
    /// Sweep clump and collider counts; per-pass GPU times (median, p95) to JSON and Markdown.
    Bench(Box<bench::BenchArgs>),
}

#[derive(clap::Args)]
struct RenderArgs {
    /// Frame size in pixels, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    size: (u32, u32),
    /// MSAA samples per pixel for alpha-to-coverage: 1, 2, 4 or 8.
    #[arg(long, default_value_t = 4)]
    msaa: u32,
    /// Turn alpha-to-coverage off (alpha test at 0.5 instead).
    #[arg(long)]
    no_alpha_to_coverage: bool,
    /// Samples per cell side of the smooth patch drawn through deformed clumps (1 = faceted, as the paper).
    #[arg(long, default_value_t = RendererConfig::default().refined_tessellation)]
    smooth: u32,
    /// Number of frames to render.
    #[arg(long, default_value_t = 1)]
    frames: u32,
    /// Frames per second of the fixed time step (frame N is at time N / fps).
    #[arg(long, default_value_t = 30.0)]
    fps: f32,
    /// Seed of the terrain, the maps and the clumps, replacing the scene's.
    #[arg(long)]
    seed: Option<u32>,
    /// Grass density in clumps per m² where the extent map is full, replacing the scene's.
    #[arg(long)]
    density: Option<f32>,
    /// Camera preset of the scene (default scene: meadow, overview, closeup, tracks, trail, top); default: the scene's first.
    #[arg(long)]
    camera: Option<String>,
    /// Scene file (TOML, see scenes/); default: the embedded default scene.
    #[arg(long)]
    scene: Option<PathBuf>,
    /// Edge of the square terrain in metres, replacing the scene's (the scene stretched).
    #[arg(long)]
    terrain_size: Option<f32>,
    /// Extra balls rolling on seeded paths, besides the scene's own colliders.
    #[arg(long, default_value_t = 0)]
    extra_colliders: u32,
    /// Spring sweeps per frame (§5.4).
    #[arg(long, default_value_t = SimConfig::default().spring_iterations)]
    springs: u32,
    /// Spring stiffness k in [0, 1], eq. (6).
    #[arg(long, default_value_t = SimConfig::default().stiffness)]
    stiffness: f32,
    /// Heightfield PNG (8- or 16-bit grayscale) replacing the procedural hills; spans the scene's terrain size.
    #[arg(long)]
    heightfield: Option<PathBuf>,
    /// Height in metres of a white heightfield pixel.
    #[arg(long, default_value_t = 6.0)]
    height_scale: f32,
    /// Extent map PNG (grayscale: where and how densely grass grows).
    #[arg(long)]
    extent: Option<PathBuf>,
    /// Direction map PNG (RGB: growth direction, (128, 255, 128) is straight up).
    #[arg(long)]
    direction: Option<PathBuf>,
    /// Messiness map PNG (grayscale: amount of randomness).
    #[arg(long)]
    messiness: Option<PathBuf>,
    /// Clump images (comma-separated RGBA PNGs, square, same power-of-two size) replacing the procedural ones.
    #[arg(long, value_delimiter = ',')]
    grass_textures: Vec<PathBuf>,
    /// Darkening toward the clump base, 0 (none) to 1.
    #[arg(long, default_value_t = LightingConfig::default().self_occlusion)]
    self_occlusion: f32,
    /// Share of light passing through a blade from behind, 0 to 1.
    #[arg(long, default_value_t = LightingConfig::default().translucency)]
    translucency: f32,
    /// Lighting: "volumes" (baked AO and irradiance, paper §6.1) or "flat" (constant sky ambient).
    #[arg(long, default_value = "volumes", value_parser = ["volumes", "flat"])]
    lighting: String,
    /// Environment map for the irradiance: equirectangular .hdr (Radiance RGBE) or .png; default: the procedural sky.
    #[arg(long)]
    env: Option<PathBuf>,
    /// Cache file of the lighting bake (reused when it matches the scene, rebaked otherwise).
    #[arg(long)]
    lighting_cache: Option<PathBuf>,
    /// Lighting volume voxels XxYxZ (default: about 1 m across, 0.5 m up).
    #[arg(long, value_parser = parse_dims)]
    volume_res: Option<(u32, u32, u32)>,
    /// Ray directions per voxel of the lighting bake.
    #[arg(long, default_value_t = LightingConfig::default().directions)]
    bake_directions: u32,
    /// Do not write PNG frames (for timing runs).
    #[arg(long)]
    no_save: bool,
    /// Directory the PNG frames are written to (frame_0000.png, …).
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Also write the frames as an animated PNG (APNG) to this file (alias: --video).
    #[arg(long, alias = "video")]
    apng: Option<PathBuf>,
    /// Use every Nth frame in the animation, at 1/N of the size (keeps previews small).
    #[arg(long, default_value_t = 1)]
    apng_step: u32,
    /// Leave the scene's colliders out (no collision system).
    #[arg(long)]
    no_collisions: bool,
    /// Draw the octree leaves: red = possibly colliding, green = recovering (paper Fig. 8).
    #[arg(long)]
    debug_tiles: bool,
    /// Recovery: "independent" (default, same trajectory at any frame rate) or "paper" (eq. (8) per frame).
    #[arg(long, default_value = "independent", value_parser = ["independent", "paper"])]
    recover: String,
    /// Seconds from the last contact until a clump is a quad again, replacing the scene's.
    #[arg(long)]
    recover_time: Option<f32>,
    /// Refined meshes that can exist at once (the slot pool), replacing the scene's.
    #[arg(long)]
    pool: Option<u32>,
    /// Refined mesh ROWSxCOLUMNS (rows along the height).
    #[arg(long, default_value = "5x3", value_parser = parse_size)]
    refine: (u32, u32),
    /// Texels per side of each distance cube-map face.
    #[arg(long, default_value_t = SimConfig::default().cube_resolution)]
    cube_resolution: u32,
    #[command(flatten)]
    cull: cull_args::CullArgs,
}

fn parse_dims(s: &str) -> Result<(u32, u32, u32), String> {
    let v: Vec<u32> = s
        .split(['x', 'X'])
        .map(|p| p.trim().parse::<u32>().map_err(|e| format!("{p:?} in {s:?}: {e}")))
        .collect::<Result<_, _>>()?;
    match v[..] {
        [x, y, z] => Ok((x, y, z)),
        _ => Err(format!("{s:?} is not XxYxZ, e.g. 64x16x64")),
    }
}

pub(crate) fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("{s:?} is not WIDTHxHEIGHT, e.g. 1280x720"))?;
    let p = |v: &str| v.trim().parse::<u32>().map_err(|e| format!("{v:?} in {s:?}: {e}"));
    let (w, h) = (p(w)?, p(h)?);
    if w == 0 || h == 0 {
        return Err(format!("{s:?}: width and height must be > 0"));
    }
    Ok((w, h))
}

fn main() -> Result<()> {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    match Cli::parse().command {
        Command::Info => info(),
        Command::Bench(args) => bench::bench(*args),
        Command::Render(args) => render(*args),
    }
}

fn info() -> Result<()> {
    let adapters = sward::gpu::list_adapters();
    if adapters.is_empty() {
        bail!("no GPU adapter found; on a machine without a GPU install Mesa's lavapipe (Debian: mesa-vulkan-drivers)");
    }
    for a in adapters {
        println!(
            "{} | {:?} | {:?} | driver {} {}",
            a.name, a.backend, a.device_type, a.driver, a.driver_info
        );
    }
    Ok(())
}

fn render(args: RenderArgs) -> Result<()> {
    if !(args.fps.is_finite() && args.fps > 0.0) {
        bail!("--fps {} must be a positive number", args.fps);
    }
    if args.frames == 0 {
        bail!("--frames must be at least 1");
    }
    let ctx = GpuContext::new_headless()?;
    println!("adapter: {}", ctx.describe());
    if !ctx.has_timestamps() {
        println!("note: adapter has no timestamp queries; GPU ms per pass are not shown");
    }
    let overrides = sward::scene::file::Overrides {
        terrain_size: args.terrain_size,
        seed: args.seed,
    };
    let loaded = match &args.scene {
        Some(path) => sward::scene::file::load_with(path, &overrides)?,
        None => sward::scene::file::parse(
            sward::scene::file::DEFAULT_SCENE,
            "<embedded default scene>",
            std::path::Path::new("."),
            &overrides,
        )?,
    };
    let mut scene = loaded.scene;
    let seed = args.seed.unwrap_or(loaded.field.seed);
    if let Some(path) = &args.heightfield {
        scene.terrain = sward::Terrain::from_png(path, scene.terrain.size, args.height_scale)?;
    }
    if args.extent.is_some() || args.direction.is_some() || args.messiness.is_some() {
        scene.maps = sward::LayoutMaps::from_pngs(
            args.extent.as_deref(),
            args.direction.as_deref(),
            args.messiness.as_deref(),
            &scene.maps,
        )?;
        scene.clear_extent_under_statics();
    }
    scene.add_rolling_balls(args.extra_colliders, seed, args.frames as f32 / args.fps);
    let camera = match &args.camera {
        Some(name) => scene.camera(name)?,
        None => scene.cameras[0].camera,
    };
    let texture_paths = if args.grass_textures.is_empty() {
        &loaded.textures
    } else {
        &args.grass_textures
    };
    let images = if texture_paths.is_empty() {
        GrassImages::procedural(256, 4, seed)?
    } else {
        let paths: Vec<&std::path::Path> = texture_paths.iter().map(|p| p.as_path()).collect();
        GrassImages::from_pngs(&paths)?
    };
    let textures = images.upload(&ctx);
    let config = FieldConfig {
        density: args.density.unwrap_or(loaded.field.density),
        seed,
        ..loaded.field
    };
    let t0 = std::time::Instant::now();
    let field = Field::generate(&ctx, &scene, &config, textures.layers)?;
    println!(
        "field: {} clumps, {} tiles ({} x {}), {} octree nodes, {:.1} MB clump buffer, generated in {:.0} ms",
        field.clump_count,
        field.tiles.len(),
        field.tiles.count.x,
        field.tiles.count.y,
        field.octree.nodes.len(),
        field.clump_bytes() as f64 / 1e6,
        t0.elapsed().as_secs_f64() * 1e3
    );
    let rc = RendererConfig {
        width: args.size.0,
        height: args.size.1,
        msaa: args.msaa,
        alpha_to_coverage: !args.no_alpha_to_coverage,
        refined_tessellation: args.smooth,
        culling: args.cull.config()?,
    };
    let mut renderer = Renderer::new(&ctx, &scene, &field, &textures, rc)?;
    if args.lighting == "volumes" {
        let lc = LightingConfig {
            resolution: args.volume_res.map(|(x, y, z)| glam::UVec3::new(x, y, z)),
            directions: args.bake_directions,
            environment: args
                .env
                .as_ref()
                .or(loaded.environment.as_ref())
                .map(|p| EnvMap::load(p))
                .transpose()?,
            cache: args.lighting_cache.clone(),
            self_occlusion: args.self_occlusion,
            translucency: args.translucency,
        };
        let volumes = sward::lighting::bake(&ctx, &scene, &lc)?;
        println!(
            "lighting: {}x{}x{} voxels, {} directions, {:.2} MB of volumes, {}",
            volumes.resolution.x,
            volumes.resolution.y,
            volumes.resolution.z,
            lc.directions,
            volumes.bytes() as f64 / 1e6,
            if volumes.from_cache {
                "loaded from the cache".to_string()
            } else {
                format!("baked in {:.0} ms", volumes.bake_ms)
            }
        );
        renderer.set_lighting(&ctx, &volumes);
    }
    let mut sim = if args.no_collisions || scene.colliders.is_empty() {
        None
    } else {
        let sc = SimConfig {
            rows: args.refine.0,
            cols: args.refine.1,
            recover_duration: args.recover_time.unwrap_or(loaded.sim.recover_duration),
            recover_mode: if args.recover == "paper" {
                RecoverMode::Paper
            } else {
                RecoverMode::FrameRateIndependent
            },
            pool_capacity: args.pool.unwrap_or(loaded.sim.pool_capacity),
            cube_resolution: args.cube_resolution,
            spring_iterations: args.springs,
            max_colliders: (scene.colliders.len() as u32).clamp(1, 256),
            stiffness: args.stiffness,
            ..loaded.sim
        };
        let mut sim = Simulation::new(&ctx, &field, sc)?;
        for c in &scene.colliders {
            sim.add_collider(&ctx, c.shape.mesh()?)?;
        }
        if rc.culling.gpu {
            let aspect = rc.width as f32 / rc.height as f32;
            sim.set_view(Some(sward::sim::coarse::SimView::new(&camera, aspect)));
        }
        renderer.attach_simulation(&ctx, &field, &textures, &sim)?;
        println!(
            "collisions: {} colliders, {}x{} refined meshes, pool of {} ({:.1} MB GPU), {} texel cube maps",
            scene.colliders.len(),
            sc.rows,
            sc.cols,
            sc.pool_capacity,
            sim.gpu_bytes() as f64 / 1e6,
            sc.cube_resolution
        );
        Some(sim)
    };
    std::fs::create_dir_all(&args.out).with_context(|| format!("creating output directory {}", args.out.display()))?;

    let bar = (args.frames > 1).then(|| {
        let b = ProgressBar::new(args.frames as u64);
        b.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} frames, {elapsed} elapsed, eta {eta} {msg}").unwrap(),
        );
        b
    });
    let options = FrameOptions {
        debug_tiles: args.debug_tiles,
    };
    let mut animation = Vec::new();
    let mut timings: std::collections::BTreeMap<&'static str, Vec<f64>> = Default::default();
    let warmup = (args.frames / 10).min(10);
    let mut peak_pool = 0;
    let dt = 1.0 / args.fps;
    for n in 0..args.frames {
        let time = n as f32 * dt;
        let mut sim_line = String::new();
        let mut sim_passes = Vec::new();
        if let Some(sim) = sim.as_mut() {
            for (i, c) in scene.colliders.iter().enumerate() {
                sim.set_transform(sward::sim::ColliderId(i as u32), c.transform(&scene.terrain, time))?;
            }
            let s = sim.step(&ctx, &field, &scene.wind, time, dt)?;
            peak_pool = peak_pool.max(s.deformed);
            let passes: Vec<String> = s.passes.iter().map(|p| format!("{} {:.3} ms", p.pass, p.ms)).collect();
            sim_passes = s.passes.clone();
            sim_line = format!(
                "\n  collisions: tiles {} colliding / {} recovering / {} skipped out of view, {} clumps tested, {} in contact, {} deformed (pool {}/{}, overflow {}){}{}",
                s.colliding_tiles,
                s.recovering_tiles,
                s.skipped_tiles,
                s.clumps_tested,
                s.contacts,
                s.deformed,
                s.deformed,
                s.pool_capacity,
                s.pool_overflow,
                if passes.is_empty() { "" } else { ", GPU " },
                passes.join(", ")
            );
        }
        let stats = renderer.render_frame(&ctx, &scene, &field, sim.as_ref(), &camera, time, options)?;
        for p in stats.passes.iter().chain(&sim_passes) {
            // Cube maps of rigid colliders are rendered once, in frame 0.
            if n >= warmup || p.pass == "cube maps" {
                timings.entry(p.pass).or_default().push(p.ms);
            }
        }
        let path = args.out.join(format!("frame_{n:04}.png"));
        if !args.no_save {
            renderer.save_png(&ctx, &path)?;
        }
        if args.apng.is_some() && n % args.apng_step.max(1) == 0 {
            let rgba = renderer.read_rgba(&ctx)?;
            animation
                .push(sward::scene::image_io::downsample_rgba(&rgba, rc.width, rc.height, args.apng_step.max(1)).0);
        }
        let passes: Vec<String> = stats
            .passes
            .iter()
            .map(|p| format!("{} {:.3} ms", p.pass, p.ms))
            .collect();
        let cull_line = stats.cull.map_or(String::new(), |c| {
            let k = c.counters;
            format!(
                "\n  culling: tiles {} outside the view, {} occluded ({:.0} % of those in it); clumps of visible tiles: {} deformed, {} LOD, {} outside the view, {} edge-on; refined meshes {}/{} drawn",
                k.tiles_frustum,
                k.tiles_occluded,
                c.occluded_fraction() * 100.0,
                k.clumps_deformed,
                k.clumps_distance,
                k.clumps_frustum,
                k.clumps_edge_on,
                k.refined_drawn,
                k.refined_tested
            )
        });
        let line = format!(
            "frame {n}: t={time:.3}s clumps {}/{} drawn in {} draws, tiles {}/{} visible{}{}{}{cull_line}{sim_line}",
            stats.drawn_clumps,
            stats.clumps,
            stats.grass_draws,
            stats.visible_tiles,
            stats.total_tiles,
            if passes.is_empty() { "" } else { ", GPU " },
            passes.join(", "),
            if args.no_save {
                String::new()
            } else {
                format!(" -> {}", path.display())
            }
        );
        match &bar {
            Some(b) if !b.is_hidden() => {
                b.println(line);
                b.inc(1);
            }
            _ => println!("{line}"),
        }
    }
    if let Some(b) = bar {
        b.finish();
    }
    if sim.is_some() {
        println!("peak pool occupancy: {peak_pool}");
    }
    print_summary(&timings, warmup);
    if let Some(path) = &args.apng {
        let step = args.apng_step.max(1);
        let fps = (args.fps / step as f32).round().max(1.0) as u16;
        sward::scene::image_io::write_apng(path, rc.width / step, rc.height / step, &animation, fps)?;
        println!(
            "animation: {} frames at {fps} fps -> {}",
            animation.len(),
            path.display()
        );
    }
    Ok(())
}

/// Median and 95th percentile of each pass's GPU time over the frames after warm-up.
fn print_summary(timings: &std::collections::BTreeMap<&'static str, Vec<f64>>, warmup: u32) {
    if timings.is_empty() {
        return;
    }
    println!("GPU ms per pass (frames after {warmup} warm-up frames): median / p95");
    let mut total = 0.0;
    for (pass, v) in timings {
        let mut v = v.clone();
        v.sort_by(f64::total_cmp);
        let median = v[v.len() / 2];
        let p95 = v[((v.len() as f64 * 0.95) as usize).min(v.len() - 1)];
        total += median;
        println!("  {pass:<16} {median:8.3} / {p95:8.3}  ({} frames)", v.len());
    }
    println!("  {:<16} {total:8.3}  (sum of medians)", "all passes");
}
