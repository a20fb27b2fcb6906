//! `sward bench`: sweeps over clump count, collider count, resolution and
//! MSAA, the baselines side by side (no coarse phase, bounding-sphere
//! colliders, the paper's recovery, the paper's configuration), the culling
//! stages, and the card's ceilings. Scripted scenes with a fixed time step;
//! per-pass GPU time from timestamp queries (median, p95 after warm-up), the
//! coarse phase's CPU time, GPU memory. Writes bench.json, bench.md and PNG
//! plots.

use crate::bench_report as report;
use crate::ceilings;
use crate::summary::{median_p95, median_u32};
use anyhow::{Context, Result};
use std::path::PathBuf;
use sward::base::collider::ColliderMesh;
use sward::lighting::LightingConfig;
use sward::render::GrassImages;
use sward::scene::motion;
use sward::sim::{ColliderId, ColliderModel, RecoverMode};
use sward::visibility::CullConfig;
use sward::{
    Field, FieldConfig, FrameOptions, GpuContext, GrassLayer, LayerConfig, Renderer, RendererConfig, Scene, SimConfig,
};

/// The sweeps `--only` can pick.
pub const SWEEPS: &[&str] = &[
    "clumps",
    "colliders",
    "resolution",
    "msaa",
    "baselines",
    "culling",
    "loop",
    "contact",
    "ceilings",
    "stream",
    "edits",
];

#[derive(clap::Args)]
pub struct BenchArgs {
    /// Clump counts to sweep (approximate: the default scene's terrain is sized to give them).
    #[arg(long, value_delimiter = ',', default_value = "60000,250000,1000000,4000000,16000000")]
    clumps: Vec<u64>,
    /// Collider counts to sweep at --collider-sweep-clumps.
    #[arg(long, value_delimiter = ',', default_value = "1,16,256,1024,4096")]
    colliders: Vec<u32>,
    /// Clump count of the collider sweep.
    #[arg(long, default_value_t = 1_000_000)]
    collider_sweep_clumps: u64,
    /// Frame sizes of the resolution sweep (paper scene).
    #[arg(long, value_delimiter = ',', value_parser = crate::parse_size,
          default_value = "1280x720,1920x1080,2560x1440,3840x2160")]
    resolutions: Vec<(u32, u32)>,
    /// Sample counts of the MSAA sweep (paper scene).
    #[arg(long, value_delimiter = ',', default_value = "1,2,4,8")]
    msaa_sweep: Vec<u32>,
    /// Clump counts of the culling-stage comparison (ground-level camera).
    #[arg(long, value_delimiter = ',', default_value = "4000000,16000000")]
    culling_clumps: Vec<u64>,
    /// World edges (m) of the streamed-world sweep, flown over at --fly-speed.
    #[arg(long, value_delimiter = ',', default_value = "1024,4096,16384")]
    worlds: Vec<f32>,
    /// Flight speed (m/s) of the streamed-world sweep.
    #[arg(long, default_value_t = 20.0)]
    fly_speed: f32,
    /// Sweeps to run (default: all): clumps, colliders, resolution, msaa, baselines, culling, loop, ceilings, stream, edits.
    #[arg(long, value_delimiter = ',')]
    only: Vec<String>,
    /// Of those sweeps, only the configurations whose names contain one of these (separated by `;`, as names hold commas; `=NAME` for exactly NAME).
    #[arg(long, value_delimiter = ';')]
    cases: Vec<String>,
    /// Frame size WIDTHxHEIGHT of every sweep but the resolution sweep.
    #[arg(long, default_value = "1920x1080", value_parser = crate::parse_size)]
    size: (u32, u32),
    /// MSAA samples of every sweep but the MSAA sweep.
    #[arg(long, default_value_t = 4)]
    msaa: u32,
    /// Timed frames per configuration.
    #[arg(long, default_value_t = 60)]
    frames: u32,
    /// Untimed warm-up frames per configuration.
    #[arg(long, default_value_t = 10)]
    warmup: u32,
    /// Output folder (bench.json, bench.md, *.png).
    #[arg(long, default_value = "out/bench")]
    out: PathBuf,
    /// A tiny sweep (seconds on a software adapter), for CI.
    #[arg(long)]
    quick: bool,
}

/// Where the camera looks from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum View {
    /// High above a corner: the whole field in view (draw cost follows the clump count).
    Overview,
    /// 2 m above the ground, across the field: what a player sees.
    Ground,
}

/// One benchmarked configuration.
#[derive(Clone, Debug)]
pub struct Variant {
    pub group: &'static str,
    pub name: String,
    pub clumps: u64,
    pub colliders: u32,
    pub size: (u32, u32),
    pub msaa: u32,
    pub culling: CullConfig,
    pub sim: SimConfig,
    pub view: View,
    /// Measure how far blades end up inside the true collider shapes.
    pub penetration: bool,
    /// Colliders of this shape and motion instead of the scene's (the
    /// contact sweep).
    pub contact: Option<ContactCase>,
    /// Wait for each frame's statistics before the next (how the frame
    /// loop ran before the layer: a baseline of the "loop" sweep).
    pub blocking: bool,
}

/// A shape and motion of the contact sweep: [`CONTACT_LANES`] colliders
/// crossing the field's middle side by side.
#[derive(Clone, Debug)]
pub struct ContactCase {
    pub shape: motion::Shape,
    pub motion: motion::Motion,
    /// Uniform scale.
    pub scale: f32,
    /// Ground speed, m/s.
    pub speed: f32,
    /// Direction of travel, radians from +x (a sliding shape faces it).
    pub heading: f32,
    /// The mesh the simulation gets instead of the shape's own (its maps
    /// are rendered from it); the check stays against the true shape.
    pub map_mesh: Option<ColliderMesh>,
}

/// Colliders of a contact case: parallel lanes 3 m apart, so one step's
/// readback holds enough clumps in contact for its shares to mean something.
const CONTACT_LANES: u32 = 16;

impl ContactCase {
    /// The colliders: lane `k` of [`CONTACT_LANES`] over `duration` s,
    /// the lanes centred on the field's middle.
    fn colliders(&self, duration: f32) -> Vec<motion::ScriptedCollider> {
        let dir = glam::Vec2::from_angle(self.heading);
        let half = dir * self.speed * duration * 0.5;
        (0..CONTACT_LANES)
            .map(|k| {
                let side = dir.perp() * 3.0 * (k as f32 - (CONTACT_LANES - 1) as f32 * 0.5);
                motion::ScriptedCollider {
                    name: format!("contact {k}"),
                    shape: self.shape.clone(),
                    motion: self.motion,
                    keys: vec![(0.0, side - half), (duration, side + half)],
                    lift: 0.0,
                    scale: self.scale,
                }
            })
            .collect()
    }
}

/// One configuration's results.
pub struct Row {
    pub variant: Variant,
    pub clumps: u32,
    pub colliders: u32,
    pub passes: Vec<(&'static str, f64, f64)>,
    pub frame_ms: f64,
    pub sim_ms: f64,
    pub coarse_ms: f64,
    pub peak_deformed: u32,
    pub gpu_bytes: u64,
    pub clump_bytes: u64,
    pub cull_list_bytes: u64,
    /// Medians of the work counts: clumps tested by collision, visited by recover, drawn as quads.
    pub tested: u32,
    pub recovering: u32,
    pub drawn: u32,
    /// Median clumps the cull kernel tested (those of frustum-visible, unoccluded tiles).
    pub cull_tested: u32,
    /// Median CPU ms of a frame's prepare and recording (the layer's and the host's passes).
    pub cpu_ms: f64,
    /// Median CPU ms of its `queue.submit`.
    pub submit_ms: f64,
    /// Frames per second of the timed frames, wall clock, no vsync.
    pub loop_fps: f64,
    pub penetration: Option<report::Penetration>,
}

impl Row {
    pub fn pass(&self, name: &str) -> Option<f64> {
        self.passes.iter().find(|p| p.0 == name).map(|p| p.1)
    }
}

/// Edge of the default scene's terrain that gives about `clumps` clumps at density 24.
fn terrain_for(clumps: u64) -> f32 {
    // Measured: 64 m gives 74.8k clumps (extent covers ~76 % of the area).
    (64.0 * (clumps as f64 / 74_800.0).sqrt()).clamp(8.0, 8192.0) as f32
}

fn camera_for(scene: &Scene, size: f32, view: View) -> sward::Camera {
    let h = |x: f32, z: f32| scene.terrain.height(glam::Vec2::new(x, z));
    match view {
        View::Overview => sward::Camera {
            far: size * 4.0,
            ..sward::Camera::look_at(
                glam::Vec3::new(-0.6 * size, h(0.0, 0.0) + 0.4 * size, 0.6 * size),
                glam::Vec3::new(0.0, h(0.0, 0.0), 0.0),
            )
        },
        View::Ground => {
            let (x, z) = (-0.3 * size, 0.3 * size);
            sward::Camera {
                far: size * 1.5,
                ..sward::Camera::look_at(
                    glam::Vec3::new(x, h(x, z) + 2.0, z),
                    glam::Vec3::new(0.3 * size, h(0.0, 0.0), -0.3 * size),
                )
            }
        }
    }
}

/// One configuration's scene, host and grass layer, lit, with its colliders.
struct Bench {
    scene: Scene,
    renderer: Renderer,
    layer: GrassLayer,
    volumes: sward::lighting::LightingVolumes,
    camera: sward::Camera,
}

/// What the frame loop measured.
#[derive(Default)]
struct Samples {
    stats: Vec<(u64, sward::FrameStats)>,
    cpu: Vec<f64>,
    submit: Vec<f64>,
    /// Wall seconds of the timed frames.
    wall: f64,
    /// Time of the last frame.
    t: f32,
}

fn run_variant(ctx: &GpuContext, a: &BenchArgs, v: &Variant) -> Result<Row> {
    let mut b = build_variant(ctx, a, v)?;
    let samples = run_frames(ctx, a, v, &mut b)?;
    summarise(ctx, a, v, &b, samples)
}

fn build_variant(ctx: &GpuContext, a: &BenchArgs, v: &Variant) -> Result<Bench> {
    let size = terrain_for(v.clumps);
    let mut scene = Scene::default_scene_sized(1, size)?;
    if let Some(c) = &v.contact {
        scene.colliders = c.colliders((a.frames + a.warmup) as f32 / 60.0);
    }
    let extra = v.colliders.saturating_sub(scene.colliders.len() as u32);
    scene.colliders.truncate(v.colliders as usize);
    let frames = a.frames + a.warmup;
    let fps = 60.0;
    scene.add_rolling_balls(extra, 7, frames as f32 / fps);
    let textures = GrassImages::procedural(256, sward::render::textures::DEFAULT_LAYERS, 1)?.upload(ctx);
    let field = Field::generate(ctx, &scene, &FieldConfig::default(), textures.layers)?;
    let rc = RendererConfig {
        width: v.size.0,
        height: v.size.1,
        msaa: v.msaa,
    };
    let mut renderer = Renderer::new(ctx, &scene, rc)?;
    let config = LayerConfig {
        sim: Some(SimConfig {
            max_colliders: (scene.colliders.len() as u32).clamp(1, sward::sim::MAX_COLLIDERS),
            max_shapes: scene
                .distinct_collider_shapes()
                .clamp(1, sward::sim::MAX_COLLIDER_SHAPES),
            ..v.sim
        }),
        culling: v.culling,
        ..Default::default()
    };
    let mut layer = GrassLayer::from_parts(ctx, &scene, field, textures, renderer.layer_targets(), config)?;
    // About 1 m voxels up to 256 a side: the bake is not what is measured.
    let side = (size.round() as u32).clamp(8, 256);
    let lighting = LightingConfig {
        directions: 32,
        resolution: Some(glam::UVec3::new(side, 17, side)),
        ..Default::default()
    };
    let volumes = sward::lighting::bake(ctx, &scene, &lighting)?;
    renderer.set_lighting(ctx, &volumes);
    layer.set_volumes(&volumes);
    for c in &scene.colliders {
        let mesh = match v.contact.as_ref().and_then(|c| c.map_mesh.clone()) {
            Some(m) => m,
            None => c.shape.mesh()?,
        };
        layer.add_collider(mesh)?;
    }
    let camera = camera_for(&scene, size, v.view);
    Ok(Bench {
        scene,
        renderer,
        layer,
        volumes,
        camera,
    })
}

/// The warm-up frames, then the timed ones from an idle GPU: statistics as
/// they arrive (or waited for, `v.blocking`), CPU times, wall time.
fn run_frames(ctx: &GpuContext, a: &BenchArgs, v: &Variant, b: &mut Bench) -> Result<Samples> {
    let Bench {
        scene,
        renderer,
        layer,
        camera,
        ..
    } = b;
    let fps = 60.0;
    let mut out = Samples::default();
    let mut timed_start = None;
    for n in 0..a.frames + a.warmup {
        if n == a.warmup {
            // The timed window starts with an idle GPU.
            ctx.wait_idle()?;
            timed_start = Some(std::time::Instant::now());
        }
        out.t = n as f32 / fps;
        for (i, c) in scene.colliders.iter().enumerate() {
            layer.set_rigid_transform(ColliderId(i as u32), c.transform(scene.rest_terrain(), out.t))?;
        }
        renderer.render_frame(ctx, scene, layer, camera, out.t, 1.0 / fps, FrameOptions::default())?;
        if n >= a.warmup {
            let c = renderer.last_cpu_times();
            out.cpu.push(c.prepare_ms + c.record_ms);
            out.submit.push(c.submit_ms);
        }
        if v.blocking {
            out.stats.push(layer.wait_for_stats()?);
        } else {
            // Two frames in flight, as a swapchain without vsync would allow.
            renderer.limit_frames_in_flight(ctx, 2)?;
            out.stats.extend(layer.drain_stats());
        }
    }
    ctx.wait_idle()?;
    out.wall = timed_start.map_or(0.0, |s| s.elapsed().as_secs_f64());
    if let Ok(last) = layer.wait_for_stats() {
        if out.stats.last().is_none_or(|(i, _)| *i < last.0) {
            out.stats.push(last);
        }
    }
    Ok(out)
}

/// The row: medians of the timed frames' passes, work and memory.
fn summarise(ctx: &GpuContext, a: &BenchArgs, v: &Variant, b: &Bench, s: Samples) -> Result<Row> {
    let (scene, layer, volumes) = (&b.scene, &b.layer, &b.volumes);
    let (stats, cpu, submit, wall, t) = (s.stats, s.cpu, s.submit, s.wall, s.t);
    let penetration = match (v.penetration, layer.simulation()) {
        (true, Some(sim)) => Some(report::penetration(ctx, scene, layer.field(), sim, t)?),
        _ => None,
    };
    let mut timings: std::collections::BTreeMap<&'static str, Vec<f64>> = Default::default();
    let (mut frame, mut sim_ms, mut coarse, mut peak) = (Vec::new(), Vec::new(), Vec::new(), 0);
    let (mut tested, mut recovering, mut drawn, mut cull_tested) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (n, r) in &stats {
        let s = r.sim.clone().unwrap_or_default();
        peak = peak.max(s.deformed);
        if *n < a.warmup as u64 {
            continue;
        }
        for p in &r.passes {
            timings.entry(p.pass).or_default().push(p.ms);
        }
        // Cube maps of rigid colliders are rendered once, before the timed frames.
        let sim_total: f64 = r
            .passes
            .iter()
            .filter(|p| matches!(p.pass, "cube maps" | "distance volumes" | "collision" | "recover"))
            .map(|p| p.ms)
            .sum();
        frame.push(r.passes.iter().map(|p| p.ms).sum::<f64>());
        sim_ms.push(sim_total);
        coarse.push(s.coarse_ms);
        tested.push(s.clumps_tested);
        recovering.push(s.clumps_recovering);
        drawn.push(r.drawn_clumps);
        cull_tested.push(r.cull.map_or(0, |c| c.counters.clumps_tested));
    }
    let passes = timings
        .iter_mut()
        .map(|(k, v)| {
            let (m, p) = median_p95(v);
            (*k, m, p)
        })
        .collect();
    let cull_bytes = layer.visibility().map_or(0, |vis| vis.gpu_bytes());
    let cull_list_bytes = layer.visibility().map_or(0, |vis| vis.visible.size());
    let sim_bytes = layer.simulation().map_or(0, |s| s.gpu_bytes());
    let field = layer.field();
    Ok(Row {
        variant: v.clone(),
        clumps: field.clump_count,
        colliders: scene.colliders.len() as u32,
        passes,
        frame_ms: median_p95(&frame).0,
        sim_ms: median_p95(&sim_ms).0,
        coarse_ms: median_p95(&coarse).0,
        peak_deformed: peak,
        gpu_bytes: field.clump_bytes() + sim_bytes + volumes.bytes() + cull_bytes,
        clump_bytes: field.clump_bytes(),
        cull_list_bytes,
        tested: median_u32(&tested),
        recovering: median_u32(&recovering),
        drawn: median_u32(&drawn),
        cull_tested: median_u32(&cull_tested),
        cpu_ms: median_p95(&cpu).0,
        submit_ms: median_p95(&submit).0,
        loop_fps: if wall > 0.0 { a.frames as f64 / wall } else { 0.0 },
        penetration,
    })
}

/// Every variant of the chosen sweeps.
fn variants(a: &BenchArgs) -> Vec<Variant> {
    let picked = |s: &str| a.only.is_empty() || a.only.iter().any(|o| o == s);
    let base = Variant {
        group: "",
        name: String::new(),
        clumps: 60_000,
        colliders: 2,
        size: a.size,
        msaa: a.msaa,
        culling: CullConfig::default(),
        sim: SimConfig::default(),
        view: View::Overview,
        penetration: false,
        contact: None,
        blocking: false,
    };
    let mut out = Vec::new();
    let mut add = |group, name: String, f: &dyn Fn(&mut Variant)| {
        let picked = |c: &String| {
            c.strip_prefix('=')
                .map_or(name.contains(c.as_str()), |exact| name == exact)
        };
        if !a.cases.is_empty() && !a.cases.iter().any(picked) {
            return;
        }
        let mut v = Variant {
            group,
            name,
            ..base.clone()
        };
        f(&mut v);
        out.push(v);
    };
    // In the order the report lists them.
    let sweeps: [(&str, Sweep); 8] = [
        ("clumps", clump_sweep),
        ("colliders", collider_sweep),
        ("resolution", resolution_sweep),
        ("msaa", msaa_sweep),
        ("baselines", baselines),
        ("culling", culling_sweep),
        ("loop", loop_sweep),
        ("contact", contact_sweep),
    ];
    for (name, sweep) in sweeps {
        if picked(name) {
            sweep(a, &mut add);
        }
    }
    out
}

type Add<'a> = dyn FnMut(&'static str, String, &dyn Fn(&mut Variant)) + 'a;

/// Adds one sweep's variants, each a change to the base variant.
type Sweep = fn(&BenchArgs, &mut Add<'_>);

/// The scaling sweeps draw every clump in view (no distance LOD), so the
/// draw cost follows the clump count; the culling sweep adds the LOD.
fn every_clump() -> CullConfig {
    CullConfig {
        lod: None,
        ..CullConfig::default()
    }
}

fn clump_sweep(a: &BenchArgs, add: &mut Add<'_>) {
    for &c in &a.clumps {
        add("clumps", format!("{c} clumps"), &|v| {
            v.clumps = c;
            v.culling = every_clump();
        });
    }
}

fn collider_sweep(a: &BenchArgs, add: &mut Add<'_>) {
    for &n in &a.colliders {
        add("colliders", format!("{n} colliders"), &|v| {
            v.clumps = a.collider_sweep_clumps;
            v.colliders = n;
            v.culling = every_clump();
        });
    }
}

fn resolution_sweep(a: &BenchArgs, add: &mut Add<'_>) {
    for &s in &a.resolutions {
        add("resolution", format!("{}x{}", s.0, s.1), &|v| {
            v.size = s;
            v.view = View::Ground;
        });
    }
}

fn msaa_sweep(a: &BenchArgs, add: &mut Add<'_>) {
    for &m in &a.msaa_sweep {
        add("msaa", format!("{m}x MSAA"), &|v| {
            v.msaa = m;
            v.view = View::Ground;
        });
    }
}

fn culling_sweep(a: &BenchArgs, add: &mut Add<'_>) {
    for &c in &a.culling_clumps {
        for (stage, culling) in culling_stages() {
            add("culling", format!("{c} clumps, {stage}"), &|v| {
                v.clumps = c;
                v.view = View::Ground;
                v.culling = culling;
            });
        }
    }
}

/// The frame loop itself: 64 and 1,024 colliders over the default-size
/// meadow, never waiting, against waiting for every frame's statistics.
fn loop_sweep(_: &BenchArgs, add: &mut Add<'_>) {
    for colliders in [64, 1024] {
        for (wait, blocking) in [("no waiting", false), ("waits each frame", true)] {
            add("loop", format!("{colliders} colliders, {wait}"), &|v| {
                v.colliders = colliders;
                v.blocking = blocking;
            });
        }
    }
}

/// Issue 31's shapes and motions, each [`CONTACT_LANES`] colliders crossing
/// 250k clumps, with the penetration measured after the last step; then
/// the causes, one changed at a time. `--quick` runs the first case only.
fn contact_sweep(a: &BenchArgs, add: &mut Add<'_>) {
    use motion::{Motion, Shape};
    let arch = ColliderMesh::parse_obj(include_str!("../../../scenes/arch.obj"), "scenes/arch.obj")
        .expect("scenes/arch.obj parses");
    let case = |shape: Shape, motion, scale, speed, heading| ContactCase {
        shape,
        motion,
        scale,
        speed,
        heading,
        map_mesh: None,
    };
    let mut run = |name: &str, c: &ContactCase, f: &dyn Fn(&mut Variant)| {
        add("contact", name.into(), &|v| {
            v.clumps = 250_000;
            v.colliders = CONTACT_LANES;
            v.penetration = true;
            v.contact = Some(c.clone());
            f(v);
        });
    };
    let same = |_: &mut Variant| {};
    let sphere = Shape::Sphere { radius: 0.5 };
    let bx = Shape::Box {
        half: glam::Vec3::new(0.5, 0.4, 0.5),
    };
    let capsule = Shape::Capsule {
        radius: 0.3,
        half_length: 0.4,
    };
    let ball = case(sphere.clone(), Motion::Roll, 1.0, 1.5, 0.0);
    let cube = case(bx.clone(), Motion::Slide, 1.0, 1.5, 0.0);
    let ring = case(Shape::Torus { major: 0.6, minor: 0.2 }, Motion::Slide, 1.0, 1.5, 0.0);
    let arch = case(Shape::Mesh(std::sync::Arc::new(arch)), Motion::Slide, 1.0, 1.5, 0.0);
    let fast = case(sphere.clone(), Motion::Roll, 1.0, 10.0, 0.0);
    let shapes = [
        ("sphere r 0.5 m, rolling 1.5 m/s", ball.clone()),
        ("box 1 x 0.8 x 1 m, sliding 1.5 m/s", cube.clone()),
        (
            "capsule r 0.3 m, 0.8 m long, sliding",
            case(capsule, Motion::Slide, 1.0, 1.5, 0.0),
        ),
        ("torus 0.6 / 0.2 m, sliding", ring.clone()),
        ("scenes/arch.obj (concave), sliding", arch.clone()),
        (
            "sphere scaled 1.6x, rolling",
            case(sphere.clone(), Motion::Roll, 1.6, 1.5, 0.0),
        ),
        (
            "box yawed 30 deg, sliding",
            case(bx, Motion::Slide, 1.0, 1.5, 30f32.to_radians()),
        ),
        ("sphere at 10 m/s, rolling", fast.clone()),
    ];
    let quick = if a.quick { 1 } else { shapes.len() };
    for (name, c) in &shapes[..quick] {
        run(name, c, &same);
    }
    if a.quick {
        return;
    }
    // The paper's cube maps on the same cases (the model before issue 31).
    let cube_maps = |v: &mut Variant| v.sim.collider_model = ColliderModel::DistanceCubeMap;
    for (name, c) in &shapes {
        run(&format!("{name}, cube maps"), c, &cube_maps);
    }
    // Causes, one at a time: finer volumes; the sphere's volume from a
    // mesh of 64 rings (its facets 0.3 mm inside the true sphere, against
    // 4.8 mm for the 16 rings of `Shape::mesh`); more spring iterations;
    // the bounding-sphere baseline.
    let fine = ContactCase {
        map_mesh: Some(ColliderMesh::sphere(0.5, 64).expect("a sphere")),
        ..ball.clone()
    };
    // Every shape at 64³ (the finer volumes of larger shapes too).
    let voxels64 = |v: &mut Variant| {
        v.sim.volume_resolution = 64;
        v.sim.fine_volume_resolution = 64;
    };
    let springs8 = |v: &mut Variant| v.sim.spring_iterations = 8;
    let spheres = |v: &mut Variant| v.sim.collider_model = ColliderModel::BoundingSphere;
    run("sphere, 64³ voxels", &ball, &voxels64);
    run("sphere, volume from 64 rings", &fine, &same);
    run("sphere, volume from 64 rings, 64³ voxels", &fine, &voxels64);
    run("box, 64³ voxels", &cube, &voxels64);
    run("torus, 64³ voxels", &ring, &voxels64);
    run("arch, 64³ voxels", &arch, &voxels64);
    // Finer still: the arch's volume spans 3.3 m, so at 32³ a voxel is
    // 10 cm, and trilinear interpolation across a convex edge overestimates
    // the distance inside by up to 0.3 voxel. Every shape at `res`³.
    for res in [96, 128] {
        run(&format!("arch, {res}³ voxels"), &arch, &|v: &mut Variant| {
            v.sim.volume_resolution = res;
            v.sim.fine_volume_resolution = res;
        });
    }
    // The default's coarse volumes for every shape (no finer ones).
    let coarse_only = |v: &mut Variant| v.sim.max_fine_shapes = 0;
    run("arch, 32³ voxels only", &arch, &coarse_only);
    run("torus, 32³ voxels only", &ring, &coarse_only);
    run("sphere at 10 m/s, 64³ voxels", &fast, &voxels64);
    run("sphere, 8 spring iterations", &ball, &springs8);
    run("sphere, bounding spheres", &ball, &spheres);
}

fn baselines(a: &BenchArgs, add: &mut Add<'_>) {
    let big = a.collider_sweep_clumps;
    add("baselines", "(a) coarse phase, 16 colliders".into(), &|v| {
        v.clumps = big;
        v.colliders = 16;
    });
    add("baselines", "(a) no coarse phase, 16 colliders".into(), &|v| {
        v.clumps = big;
        v.colliders = 16;
        v.sim.coarse_phase = false;
    });
    for (name, model) in [
        ("(b) distance volumes", ColliderModel::DistanceVolume),
        ("(b) distance cube maps", ColliderModel::DistanceCubeMap),
        ("(b) bounding spheres", ColliderModel::BoundingSphere),
    ] {
        add("baselines", name.into(), &|v| {
            v.clumps = 250_000;
            v.sim.collider_model = model;
            v.penetration = true;
        });
    }
    for (name, mode) in [
        ("(c) frame-rate independent recovery", RecoverMode::FrameRateIndependent),
        ("(c) paper recovery, eq. (8)", RecoverMode::Paper),
    ] {
        add("baselines", name.into(), &|v| {
            v.clumps = big;
            v.colliders = 16;
            v.sim.recover_mode = mode;
        });
    }
    for (name, culling) in [
        ("(d) paper config, paper culling", CullConfig::paper()),
        ("(d) paper config, GPU culling", CullConfig::default()),
    ] {
        add("baselines", name.into(), &|v| {
            v.colliders = 1;
            v.msaa = 4;
            v.view = View::Ground;
            v.culling = culling;
        });
    }
    // Targets (ii) and (iii): 4M clumps with 64 colliders, and the field doubled.
    for c in [2_000_000u64, 4_000_000] {
        add("baselines", format!("target: {c} clumps, 64 colliders"), &|v| {
            v.clumps = c;
            v.colliders = 64;
            v.view = View::Ground;
        });
    }
}

/// The culling comparison: each stage added in turn.
fn culling_stages() -> Vec<(&'static str, CullConfig)> {
    let none = CullConfig {
        gpu: true,
        occlusion: false,
        clump_frustum: false,
        edge_on: 0.0,
        lod: None,
        front_to_back: false,
    };
    let occlusion = CullConfig {
        occlusion: true,
        ..none
    };
    let frustum = CullConfig {
        clump_frustum: true,
        ..occlusion
    };
    let edge = CullConfig {
        edge_on: CullConfig::default().edge_on,
        ..frustum
    };
    let lod = CullConfig {
        lod: CullConfig::default().lod,
        ..edge
    };
    vec![
        ("paper (CPU tile frustum)", CullConfig::paper()),
        ("GPU tile frustum", none),
        ("+ occlusion", occlusion),
        ("+ clump frustum", frustum),
        ("+ edge-on", edge),
        ("+ distance LOD (default)", lod),
        (
            "+ front-to-back tiles",
            CullConfig {
                front_to_back: true,
                ..lod
            },
        ),
    ]
}

/// The card's ceilings.
pub struct Ceilings {
    pub bandwidth: Option<ceilings::Bandwidth>,
    pub fill: Option<ceilings::FillRate>,
}

fn measure_ceilings(ctx: &GpuContext, a: &BenchArgs) -> Result<Ceilings> {
    if !ctx.has_timestamps() {
        return Ok(Ceilings {
            bandwidth: None,
            fill: None,
        });
    }
    let max = ctx.device.limits().max_storage_buffer_binding_size.min(1 << 30);
    let bytes = if a.quick { 1 << 20 } else { max };
    let bandwidth = ceilings::copy_bandwidth(ctx, bytes, if a.quick { 2 } else { 10 })?;
    let fill = ceilings::fill_rate(
        ctx,
        a.size,
        a.msaa,
        if a.quick { 2 } else { 32 },
        if a.quick { 2 } else { 10 },
    )?;
    Ok(Ceilings {
        bandwidth: Some(bandwidth),
        fill: Some(fill),
    })
}

impl BenchArgs {
    /// `--quick`: sweeps of a few small configurations, for CI.
    fn shrink_for_quick(&mut self) {
        self.clumps = vec![5_000, 20_000];
        self.colliders = vec![1, 4];
        self.collider_sweep_clumps = 5_000;
        self.resolutions = vec![(96, 54), (160, 90)];
        self.msaa_sweep = vec![1, 4];
        self.culling_clumps = vec![20_000];
        self.size = (160, 90);
        self.frames = 3;
        self.warmup = 1;
        self.worlds = vec![256.0];
    }
}

/// Runs every variant in turn behind a progress bar; a failure names the
/// variant.
fn run_variants(ctx: &GpuContext, a: &BenchArgs, list: &[Variant]) -> Result<Vec<Row>> {
    let bar = indicatif::ProgressBar::new(list.len() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} configs, {elapsed} elapsed, eta {eta} {msg}")
            .unwrap(),
    );
    let mut rows = Vec::new();
    for v in list {
        bar.set_message(format!("{}: {}", v.group, v.name));
        let row = run_variant(ctx, a, v).with_context(|| format!("benchmark {}: {}", v.group, v.name))?;
        bar.inc(1);
        rows.push(row);
    }
    bar.finish_and_clear();
    Ok(rows)
}

pub fn bench(mut a: BenchArgs) -> Result<()> {
    if let Some(bad) = a.only.iter().find(|o| !SWEEPS.contains(&o.as_str())) {
        anyhow::bail!("--only {bad:?}: no such sweep (choose from {})", SWEEPS.join(", "));
    }
    if a.quick {
        a.shrink_for_quick();
    }
    if let Some(w) = a
        .worlds
        .iter()
        .find(|w| !sward::scene::file::STREAMED_TERRAIN_SIZE.contains(*w))
    {
        anyhow::bail!("--worlds {w}: a streamed world is 8 to 65536 m a side");
    }
    if !(a.fly_speed.is_finite() && a.fly_speed > 0.0) {
        anyhow::bail!("--fly-speed {} must be a positive speed in m/s", a.fly_speed);
    }
    let ctx = GpuContext::new_headless()?;
    println!("adapter: {}", ctx.describe());
    if !ctx.has_timestamps() {
        println!("note: no timestamp queries on this adapter: GPU times are not measured");
    }
    if let Some(ok) = sward::render::targets::supported_sample_counts(&ctx) {
        let skipped: Vec<u32> = a.msaa_sweep.iter().copied().filter(|m| !ok.contains(m)).collect();
        if !skipped.is_empty() {
            println!("note: the MSAA sweep skips {skipped:?} samples (the device supports {ok:?})");
        }
        a.msaa_sweep.retain(|m| ok.contains(m));
    }
    let mut list = variants(&a);
    if a.quick {
        // The baselines at their full sizes would not be quick.
        for v in list.iter_mut() {
            v.clumps = v.clumps.min(20_000);
            v.colliders = v.colliders.min(16);
        }
    }
    let ceilings = if a.only.is_empty() || a.only.iter().any(|o| o == "ceilings") {
        measure_ceilings(&ctx, &a)?
    } else {
        Ceilings {
            bandwidth: None,
            fill: None,
        }
    };
    let rows = run_variants(&ctx, &a, &list)?;
    let stream_args = crate::bench_stream::StreamArgs {
        worlds: a.worlds.clone(),
        speed: a.fly_speed,
        size: a.size,
        msaa: a.msaa,
        frames: a.frames.max(if a.quick { 3 } else { 120 }),
        warmup: a.warmup,
    };
    let picked = |s: &str| a.only.is_empty() || a.only.iter().any(|o| o == s);
    let streamed = match picked("stream") {
        true => crate::bench_stream::run(&ctx, &stream_args)?,
        false => Vec::new(),
    };
    let edits = match picked("edits") {
        true => {
            let (frames, dabs) = if a.quick { (8, 5) } else { (a.warmup.max(20), 40) };
            Some(crate::bench_edits::run(&ctx, a.size, a.msaa, frames, dabs)?)
        }
        false => None,
    };
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let header = report::Header {
        adapter: ctx.describe(),
        size: a.size,
        msaa: a.msaa,
        frames: a.frames,
        warmup: a.warmup,
    };
    let mut md = report::markdown(&header, &rows, &ceilings);
    if !streamed.is_empty() {
        md.push_str(&crate::bench_stream::markdown(&stream_args, &streamed));
    }
    if let Some(e) = &edits {
        md.push_str(&crate::bench_edits::markdown(e));
    }
    std::fs::write(a.out.join("bench.md"), &md)?;
    std::fs::write(a.out.join("bench.json"), report::json(&header, &rows, &ceilings))?;
    for (file, plot) in report::plots(&rows) {
        let path = a.out.join(file);
        plot.save(&path)?;
    }
    print!("{md}");
    println!("-> {}", a.out.display());
    Ok(())
}
