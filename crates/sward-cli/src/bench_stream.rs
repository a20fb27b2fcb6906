//! `sward bench --only stream`: streamed worlds of growing size (issue 17),
//! flown over at a fixed speed. Per world: the resident tiles, the GPU
//! memory of the field (clump pool, the generator's buffers) and per-frame
//! GPU times, the tile generation's own pass and the worst frame against
//! the median.

use crate::summary::{median_p95, median_u32};
use anyhow::{Context, Result};
use sward::render::GrassImages;
use sward::{FrameOptions, GpuContext, GrassLayer, LayerConfig, Renderer, RendererConfig};

/// What the stream sweep is asked for.
pub struct StreamArgs {
    pub worlds: Vec<f32>,
    pub speed: f32,
    pub size: (u32, u32),
    pub msaa: u32,
    pub frames: u32,
    pub warmup: u32,
}

/// One world's results.
pub struct StreamRow {
    pub world: f32,
    pub slots: u32,
    pub capacity: u32,
    pub resident_tiles: u32,
    pub resident_clumps: u32,
    pub clump_bytes: u64,
    pub generator_bytes: u64,
    pub frame_ms: f64,
    pub frame_p95: f64,
    pub frame_max: f64,
    /// GPU ms of the generation pass in frames that generated tiles.
    pub stream_ms: f64,
    pub stream_max: f64,
    pub tiles_per_frame: u32,
    pub tiles_max: u32,
    /// Worst frame with tiles generated, minus the median frame.
    pub worst_over_median: f64,
    /// CPU ms of a frame's prepare (the streaming update among it): median, max.
    pub prepare_ms: f64,
    pub prepare_max: f64,
    pub setup_s: f64,
}

/// Runs the sweep, one world after the other.
pub fn run(ctx: &GpuContext, a: &StreamArgs) -> Result<Vec<StreamRow>> {
    a.worlds
        .iter()
        .map(|&w| world(ctx, a, w).with_context(|| format!("benchmark stream: a {w} m world")))
        .collect()
}

fn world(ctx: &GpuContext, a: &StreamArgs, size: f32) -> Result<StreamRow> {
    let t0 = std::time::Instant::now();
    let overrides = sward::scene::file::Overrides {
        terrain_size: Some(size),
        seed: Some(1),
        stream: true,
        ..Default::default()
    };
    let loaded = sward::scene::file::parse(
        sward::scene::file::DEFAULT_SCENE,
        "<embedded default scene>",
        std::path::Path::new("."),
        &overrides,
    )?;
    let mut scene = loaded.scene;
    // The flight is what is measured: no colliders in the way.
    scene.colliders.clear();
    let textures = GrassImages::procedural(256, sward::render::textures::DEFAULT_LAYERS, 1)?.upload(ctx);
    let field = sward::Field::generate(ctx, &scene, &loaded.field, textures.layers)?;
    let rc = RendererConfig {
        width: a.size.0,
        height: a.size.1,
        msaa: a.msaa,
    };
    let mut renderer = Renderer::new(ctx, &scene, rc)?;
    let config = LayerConfig {
        field: loaded.field,
        sim: Some(sward::SimConfig {
            max_colliders: 1,
            max_shapes: 1,
            ..loaded.sim
        }),
        ..Default::default()
    };
    let mut layer = GrassLayer::from_parts(ctx, &scene, field, textures, renderer.layer_targets(), config)?;
    let setup_s = t0.elapsed().as_secs_f64();
    let fps = 60.0;
    let (mut stats, mut prepare) = (Vec::new(), Vec::new());
    for n in 0..a.frames + a.warmup {
        let t = n as f32 / fps;
        let camera = scene.flight_camera(a.speed, t);
        renderer.render_frame(ctx, &scene, &mut layer, &camera, t, 1.0 / fps, FrameOptions::default())?;
        if n >= a.warmup {
            prepare.push(renderer.last_cpu_times().prepare_ms);
        }
        renderer.limit_frames_in_flight(ctx, 2)?;
        stats.extend(layer.drain_stats());
    }
    ctx.wait_idle()?;
    if let Ok(last) = layer.wait_for_stats() {
        if stats.last().is_none_or(|(i, _)| *i < last.0) {
            stats.push(last);
        }
    }
    let timed: Vec<&sward::FrameStats> = stats
        .iter()
        .filter(|(i, _)| *i >= a.warmup as u64)
        .map(|(_, s)| s)
        .collect();
    let frame: Vec<f64> = timed.iter().map(|s| s.passes.iter().map(|p| p.ms).sum()).collect();
    let generating: Vec<(f64, f64, u32)> = timed
        .iter()
        .zip(&frame)
        .filter(|(s, _)| s.tiles_generated > 0)
        .map(|(s, f)| (*f, s.pass_ms("stream").unwrap_or(0.0), s.tiles_generated))
        .collect();
    let (frame_ms, frame_p95) = median_p95(&frame);
    let stream: Vec<f64> = generating.iter().map(|g| g.1).collect();
    let tiles: Vec<u32> = timed.iter().map(|s| s.tiles_generated).collect();
    let field = layer.field();
    let s = field.stream().expect("a streamed field");
    Ok(StreamRow {
        world: size,
        slots: s.slots(),
        capacity: s.capacity(),
        resident_tiles: median_u32(&timed.iter().map(|s| s.total_tiles).collect::<Vec<_>>()),
        resident_clumps: median_u32(&timed.iter().map(|s| s.clumps).collect::<Vec<_>>()),
        clump_bytes: field.clump_bytes(),
        generator_bytes: field.stream_bytes(),
        frame_ms,
        frame_p95,
        frame_max: frame.iter().copied().fold(0.0, f64::max),
        stream_ms: median_p95(&stream).0,
        stream_max: stream.iter().copied().fold(0.0, f64::max),
        tiles_per_frame: median_u32(&tiles),
        tiles_max: tiles.iter().copied().max().unwrap_or(0),
        worst_over_median: generating.iter().map(|g| g.0).fold(frame_ms, f64::max) - frame_ms,
        prepare_ms: median_p95(&prepare).0,
        prepare_max: prepare.iter().copied().fold(0.0, f64::max),
        setup_s,
    })
}

/// The sweep's Markdown section.
pub fn markdown(a: &StreamArgs, rows: &[StreamRow]) -> String {
    let mut md = format!(
        "\n## Streamed worlds (flight at {} m/s, {}x{} {}x MSAA, flat lighting, {} frames after {} warm-up)\n\n",
        a.speed, a.size.0, a.size.1, a.msaa, a.frames, a.warmup
    );
    md.push_str("| world (m) | tile slots x clumps | resident tiles / clumps | clump pool MB | generator MB | frame GPU ms median / p95 / max | stream pass ms median / max | tiles per frame median / max | worst generating frame − median (ms) | CPU prepare ms median / max | set-up s |\n");
    md.push_str("|---|---|---|---|---|---|---|---|---|---|---|\n");
    for r in rows {
        md.push_str(&format!(
            "| {} | {} x {} | {} / {} | {:.1} | {:.1} | {:.3} / {:.3} / {:.3} | {:.3} / {:.3} | {} / {} | {:.3} | {:.3} / {:.3} | {:.1} |\n",
            r.world,
            r.slots,
            r.capacity,
            r.resident_tiles,
            r.resident_clumps,
            r.clump_bytes as f64 / 1e6,
            r.generator_bytes as f64 / 1e6,
            r.frame_ms,
            r.frame_p95,
            r.frame_max,
            r.stream_ms,
            r.stream_max,
            r.tiles_per_frame,
            r.tiles_max,
            r.worst_over_median,
            r.prepare_ms,
            r.prepare_max,
            r.setup_s
        ));
    }
    md
}
