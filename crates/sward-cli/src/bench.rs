//! `sward bench`: sweeps of the default scene over clump count and collider
//! count with a fixed time step; per-pass GPU time (median, p95 after
//! warm-up) from timestamp queries, CPU coarse-phase time, GPU memory.
//! Writes JSON and a Markdown table.

use anyhow::{Context, Result};
use std::fmt::Write as _;
use std::path::PathBuf;
use sward::lighting::LightingConfig;
use sward::render::{FrameOptions, GrassImages};
use sward::{Field, FieldConfig, GpuContext, Renderer, RendererConfig, Scene, SimConfig, Simulation};

#[derive(clap::Args)]
pub struct BenchArgs {
    /// Clump counts to sweep (approximate: the default scene's terrain is sized to give them).
    #[arg(long, value_delimiter = ',', default_value = "60000,250000,1000000,4000000")]
    clumps: Vec<u64>,
    /// Collider counts to sweep at the first clump count of --collider-sweep-clumps.
    #[arg(long, value_delimiter = ',', default_value = "1,4,16,64,256")]
    colliders: Vec<u32>,
    /// Clump count of the collider sweep.
    #[arg(long, default_value_t = 1_000_000)]
    collider_sweep_clumps: u64,
    /// Frame size WIDTHxHEIGHT.
    #[arg(long, default_value = "1920x1080", value_parser = crate::parse_size)]
    size: (u32, u32),
    /// MSAA samples.
    #[arg(long, default_value_t = 4)]
    msaa: u32,
    /// Timed frames per configuration.
    #[arg(long, default_value_t = 60)]
    frames: u32,
    /// Untimed warm-up frames per configuration.
    #[arg(long, default_value_t = 10)]
    warmup: u32,
    /// Output folder (bench.json, bench.md).
    #[arg(long, default_value = "out/bench")]
    out: PathBuf,
    /// A tiny sweep (seconds on a software adapter), for CI.
    #[arg(long)]
    quick: bool,
}

/// One configuration's results.
struct Row {
    name: String,
    clumps: u32,
    colliders: u32,
    passes: Vec<(&'static str, f64, f64)>,
    frame_ms: f64,
    coarse_ms: f64,
    peak_deformed: u32,
    gpu_bytes: u64,
}

fn median_p95(v: &mut [f64]) -> (f64, f64) {
    v.sort_by(f64::total_cmp);
    let m = v[v.len() / 2];
    let p = v[((v.len() as f64 * 0.95) as usize).min(v.len() - 1)];
    (m, p)
}

/// Edge of the default scene's terrain that gives about `clumps` clumps at density 24.
fn terrain_for(clumps: u64) -> f32 {
    // Measured: 64 m gives 74.8k clumps (extent covers ~76 % of the area).
    (64.0 * (clumps as f64 / 74_800.0).sqrt()).clamp(8.0, 8192.0) as f32
}

fn run_config(ctx: &GpuContext, a: &BenchArgs, name: String, clumps: u64, colliders: u32) -> Result<Row> {
    let size = terrain_for(clumps);
    let mut scene = Scene::default_scene_sized(1, size)?;
    let extra = colliders.saturating_sub(scene.colliders.len() as u32);
    scene.colliders.truncate(colliders as usize);
    let frames = a.frames + a.warmup;
    let fps = 60.0;
    scene.add_rolling_balls(extra, 7, frames as f32 / fps);
    let textures = GrassImages::procedural(256, 4, 1)?.upload(ctx);
    let field = Field::generate(ctx, &scene, &FieldConfig::default(), textures.layers)?;
    let rc = RendererConfig {
        width: a.size.0,
        height: a.size.1,
        msaa: a.msaa,
        alpha_to_coverage: true,
        ..Default::default()
    };
    let mut renderer = Renderer::new(ctx, &scene, &field, &textures, rc)?;
    let lighting = LightingConfig {
        directions: 32,
        ..Default::default()
    };
    let volumes = sward::lighting::bake(ctx, &scene, &lighting)?;
    renderer.set_lighting(ctx, &volumes);
    let sc = SimConfig {
        max_colliders: (scene.colliders.len() as u32).clamp(1, 256),
        ..Default::default()
    };
    let mut sim = Simulation::new(ctx, &field, sc)?;
    for c in &scene.colliders {
        sim.add_collider(ctx, c.shape.mesh()?)?;
    }
    renderer.attach_simulation(ctx, &field, &textures, &sim)?;
    // The whole field in view, so the draw cost follows the clump count.
    let h = |x: f32, z: f32| scene.terrain.height(glam::Vec2::new(x, z));
    let camera = sward::Camera {
        far: size * 4.0,
        ..sward::Camera::look_at(
            glam::Vec3::new(-0.6 * size, h(0.0, 0.0) + 0.4 * size, 0.6 * size),
            glam::Vec3::new(0.0, h(0.0, 0.0), 0.0),
        )
    };
    let mut timings: std::collections::BTreeMap<&'static str, Vec<f64>> = Default::default();
    let (mut frame, mut coarse, mut peak) = (Vec::new(), Vec::new(), 0);
    for n in 0..frames {
        let t = n as f32 / fps;
        for (i, c) in scene.colliders.iter().enumerate() {
            sim.set_transform(sward::sim::ColliderId(i as u32), c.transform(&scene.terrain, t))?;
        }
        let s = sim.step(ctx, &field, &scene.wind, t, 1.0 / fps)?;
        let r = renderer.render_frame(ctx, &scene, &field, Some(&sim), &camera, t, FrameOptions::default())?;
        peak = peak.max(s.deformed);
        if n >= a.warmup {
            let mut total = 0.0;
            for p in s.passes.iter().chain(&r.passes) {
                timings.entry(p.pass).or_default().push(p.ms);
                total += p.ms;
            }
            frame.push(total);
            coarse.push(s.coarse_ms);
        }
    }
    let passes = timings
        .iter_mut()
        .map(|(k, v)| {
            let (m, p) = median_p95(v);
            (*k, m, p)
        })
        .collect();
    let gpu_bytes = field.clump_bytes() + sim.gpu_bytes() + volumes.bytes();
    Ok(Row {
        name,
        clumps: field.clump_count,
        colliders: scene.colliders.len() as u32,
        passes,
        frame_ms: if frame.is_empty() {
            0.0
        } else {
            median_p95(&mut frame).0
        },
        coarse_ms: if coarse.is_empty() {
            0.0
        } else {
            median_p95(&mut coarse).0
        },
        peak_deformed: peak,
        gpu_bytes,
    })
}

pub fn bench(mut a: BenchArgs) -> Result<()> {
    if a.quick {
        a.clumps = vec![5_000, 20_000];
        a.colliders = vec![1, 4];
        a.collider_sweep_clumps = 5_000;
        a.size = (160, 90);
        a.frames = 3;
        a.warmup = 1;
    }
    let ctx = GpuContext::new_headless()?;
    println!("adapter: {}", ctx.describe());
    if !ctx.has_timestamps() {
        println!("note: no timestamp queries on this adapter: GPU times are not measured");
    }
    let mut configs: Vec<(String, u64, u32)> = a.clumps.iter().map(|&c| (format!("clumps {c}"), c, 2)).collect();
    configs.extend(
        a.colliders
            .iter()
            .map(|&n| (format!("colliders {n}"), a.collider_sweep_clumps, n)),
    );
    let bar = indicatif::ProgressBar::new(configs.len() as u64);
    let mut rows = Vec::new();
    for (name, clumps, colliders) in configs {
        bar.set_message(name.clone());
        let row = run_config(&ctx, &a, name.clone(), clumps, colliders).with_context(|| format!("benchmark {name}"))?;
        bar.inc(1);
        rows.push(row);
    }
    bar.finish_and_clear();
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let md = markdown(&ctx, &a, &rows);
    std::fs::write(a.out.join("bench.md"), &md)?;
    std::fs::write(a.out.join("bench.json"), json(&ctx, &a, &rows))?;
    print!("{md}");
    println!("-> {}", a.out.display());
    Ok(())
}

fn markdown(ctx: &GpuContext, a: &BenchArgs, rows: &[Row]) -> String {
    let mut passes: Vec<&str> = rows.iter().flat_map(|r| r.passes.iter().map(|p| p.0)).collect();
    passes.sort();
    passes.dedup();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Adapter: {}; {}x{}, {}x MSAA, {} frames after {} warm-up; GPU ms median (p95).\n",
        ctx.describe(),
        a.size.0,
        a.size.1,
        a.msaa,
        a.frames,
        a.warmup
    );
    let _ = write!(s, "| config | clumps | colliders | frame GPU ms |");
    for p in &passes {
        let _ = write!(s, " {p} |");
    }
    let _ = writeln!(s, " coarse CPU ms | peak deformed | GPU MB |");
    let _ = writeln!(s, "|{}", "---|".repeat(passes.len() + 7));
    for r in rows {
        let _ = write!(s, "| {} | {} | {} | {:.3} |", r.name, r.clumps, r.colliders, r.frame_ms);
        for p in &passes {
            match r.passes.iter().find(|x| x.0 == *p) {
                Some((_, m, q)) => {
                    let _ = write!(s, " {m:.3} ({q:.3}) |");
                }
                None => s.push_str(" – |"),
            }
        }
        let _ = writeln!(
            s,
            " {:.3} | {} | {:.1} |",
            r.coarse_ms,
            r.peak_deformed,
            r.gpu_bytes as f64 / 1e6
        );
    }
    s
}

fn json(ctx: &GpuContext, a: &BenchArgs, rows: &[Row]) -> String {
    let esc = |t: &str| t.replace('\\', "\\\\").replace('"', "\\\"");
    let mut s = format!(
        "{{\n  \"adapter\": \"{}\",\n  \"size\": [{}, {}],\n  \"msaa\": {},\n  \"frames\": {},\n  \"warmup\": {},\n  \"configs\": [\n",
        esc(&ctx.describe()),
        a.size.0,
        a.size.1,
        a.msaa,
        a.frames,
        a.warmup
    );
    for (i, r) in rows.iter().enumerate() {
        let passes: Vec<String> = r
            .passes
            .iter()
            .map(|(p, m, q)| format!("\"{p}\": {{\"median_ms\": {m}, \"p95_ms\": {q}}}"))
            .collect();
        let _ = writeln!(
            s,
            "    {{\"name\": \"{}\", \"clumps\": {}, \"colliders\": {}, \"frame_gpu_ms\": {}, \"coarse_cpu_ms\": {}, \"peak_deformed\": {}, \"gpu_bytes\": {}, \"passes\": {{{}}}}}{}",
            esc(&r.name),
            r.clumps,
            r.colliders,
            r.frame_ms,
            r.coarse_ms,
            r.peak_deformed,
            r.gpu_bytes,
            passes.join(", "),
            if i + 1 < rows.len() { "," } else { "" }
        );
    }
    s.push_str("  ]\n}\n");
    s
}
