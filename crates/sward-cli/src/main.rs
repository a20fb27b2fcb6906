//! `sward`: render the responsive grass layer headless, list adapters.

mod bench;
mod bench_edits;
mod bench_report;
mod bench_stream;
mod ceilings;
mod cull_args;
mod plot;
mod setup;
mod summary;
mod view;

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use sward::FrameOptions;
use sward::GpuContext;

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
    /// Open a window on a scene: fly around, roll a ball through the grass, debug views, HUD; or play an input script.
    #[command(after_help = view::help())]
    View(Box<view::ViewArgs>),
    /// List the GPU adapters wgpu can see.
    Info,
    /// Sweep clump and collider counts; per-pass GPU times (median, p95) to JSON and Markdown.
    Bench(Box<bench::BenchArgs>),
}

#[derive(clap::Args)]
struct RenderArgs {
    #[command(flatten)]
    scene: setup::SceneArgs,
    /// Number of frames to render.
    #[arg(long, default_value_t = 1)]
    frames: u32,
    /// Frames per second of the fixed time step (frame N is at time N / fps).
    #[arg(long, default_value_t = 30.0)]
    fps: f32,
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
    /// Draw the octree leaves: red = possibly colliding, green = recovering (paper Fig. 8).
    #[arg(long)]
    debug_tiles: bool,
    /// A debug view of the frame.
    #[arg(long, value_enum)]
    debug_view: Option<DebugViewArg>,
    /// Fly the camera over the terrain at this speed (m/s) instead of the preset: 3 m up, out across the terrain and back (with --world, a flight over a streamed world).
    #[arg(long, conflicts_with = "camera")]
    fly: Option<f32>,
}

/// `--debug-view`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum DebugViewArg {
    /// Every pixel where the terrain is visible painted magenta (255, 0, 255); prints its share of the frame's lower half.
    BareGround,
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
    // gpu_allocator warns of "leaks" when wgpu drops a device after an
    // allocation failed: wgpu's internals, not the user's to act on.
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn,gpu_allocator=error")).init();
    match Cli::parse().command {
        Command::Info => info(),
        Command::Bench(args) => bench::bench(*args),
        Command::Render(args) => render(*args),
        Command::View(args) => view::view(*args),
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
    check_render_args(&args)?;
    let ctx = GpuContext::new_headless()?;
    println!("adapter: {}", ctx.describe());
    if !ctx.has_timestamps() {
        println!("note: adapter has no timestamp queries; GPU ms per pass are not shown");
    }
    let opts = setup::SetupOptions {
        duration: args.frames as f32 / args.fps,
        own_colliders: 0,
        scene_colliders: true,
        editable: false,
    };
    let mut world = setup::build(&ctx, &args.scene, &opts)?;
    let bar = (args.frames > 1).then(|| {
        let b = ProgressBar::new(args.frames as u64);
        b.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} frames, {elapsed} elapsed, eta {eta} {msg}").unwrap(),
        );
        b
    });
    let mut report = Report {
        warmup: (args.frames / 10).min(10) as u64,
        ..Default::default()
    };
    let animation = render_frames(&ctx, &args, &mut world, &mut report, bar.as_ref())?;
    if let Some(b) = bar {
        b.finish();
    }
    if world.layer.simulation().is_some() {
        println!("peak pool occupancy: {}", report.peak_pool);
    }
    print_summary(&report.timings, report.warmup as u32);
    if let Some(path) = &args.apng {
        let rc = world.renderer.config();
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

/// Rejects bad options and unwritable outputs before any long work.
fn check_render_args(args: &RenderArgs) -> Result<()> {
    if !(args.fps.is_finite() && args.fps > 0.0) {
        bail!("--fps {} must be a positive number", args.fps);
    }
    if args.frames == 0 {
        bail!("--frames must be at least 1");
    }
    if let Some(v) = args.fly {
        if !(v.is_finite() && v > 0.0 && v <= 10_000.0) {
            bail!("--fly {v} must be a speed in m/s in (0, 10000]");
        }
    }
    if !args.no_save {
        std::fs::create_dir_all(&args.out)
            .with_context(|| format!("cannot create the output folder {}", args.out.display()))?;
        sward::scene::image_io::check_writable(&args.out.join("frame_0000.png"))?;
    }
    if let Some(path) = &args.apng {
        sward::scene::image_io::check_writable(path).context("--apng")?;
    }
    Ok(())
}

/// The frame loop of `sward render`: frame N at N / fps, two frames in
/// flight, PNGs and statistics as they come. Returns the animation frames.
fn render_frames(
    ctx: &GpuContext,
    args: &RenderArgs,
    world: &mut setup::World,
    report: &mut Report,
    bar: Option<&ProgressBar>,
) -> Result<Vec<Vec<u8>>> {
    let rc = world.renderer.config();
    let options = FrameOptions {
        debug_tiles: args.debug_tiles,
        bare_ground: args.debug_view == Some(DebugViewArg::BareGround),
        ..Default::default()
    };
    let mut animation = Vec::new();
    let dt = 1.0 / args.fps;
    for n in 0..args.frames {
        let time = n as f32 * dt;
        world.move_scene_colliders(time)?;
        if let Some(speed) = args.fly {
            world.camera = world.scene.flight_camera(speed, time);
        }
        let w = &mut *world;
        w.renderer
            .render_frame(ctx, &w.scene, &mut w.layer, &w.camera, time, dt, options)?;
        // Two frames in flight, as a swapchain would allow.
        w.renderer.limit_frames_in_flight(ctx, 2)?;
        if !args.no_save {
            w.renderer.save_png(ctx, &args.out.join(format!("frame_{n:04}.png")))?;
        }
        if options.bare_ground {
            let rgba = w.renderer.read_rgba(ctx)?;
            let f = sward::demo::bare_ground_fraction(&rgba, rc.width, rc.height);
            let kind = if rc.msaa > 1 {
                "pixels wholly terrain; --msaa 1 counts every terrain pixel"
            } else {
                "one sample per pixel"
            };
            let line = format!("frame {n}: bare ground {:.2}% of the lower half ({kind})", f * 100.0);
            match bar {
                Some(b) if !b.is_hidden() => b.println(line),
                _ => println!("{line}"),
            }
        }
        if args.apng.is_some() && n % args.apng_step.max(1) == 0 {
            let rgba = w.renderer.read_rgba(ctx)?;
            animation
                .push(sward::scene::image_io::downsample_rgba(&rgba, rc.width, rc.height, args.apng_step.max(1)).0);
        }
        // Statistics arrive a frame or more late; each is printed when it does.
        for (i, stats) in w.layer.drain_stats() {
            report.frame(i, &stats, dt, &args.out, args.no_save, bar);
        }
        if let Some(b) = bar {
            b.inc(1);
        }
    }
    if let Ok((i, stats)) = world.layer.wait_for_stats() {
        if report.printed.is_none_or(|p| i > p) {
            report.frame(i, &stats, dt, &args.out, args.no_save, bar);
        }
    }
    Ok(animation)
}

/// What `sward render` prints per frame and sums up at the end.
#[derive(Default)]
struct Report {
    warmup: u64,
    peak_pool: u32,
    printed: Option<u64>,
    timings: std::collections::BTreeMap<&'static str, Vec<f64>>,
}

impl Report {
    /// Prints frame `n`'s line (its statistics came back from the GPU) and keeps its pass times.
    fn frame(
        &mut self,
        n: u64,
        stats: &sward::FrameStats,
        dt: f32,
        out: &std::path::Path,
        no_save: bool,
        bar: Option<&ProgressBar>,
    ) {
        self.printed = Some(n);
        for p in &stats.passes {
            // Cube maps and distance volumes of rigid colliders are made
            // once, in frame 0.
            if n >= self.warmup || matches!(p.pass, "cube maps" | "distance volumes") {
                self.timings.entry(p.pass).or_default().push(p.ms);
            }
        }
        if let Some(s) = &stats.sim {
            self.peak_pool = self.peak_pool.max(s.deformed);
        }
        let saved = match no_save {
            true => String::new(),
            false => format!(" -> {}", out.join(format!("frame_{n:04}.png")).display()),
        };
        let line = format!("frame {n}: t={:.3}s{saved}, {stats}", n as f32 * dt);
        match bar {
            Some(b) if !b.is_hidden() => b.println(line),
            _ => println!("{line}"),
        }
    }
}

/// Median and 95th percentile of each pass's GPU time over the frames after warm-up.
fn print_summary(timings: &std::collections::BTreeMap<&'static str, Vec<f64>>, warmup: u32) {
    if timings.is_empty() {
        return;
    }
    println!("GPU ms per pass (frames after {warmup} warm-up frames): median / p95");
    let mut total = 0.0;
    for (pass, v) in timings {
        let (median, p95) = summary::median_p95(v);
        total += median;
        println!("  {pass:<16} {median:8.3} / {p95:8.3}  ({} frames)", v.len());
    }
    println!("  {:<16} {total:8.3}  (sum of medians)", "all passes");
}
