//! The benchmark's outputs: Markdown tables, JSON, PNG plots, and the
//! penetration measurement of the collider-model baseline.

use crate::bench::{Ceilings, Row};
use crate::plot::{Plot, Series};
use anyhow::Result;
use std::fmt::Write as _;
use sward::scene::motion::Shape;
use sward::{Field, GpuContext, Scene, Simulation};

/// The run's setting, for every output.
pub struct Header {
    pub adapter: String,
    pub size: (u32, u32),
    pub msaa: u32,
    pub frames: u32,
    pub warmup: u32,
}

/// How the refined meshes of the clumps in contact sit against the true
/// (analytic) shapes of the colliders after the last step.
#[derive(Clone, Copy, Debug, Default)]
pub struct Penetration {
    /// Clumps in contact in the last step.
    pub clumps: u32,
    /// Their refined vertices.
    pub vertices: u32,
    /// Of those, more than 1 mm inside a collider.
    pub inside: u32,
    /// Of those, within 5 cm of the ground.
    pub inside_grounded: u32,
    /// Of those, pinned: the shape reaches down to the ground under the
    /// vertex (`GROUND_CLEARANCE` above it), so no pose of a blade lying
    /// on the ground is outside it (a collider resting on the grass).
    pub inside_pinned: u32,
    /// Of those not pinned, in a box within 5 cm of two of its faces (by an
    /// edge or a corner, where the face-axis push of eq. (4)-(5) is not
    /// along the true normal).
    pub inside_box_edge: u32,
    /// Of those, more than 1 cm inside.
    pub inside_cm: u32,
    /// Of those, vertices of clumps rooted within 5 cm of the shape (or
    /// under it): a blade can hardly leave a collider resting on its root.
    pub inside_cm_rooted: u32,
    /// Of those, vertices within 5 cm of the ground: pinned between the
    /// shape and the ground (the collision pass keeps vertices
    /// `GROUND_CLEARANCE` above their root's plane).
    pub inside_cm_grounded: u32,
    /// Of those, pinned (as `inside_pinned`).
    pub inside_cm_pinned: u32,
    /// Deepest of the vertices not pinned, millimetres.
    pub max_depth_unpinned_mm: f64,
    /// Deepest of those, millimetres.
    pub max_depth_mm: f64,
    /// Mean over the clumps of the gap between the true surface and the
    /// clump's nearest vertex, millimetres: grass pushed away from nothing.
    pub mean_gap_mm: f64,
}

/// Measures [`Penetration`] with the colliders where they were at time `t`.
pub fn penetration(ctx: &GpuContext, scene: &Scene, field: &Field, sim: &Simulation, t: f32) -> Result<Penetration> {
    let pool = sim.read_pool(ctx)?;
    let frame = sim.last_work().2.frame;
    let verts = (sim.config().rows * sim.config().cols) as usize;
    let cols = sim.config().cols as usize;
    let inverse: Vec<_> = scene
        .colliders
        .iter()
        .map(|c| (&c.shape, c.transform(scene.rest_terrain(), t)))
        .map(|(s, tr)| (s, tr.matrix().inverse(), tr.scale))
        .collect();
    let distance = |p: glam::Vec3| nearest_shape(&inverse, p).0;
    let mut out = Penetration::default();
    let (mut gap_sum, mut depth_max) = (0.0f64, 0.0f64);
    let _ = field;
    for (slot, info) in pool.info.iter().enumerate() {
        if info.clump == u32::MAX || info.last_hit != frame {
            continue;
        }
        out.clumps += 1;
        let mut nearest = f32::INFINITY;
        // Row 0 is the root on the ground; it never moves.
        let root = distance(glam::Vec3::from_slice(&pool.vertices[slot * verts][..3]));
        for v in &pool.vertices[slot * verts + cols..(slot + 1) * verts] {
            let d = distance(glam::Vec3::from_slice(&v[..3]));
            out.vertices += 1;
            let ground = scene.terrain.height(glam::Vec2::new(v[0], v[2]));
            let floor = glam::Vec3::new(v[0], ground + sward::sim::cpu::GROUND_CLEARANCE, v[2]);
            let pinned = d < -1e-3 && distance(floor) < 0.0;
            if d < -1e-2 {
                out.inside_cm += 1;
                out.inside_cm_rooted += (root < 0.05) as u32;
                out.inside_cm_grounded += (v[1] - ground < 0.05) as u32;
                out.inside_cm_pinned += pinned as u32;
            }
            if d < -1e-3 {
                out.inside += 1;
                out.inside_pinned += pinned as u32;
                depth_max = depth_max.max(-d as f64 * 1e3);
                if !pinned {
                    out.max_depth_unpinned_mm = out.max_depth_unpinned_mm.max(-d as f64 * 1e3);
                }
                if v[1] - ground < 0.05 {
                    out.inside_grounded += 1;
                } else if let (_, Some((Shape::Box { half }, q))) =
                    nearest_shape(&inverse, glam::Vec3::from_slice(&v[..3]))
                {
                    let near_faces = (half.abs() - q.abs())
                        .cmplt(glam::Vec3::splat(0.05))
                        .bitmask()
                        .count_ones();
                    out.inside_box_edge += (near_faces >= 2) as u32;
                }
            }
            nearest = nearest.min(d);
        }
        gap_sum += nearest.max(0.0) as f64 * 1e3;
    }
    out.max_depth_mm = depth_max;
    out.mean_gap_mm = if out.clumps > 0 {
        gap_sum / out.clumps as f64
    } else {
        0.0
    };
    Ok(out)
}

/// The signed distance (m) from `p` to the nearest of the placed shapes
/// (shape, object from world, scale), with that shape and `p` in its
/// object space.
fn nearest_shape<'a>(
    placed: &'a [(&'a Shape, glam::Mat4, f32)],
    p: glam::Vec3,
) -> (f32, Option<(&'a Shape, glam::Vec3)>) {
    let mut best = (f32::INFINITY, None);
    for (s, m, scale) in placed {
        let q = m.transform_point3(p);
        let d = s.signed_distance(q) * scale;
        if d < best.0 {
            best = (d, Some((*s, q)));
        }
    }
    best
}

fn all_passes(rows: &[&Row]) -> Vec<&'static str> {
    let mut passes: Vec<&str> = rows.iter().flat_map(|r| r.passes.iter().map(|p| p.0)).collect();
    passes.sort();
    passes.dedup();
    passes
}

fn table(s: &mut String, rows: &[&Row]) {
    let passes = all_passes(rows);
    let _ = write!(
        s,
        "| config | clumps | colliders | size | MSAA | frame GPU ms | sim GPU ms |"
    );
    for p in &passes {
        let _ = write!(s, " {p} |");
    }
    let _ = writeln!(s, " coarse CPU ms | drawn quads | peak deformed | GPU MB |");
    let _ = writeln!(s, "|{}", "---|".repeat(passes.len() + 11));
    for r in rows {
        let v = &r.variant;
        let _ = write!(
            s,
            "| {} | {} | {} | {}x{} | {} | {:.3} | {:.3} |",
            v.name, r.clumps, r.colliders, v.size.0, v.size.1, v.msaa, r.frame_ms, r.sim_ms
        );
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
            " {:.3} | {} | {} | {:.1} |",
            r.coarse_ms,
            r.drawn,
            r.peak_deformed,
            r.gpu_bytes as f64 / 1e6
        );
    }
}

/// Lower bounds of a row's passes from the ceilings: bytes each compute
/// pass must move at the copy bandwidth; one layer of samples at the fill rate.
fn floors(r: &Row, c: &Ceilings) -> Vec<(&'static str, f64)> {
    let mut out = Vec::new();
    if let Some(b) = c.bandwidth {
        let gbs = b.gb_per_s();
        let ms = |bytes: f64| bytes / (gbs * 1e6);
        out.push(("collision", ms(r.tested as f64 * 32.0)));
        out.push(("recover", ms(r.recovering as f64 * 32.0)));
        if r.variant.culling.gpu {
            // Tested clumps are read, drawn ones appended to the list.
            out.push(("cull", ms(r.cull_tested as f64 * 32.0 + r.drawn as f64 * 4.0)));
        }
    }
    if let Some(f) = c.fill {
        let px = (r.variant.size.0 * r.variant.size.1) as f64;
        let per_ms = f.gpixels_per_s() * 1e6 * (f.samples as f64 / r.variant.msaa as f64).max(1.0);
        out.push(("terrain", px / per_ms));
    }
    out
}

/// The Markdown report: the run's setting, one table per group of
/// configurations, then the passes against their floors and the memory per
/// clump.
pub fn markdown(h: &Header, rows: &[Row], c: &Ceilings) -> String {
    let mut s = String::new();
    setting(&mut s, h, c);
    let mut groups: Vec<&str> = rows.iter().map(|r| r.variant.group).collect();
    groups.dedup();
    for g in groups {
        let rs: Vec<&Row> = rows.iter().filter(|r| r.variant.group == g).collect();
        let _ = writeln!(s, "### {g}\n");
        table(&mut s, &rs);
        s.push('\n');
        if g == "loop" {
            loop_notes(&mut s, &rs);
        }
        if g == "baselines" || g == "contact" {
            penetration_notes(&mut s, &rs);
        }
    }
    if c.bandwidth.is_some() {
        floors_table(&mut s, rows, c);
    }
    memory_notes(&mut s, rows);
    s
}

/// The adapter and frame counts, and the ceilings when both were measured:
/// what every number below is relative to.
fn setting(s: &mut String, h: &Header, c: &Ceilings) {
    let _ = writeln!(
        s,
        "Adapter: {}; {} frames after {} warm-up per configuration, fixed 1/60 s step; GPU ms median (p95). \
'frame GPU ms' is the sum of the pass medians of one frame (simulation + rendering); 'sim' is cube maps + collision + recover.\n",
        h.adapter, h.frames, h.warmup
    );
    if let (Some(b), Some(f)) = (c.bandwidth, c.fill) {
        let _ = writeln!(
            s,
            "Ceilings: copy kernel {:.0} GB/s ({:.1} MB moved in {:.3} ms); fill rate {:.1} Gpixel/s = {:.1} Gsample/s \
({}x{}, {}x MSAA, {} full-screen layers in {:.3} ms).\n",
            b.gb_per_s(),
            b.bytes_moved as f64 / 1e6,
            b.ms,
            f.gpixels_per_s(),
            f.gsamples_per_s(),
            h.size.0,
            h.size.1,
            f.samples,
            f.pixels / (h.size.0 as u64 * h.size.1 as u64),
            f.ms
        );
    }
}

/// The "loop" group's CPU side: how close the real frame loop comes to the
/// rate its GPU time allows.
fn loop_notes(s: &mut String, rows: &[&Row]) {
    for r in rows {
        let bound = if r.frame_ms > 0.0 { 1e3 / r.frame_ms } else { 0.0 };
        let _ = writeln!(
            s,
            "- {}: CPU {:.3} ms per frame for prepare + record, {:.3} ms for the submit (medians); {:.1} frames/s against {:.1} the GPU time allows ({:.2}x)",
            r.variant.name,
            r.cpu_ms,
            r.submit_ms,
            r.loop_fps,
            bound,
            if bound > 0.0 { r.loop_fps / bound } else { 0.0 }
        );
    }
    s.push('\n');
}

/// The [`Penetration`]s of the "baselines" and "contact" groups: how well
/// each collider model keeps the grass out of the true shapes. The check
/// places each true shape by the transform the last step itself was given
/// (the scene's motion at the last frame's time). A vertex is pinned where
/// the shape reaches down to the ground under it: no blade lying on the
/// ground there is outside it. The default model's lines say "(default)".
fn penetration_notes(s: &mut String, rows: &[&Row]) {
    let pct = |n: u32, of: u32| 100.0 * n as f64 / of.max(1) as f64;
    for r in rows.iter().filter(|r| r.penetration.is_some()) {
        let p = r.penetration.unwrap();
        let model = r.variant.sim.collider_model;
        let default = if model == sward::SimConfig::default().collider_model {
            " (default)"
        } else {
            ""
        };
        let free = p.inside - p.inside_pinned;
        let _ = writeln!(
            s,
            "- {}, {model:?}{default}: {} clumps in contact, {} refined vertices; not pinned: {free} > 1 mm inside a true shape ({:.2} %), \
{} > 1 cm, deepest {:.1} mm; pinned between the shape and the ground: {} > 1 mm ({:.1} %), {} > 1 cm; \
all: {} > 1 mm ({:.1} %; {} within 5 cm of the ground, {} others by a box's edge), {} > 1 cm ({} of clumps rooted within 5 cm of the shape, \
{} within 5 cm of the ground), deepest {:.1} mm; mean gap between a contact clump and the true surface {:.1} mm",
            r.variant.name,
            p.clumps,
            p.vertices,
            pct(free, p.vertices),
            p.inside_cm - p.inside_cm_pinned,
            p.max_depth_unpinned_mm,
            p.inside_pinned,
            pct(p.inside_pinned, p.vertices),
            p.inside_cm_pinned,
            p.inside,
            pct(p.inside, p.vertices),
            p.inside_grounded,
            p.inside_box_edge,
            p.inside_cm,
            p.inside_cm_rooted,
            p.inside_cm_grounded,
            p.max_depth_mm,
            p.mean_gap_mm
        );
    }
    s.push_str("\nThe true shapes are placed by the transforms the last step was given.\n\n");
}

/// Each measured pass of the baselines and clumps groups against its
/// [`floors`]: how far it is from what the hardware allows.
fn floors_table(s: &mut String, rows: &[Row], c: &Ceilings) {
    let _ = writeln!(s, "### passes against their floors\n");
    let _ = writeln!(
        s,
        "| config | pass | measured ms | floor ms | ratio |\n|---|---|---|---|---|"
    );
    for r in rows
        .iter()
        .filter(|r| r.variant.group == "baselines" || r.variant.group == "clumps")
    {
        for (pass, floor) in floors(r, c) {
            if let Some(m) = r.pass(pass) {
                let _ = writeln!(
                    s,
                    "| {} | {pass} | {m:.3} | {floor:.4} | {:.1} |",
                    r.variant.name,
                    m / floor.max(1e-9)
                );
            }
        }
    }
    s.push('\n');
}

/// Bytes per clump of the clumps group, with and without the GPU culling's
/// instance list: the cost of scaling the field up.
fn memory_notes(s: &mut String, rows: &[Row]) {
    let _ = writeln!(s, "### memory per clump\n");
    for r in rows.iter().filter(|r| r.variant.group == "clumps") {
        let n = r.clumps.max(1) as f64;
        let _ = writeln!(
            s,
            "- {}: clump buffer {:.1} B/clump; with the GPU culling's instance list {:.1} B/clump",
            r.variant.name,
            r.clump_bytes as f64 / n,
            (r.clump_bytes + r.cull_list_bytes) as f64 / n
        );
    }
}

/// bench.json: the header, the ceilings and one object per configuration.
pub fn json(h: &Header, rows: &[Row], c: &Ceilings) -> String {
    use serde_json::{json, Map, Value};
    let configs: Vec<Value> = rows
        .iter()
        .map(|r| {
            let v = &r.variant;
            let passes: Map<String, Value> = r
                .passes
                .iter()
                .map(|(p, m, q)| (p.to_string(), json!({"median_ms": m, "p95_ms": q})))
                .collect();
            let mut o = json!({
                "group": v.group, "name": v.name, "clumps": r.clumps, "colliders": r.colliders,
                "size": [v.size.0, v.size.1], "msaa": v.msaa, "frame_gpu_ms": r.frame_ms,
                "sim_gpu_ms": r.sim_ms, "coarse_cpu_ms": r.coarse_ms, "drawn": r.drawn, "tested": r.tested,
                "peak_deformed": r.peak_deformed, "gpu_bytes": r.gpu_bytes, "cpu_ms": r.cpu_ms,
                "submit_ms": r.submit_ms, "loop_fps": r.loop_fps, "passes": passes,
            });
            if let Some(p) = r.penetration {
                o["penetration"] = json!({
                    "clumps": p.clumps, "vertices": p.vertices, "inside": p.inside, "inside_grounded": p.inside_grounded, "inside_pinned": p.inside_pinned, "inside_cm_pinned": p.inside_cm_pinned, "max_depth_unpinned_mm": p.max_depth_unpinned_mm, "inside_box_edge": p.inside_box_edge, "inside_cm": p.inside_cm, "inside_cm_rooted": p.inside_cm_rooted, "inside_cm_grounded": p.inside_cm_grounded,
                    "max_depth_mm": p.max_depth_mm, "mean_gap_mm": p.mean_gap_mm,
                });
            }
            o
        })
        .collect();
    let mut doc = json!({
        "adapter": h.adapter, "size": [h.size.0, h.size.1], "msaa": h.msaa,
        "frames": h.frames, "warmup": h.warmup,
    });
    if let Some(b) = c.bandwidth {
        doc["copy_gb_per_s"] = json!(b.gb_per_s());
    }
    if let Some(f) = c.fill {
        doc["fill_gsamples_per_s"] = json!(f.gsamples_per_s());
    }
    doc["configs"] = Value::Array(configs);
    serde_json::to_string_pretty(&doc).expect("a JSON value serializes") + "\n"
}

/// The plots: cost against clumps and against colliders.
pub fn plots(rows: &[Row]) -> Vec<(&'static str, Plot)> {
    let group = |g: &str| rows.iter().filter(|r| r.variant.group == g).collect::<Vec<_>>();
    let series = |rs: &[&Row], label: &'static str, x: &dyn Fn(&Row) -> f64, y: &dyn Fn(&Row) -> f64| Series {
        label,
        points: rs.iter().map(|r| (x(r), y(r))).collect(),
    };
    let mut out = Vec::new();
    let clumps = group("clumps");
    if clumps.len() >= 2 {
        let x = |r: &Row| r.clumps as f64;
        out.push((
            "clumps.png",
            Plot {
                title: "GPU ms per frame against clumps",
                x_label: "clumps",
                y_label: "ms",
                log_x: true,
                series: vec![
                    series(&clumps, "frame", &x, &|r| r.frame_ms),
                    series(&clumps, "grass quads", &x, &|r| r.pass("grass quads").unwrap_or(0.0)),
                    series(&clumps, "cull", &x, &|r| r.pass("cull").unwrap_or(0.0)),
                    series(&clumps, "simulation", &x, &|r| r.sim_ms),
                ],
            },
        ));
    }
    let colliders = group("colliders");
    if colliders.len() >= 2 {
        let x = |r: &Row| r.colliders as f64;
        out.push((
            "colliders.png",
            Plot {
                title: "ms against colliders",
                x_label: "colliders",
                y_label: "ms",
                log_x: true,
                series: vec![
                    series(&colliders, "collision (GPU)", &x, &|r| {
                        r.pass("collision").unwrap_or(0.0)
                    }),
                    series(&colliders, "recover (GPU)", &x, &|r| r.pass("recover").unwrap_or(0.0)),
                    series(&colliders, "coarse phase (CPU)", &x, &|r| r.coarse_ms),
                    series(&colliders, "refined meshes (GPU)", &x, &|r| {
                        r.pass("refined meshes").unwrap_or(0.0)
                    }),
                ],
            },
        ));
    }
    out
}
