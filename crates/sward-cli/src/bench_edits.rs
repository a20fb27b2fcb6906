//! `sward bench --only edits`: grass queries and runtime edits (issue 18)
//! on the default scene, made editable, with a ball trampling it. Queries
//! are CPU work (maps, edits, the per-leaf deformed counts): timed in
//! batches, the median per query reported. Mow dabs: the CPU time of
//! `GrassLayer::edit` and the GPU time of the frame's `stream` pass that
//! regenerates their tiles.

use crate::summary::{median, median_p95, median_u32};
use anyhow::Result;
use glam::{Mat4, Vec2, Vec3};
use std::time::Instant;
use sward::render::GrassImages;
use sward::scene::edits::{Edit, EditShape};
use sward::{FrameOptions, GpuContext, GrassLayer, LayerConfig, Renderer, RendererConfig};

/// Query radii timed, metres.
const RADII: [f32; 3] = [0.3, 1.0, 4.0];
/// Queries per timed batch, and batches per radius.
const BATCH: usize = 500;
const BATCHES: usize = 40;

/// The sweep's results.
pub struct EditsRow {
    pub clumps: u64,
    pub tiles: usize,
    /// (radius, median µs per query, p95 of the batches' µs per query, mean deformed share seen).
    pub queries: Vec<(f32, f64, f64, f64)>,
    /// Mow dabs: CPU µs of `edit` (median, max), tiles regenerated (median),
    /// GPU ms of the `stream` pass in the frame after (median, max).
    pub dab_us: (f64, f64),
    pub dab_tiles: u32,
    pub stream_ms: (f64, f64),
    pub dabs: usize,
}

pub fn run(ctx: &GpuContext, size: (u32, u32), msaa: u32, frames: u32, dabs: usize) -> Result<EditsRow> {
    let loaded = sward::scene::file::default_scene()?;
    let mut scene = loaded.scene;
    scene.colliders.clear();
    let config = sward::FieldConfig {
        editable: true,
        ..loaded.field
    };
    let textures = GrassImages::procedural(256, sward::render::textures::DEFAULT_LAYERS, 1)?.upload(ctx);
    let field = sward::Field::generate(ctx, &scene, &config, textures.layers)?;
    let rc = RendererConfig {
        width: size.0,
        height: size.1,
        msaa,
    };
    let mut renderer = Renderer::new(ctx, &scene, rc)?;
    let lc = LayerConfig {
        field: config,
        sim: Some(sward::SimConfig {
            max_colliders: 1,
            max_shapes: 1,
            ..loaded.sim
        }),
        ..Default::default()
    };
    let mut layer = GrassLayer::from_parts(ctx, &scene, field, textures, renderer.layer_targets(), lc)?;
    let ball = layer.add_collider(sward::base::collider::ColliderMesh::sphere(0.6, 16)?)?;
    let camera = scene.cameras[0].camera;
    let centre = scene.terrain.origin + 0.5 * scene.terrain.size;
    let mut t = 0.0;
    let mut step = |layer: &mut GrassLayer, renderer: &mut Renderer, p: Vec2| -> Result<sward::FrameStats> {
        let y = scene.terrain.height(p);
        layer.set_transform(ball, Mat4::from_translation(Vec3::new(p.x, y + 0.4, p.y)))?;
        t += 1.0 / 60.0;
        renderer.render_frame(ctx, &scene, layer, &camera, t, 1.0 / 60.0, FrameOptions::default())?;
        Ok(layer.wait_for_stats()?.1)
    };
    // The ball rolls across the middle: trampled grass to ask about.
    for i in 0..frames {
        step(&mut layer, &mut renderer, centre + Vec2::new(i as f32 * 0.1 - 1.0, 0.0))?;
    }
    let mut rng = 0x9e37_79b9u32;
    let mut random_point = || {
        let mut r = || {
            rng = sward::base::rng::pcg(rng);
            sward::base::rng::rand01(rng)
        };
        scene.terrain.origin + Vec2::new(r(), r()) * scene.terrain.size
    };
    let mut queries = Vec::new();
    for radius in RADII {
        let mut per_query = Vec::new();
        let mut deformed = 0.0;
        for b in 0..BATCHES {
            // Half the batches about the trampled middle, half anywhere.
            let points: Vec<Vec2> = (0..BATCH)
                .map(|i| {
                    if b % 2 == 0 {
                        centre + Vec2::new((i % 25) as f32 * 0.08 - 1.0, (i / 25) as f32 * 0.05 - 0.5)
                    } else {
                        random_point()
                    }
                })
                .collect();
            let t0 = Instant::now();
            for &p in &points {
                let q = layer.grass_at(p, radius)?;
                deformed += q.deformed as f64;
            }
            per_query.push(t0.elapsed().as_secs_f64() * 1e6 / BATCH as f64);
        }
        let (m, p95) = median_p95(&per_query);
        queries.push((radius, m, p95, deformed / (BATCH * BATCHES) as f64));
    }
    // Mow dabs along a line, one per frame.
    let (mut dab_us, mut dab_tiles, mut stream_ms) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..dabs {
        let p = centre + Vec2::new(i as f32 * 0.5 - 10.0, 6.0);
        let edit = Edit::Mow {
            shape: EditShape::Circle { center: p, radius: 1.0 },
            height: 0.08,
        };
        let t0 = Instant::now();
        let tiles = layer.edit(&edit)?;
        dab_us.push(t0.elapsed().as_secs_f64() * 1e6);
        dab_tiles.push(tiles as u32);
        let stats = step(&mut layer, &mut renderer, centre)?;
        if let Some(ms) = stats.pass_ms("stream") {
            stream_ms.push(ms);
        }
    }
    let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    Ok(EditsRow {
        clumps: layer.field().resident_clumps(),
        tiles: layer.field().tiles.len(),
        queries,
        dab_us: (median(&dab_us), max(&dab_us)),
        dab_tiles: median_u32(&dab_tiles),
        stream_ms: (median(&stream_ms), max(&stream_ms)),
        dabs,
    })
}

/// The sweep's Markdown section.
pub fn markdown(r: &EditsRow) -> String {
    let mut md = format!(
        "\n## Grass queries and edits (default scene, editable: {} clumps in {} tiles, a ball trampling the middle)\n\n",
        r.clumps, r.tiles
    );
    md.push_str(
        "| query radius (m) | CPU µs per query, median / p95 of batches | mean deformed share seen |\n|---|---|---|\n",
    );
    for (radius, m, p95, d) in &r.queries {
        md.push_str(&format!("| {radius} | {m:.2} / {p95:.2} | {d:.3} |\n"));
    }
    md.push_str(&format!(
        "\n{} mow dabs (1 m radius): `GrassLayer::edit` CPU {:.0} µs median, {:.0} µs max; {} tiles regenerated per dab (median); the frame's `stream` pass {:.3} ms median, {:.3} ms max on the GPU.\n",
        r.dabs, r.dab_us.0, r.dab_us.1, r.dab_tiles, r.stream_ms.0, r.stream_ms.1
    ));
    md
}
