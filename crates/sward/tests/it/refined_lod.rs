//! Levels of detail of the refined meshes (issue 30): pressed grass near
//! the eye looks as with today's full tessellation, the GPU's level lists
//! agree with the CPU port (`visibility.rs`), and the triangles a refined
//! mesh costs fall with its distance.

use crate::common;
use crate::image::{difference, reference_dir};
use glam::Vec3;
use sward::render::refined_lod::{self, LEVELS};
use sward::render::GrassImages;
use sward::scene::image_io::write_png_rgba;
use sward::{Camera, FieldConfig, GpuContext, GrassLayer, LayerConfig, Renderer, RendererConfig, Scene, SimConfig};

/// Adaptive against full tessellation at the closeup, set on lavapipe
/// (Mesa 25: measured 0.05 levels mean, 0.08 % of the pixels off by more
/// than 32): the coarser levels move a blade's edge here and there.
const CLOSEUP_MEAN_LEVELS: f64 = 0.25;
const CLOSEUP_OUTLIER_FRACTION: f64 = 0.003;

const SIZE: (u32, u32) = (320, 180);

/// The default scene's meadow (32 m) after `steps` steps of its colliders,
/// its layer drawing refined meshes with `segment_px` (0: full).
fn trampled(ctx: &GpuContext, scene: &Scene, seed: u32, segment_px: f32, steps: u32) -> (Renderer, GrassLayer) {
    let textures = GrassImages::procedural(32, 4, 1).unwrap().upload(ctx);
    let config = FieldConfig {
        density: 10.0,
        seed,
        ..Default::default()
    };
    let field = sward::Field::generate(ctx, scene, &config, textures.layers).unwrap();
    let rc = RendererConfig {
        width: SIZE.0,
        height: SIZE.1,
        msaa: 4,
    };
    let lc = LayerConfig {
        sim: Some(SimConfig {
            max_colliders: scene.colliders.len() as u32,
            ..Default::default()
        }),
        refined_segment_pixels: segment_px,
        simulation_culling: false,
        ..Default::default()
    };
    let (mut r, mut layer) = common::host(ctx, scene, field, textures, rc, lc);
    let ids: Vec<_> = scene
        .colliders
        .iter()
        .map(|c| layer.add_collider(c.shape.mesh().unwrap()).unwrap())
        .collect();
    let dt = 1.0 / 30.0;
    let camera = scene.camera("trail").unwrap();
    for f in 0..steps {
        let time = f as f32 * dt;
        for (id, c) in ids.iter().zip(&scene.colliders) {
            layer
                .set_rigid_transform(*id, c.transform(&scene.terrain, time))
                .unwrap();
        }
        r.render_frame(ctx, scene, &mut layer, &camera, time, dt, Default::default())
            .unwrap();
    }
    layer.wait_for_stats().unwrap();
    (r, layer)
}

/// A camera `distance` metres from the first collider's foot (back along
/// -x and up), looking at the ground beside it.
fn camera_at(scene: &Scene, time: f32, distance: f32) -> Camera {
    let c = scene.colliders[0].transform(&scene.terrain, time).translation;
    let g = glam::Vec2::new(c.x, c.z);
    let foot = Vec3::new(c.x, scene.terrain.height(g), c.z);
    let back = Vec3::new(-0.8, 0.55, 0.25).normalize();
    Camera::look_at(foot + back * distance, foot)
}

/// Per level, the refined meshes the last frame drew.
fn level_counts(ctx: &GpuContext, layer: &GrassLayer) -> Vec<usize> {
    let lists = layer.visibility().unwrap().read_visible_slots(ctx).unwrap();
    lists.iter().map(Vec::len).collect()
}

fn triangles(layer: &GrassLayer, counts: &[usize]) -> usize {
    let sim = layer.simulation().unwrap().config();
    let s = layer.config().refined_tessellation;
    (0..LEVELS)
        .map(|l| counts[l as usize] * refined_lod::triangles(l, sim.rows, sim.cols, s) as usize)
        .sum()
}

const STEPS: u32 = 12;

#[test]
fn adaptive_refined_meshes_look_like_full_ones_up_close() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("adaptive_refined_meshes_look_like_full_ones_up_close");
    let scene = Scene::default_scene_sized(seed, 32.0).unwrap();
    let camera = camera_at(&scene, (STEPS - 1) as f32 / 30.0, 2.5);
    let paused = sward::FrameOptions {
        pause_simulation: true,
        ..Default::default()
    };
    let mut frames = Vec::new();
    let mut counts = Vec::new();
    for px in [refined_lod::DEFAULT_SEGMENT_PIXELS, 0.0] {
        let (mut r, mut layer) = trampled(&ctx, &scene, seed, px, STEPS);
        common::render(&ctx, &scene, &mut r, &mut layer, &camera, 0.4, paused);
        let c = level_counts(&ctx, &layer);
        eprintln!(
            "segment px {px}: refined meshes per level {c:?}, {} triangles",
            triangles(&layer, &c)
        );
        counts.push((c.clone(), triangles(&layer, &c)));
        frames.push(r.read_rgba(&ctx).unwrap());
    }
    let (adaptive, full) = (&counts[0], &counts[1]);
    assert!(full.0[0] > 20, "the closeup shows only {} refined meshes", full.0[0]);
    assert_eq!(adaptive.0.iter().sum::<usize>(), full.0[0], "the same meshes are drawn");
    assert!(
        adaptive.0.iter().filter(|&&n| n > 0).count() >= 2,
        "the closeup uses one level only: {:?}",
        adaptive.0
    );
    assert!(
        adaptive.1 < full.1,
        "adaptive {} triangles, full {}",
        adaptive.1,
        full.1
    );
    let (mean, frac, diff) = difference(&frames[0], &frames[1]);
    eprintln!(
        "adaptive vs full: mean {mean:.3} levels, {:.3} % outliers",
        frac * 100.0
    );
    if mean > CLOSEUP_MEAN_LEVELS || frac > CLOSEUP_OUTLIER_FRACTION {
        let dir = reference_dir();
        write_png_rgba(&dir.join("refined-lod-actual.png"), SIZE.0, SIZE.1, &frames[0]).unwrap();
        write_png_rgba(&dir.join("refined-lod-full.png"), SIZE.0, SIZE.1, &frames[1]).unwrap();
        write_png_rgba(&dir.join("refined-lod-diff.png"), SIZE.0, SIZE.1, &diff).unwrap();
        panic!(
            "adaptive refined meshes change the closeup: mean {mean:.3} levels (at most {CLOSEUP_MEAN_LEVELS}), {:.3} % outliers (at most {:.3})",
            frac * 100.0,
            CLOSEUP_OUTLIER_FRACTION * 100.0
        );
    }
}

#[test]
fn refined_mesh_triangles_fall_with_distance() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("refined_mesh_triangles_fall_with_distance");
    let scene = Scene::default_scene_sized(seed, 32.0).unwrap();
    let (mut r, mut layer) = trampled(&ctx, &scene, seed, refined_lod::DEFAULT_SEGMENT_PIXELS, STEPS);
    let paused = sward::FrameOptions {
        pause_simulation: true,
        ..Default::default()
    };
    let mut means = Vec::new();
    for d in [0.6, 1.5, 3.0, 6.0, 12.0, 24.0] {
        let camera = camera_at(&scene, (STEPS - 1) as f32 / 30.0, d);
        common::render(&ctx, &scene, &mut r, &mut layer, &camera, 0.4, paused);
        let c = level_counts(&ctx, &layer);
        let drawn: usize = c.iter().sum();
        assert!(drawn > 0, "no refined mesh in view at {d} m");
        let mean = triangles(&layer, &c) as f64 / drawn as f64;
        eprintln!("{d} m: {drawn} refined meshes, per level {c:?}, {mean:.1} triangles each");
        means.push(mean);
    }
    for w in means.windows(2) {
        assert!(w[1] <= w[0], "triangles per refined mesh rose with distance: {means:?}");
    }
    let full = refined_lod::triangles(0, 5, 3, layer.config().refined_tessellation) as f64;
    assert!(means[0] > 0.25 * full, "near the eye the meshes are coarse: {means:?}");
    assert!(
        *means.last().unwrap() < 0.1 * full,
        "far off they are not coarse: {means:?}"
    );
}
