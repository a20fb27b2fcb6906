//! GPU-driven visibility: the depth pyramid and the cull kernel
//! against their CPU ports, culling counts for constructed views, culled
//! against unculled renders, and the distance LOD's continuity.

use crate::common;
use glam::{Vec2, Vec3};
use sward::base::collider::{ColliderMesh, RigidTransform};
use sward::field::generate::{pcg, rand01};
use sward::gpu::readback;
use sward::render::{GrassImages, GrassTextures};
use sward::scene::{Camera, StaticMesh};
use sward::visibility::gpu_types::tile_state;
use sward::visibility::{cpu, hiz, lod, tile_records, CullConfig, Lod};
use sward::{
    Field, FieldConfig, GpuContext, GrassLayer, LayerConfig, LayoutMaps, Renderer, RendererConfig, Scene, SimConfig,
    Simulation,
};

/// Image agreement of culled and unculled renders, set on lavapipe (Mesa
/// 22.3.6): edge-on quads that are culled cover slivers of a pixel, and
/// draw order changes which of two equally deep fragments wins.
const AGREE_MEAN_LEVELS: f64 = 1.0;
const AGREE_OUTLIER_FRACTION: f64 = 0.005;

fn field_for(ctx: &GpuContext, scene: &Scene, density: f32, seed: u32) -> (Field, GrassTextures) {
    let textures = GrassImages::procedural(32, 4, 1).unwrap().upload(ctx);
    let config = FieldConfig {
        density,
        seed,
        ..Default::default()
    };
    (Field::generate(ctx, scene, &config, textures.layers).unwrap(), textures)
}

/// The demo host and a layer over a fresh field of `density` and `seed`
/// (the same seed gives the same field); refined meshes at their full
/// level, so a culled frame can match the paper's unculled one.
fn host(
    ctx: &GpuContext,
    scene: &Scene,
    field: (f32, u32),
    culling: CullConfig,
    size: (u32, u32),
    msaa: u32,
    sim: Option<SimConfig>,
) -> (Renderer, GrassLayer) {
    host_lod(ctx, scene, field, (culling, 0.0), size, msaa, sim)
}

/// [`host`] with the refined meshes' levels of detail at `segment_px`.
fn host_lod(
    ctx: &GpuContext,
    scene: &Scene,
    (density, seed): (f32, u32),
    (culling, segment_px): (CullConfig, f32),
    (width, height): (u32, u32),
    msaa: u32,
    sim: Option<SimConfig>,
) -> (Renderer, GrassLayer) {
    let (field, textures) = field_for(ctx, scene, density, seed);
    let rc = RendererConfig { width, height, msaa };
    let lc = LayerConfig {
        sim,
        culling,
        refined_segment_pixels: segment_px,
        // The simulations compared here must not depend on the view.
        simulation_culling: false,
        ..Default::default()
    };
    common::host(ctx, scene, field, textures, rc, lc)
}

/// Mean absolute difference (levels) and fraction of pixels off by > 32.
fn image_difference(a: &[u8], b: &[u8]) -> (f64, f64) {
    let (mut sum, mut outliers) = (0.0, 0usize);
    for (pa, pb) in a.chunks_exact(4).zip(b.chunks_exact(4)) {
        let d: Vec<i32> = (0..3).map(|c| (pa[c] as i32 - pb[c] as i32).abs()).collect();
        sum += d.iter().sum::<i32>() as f64 / 3.0;
        outliers += (d.iter().max().copied().unwrap_or(0) > 32) as usize;
    }
    let n = (a.len() / 4) as f64;
    (sum / n, outliers as f64 / n)
}

fn random_camera(scene: &Scene, seed: u32) -> Camera {
    let r = |k: u32| rand01(pcg(seed.wrapping_add(k)));
    let t = &scene.terrain;
    let at = |u: f32, v: f32| t.origin + t.size * Vec2::new(u, v);
    let e = at(0.2 + 0.6 * r(1), 0.2 + 0.6 * r(2));
    let g = at(r(3), r(4));
    let eye = Vec3::new(e.x, t.height(e) + 1.0 + 3.0 * r(5), e.y);
    Camera::look_at(eye, Vec3::new(g.x, t.height(g), g.y))
}

#[test]
fn gpu_culling_matches_cpu_port() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("gpu_culling_matches_cpu_port");
    let scene = Scene::default_scene_sized(seed, 32.0).unwrap();
    let culling = CullConfig {
        edge_on: 0.1,
        lod: Some(Lod {
            start: 3.0,
            end: 12.0,
            min_density: 0.3,
            max_distance: 26.0,
        }),
        ..CullConfig::default()
    };
    let (mut r, mut layer) = host(&ctx, &scene, (8.0, seed), culling, (160, 90), 4, None);
    let camera = random_camera(&scene, seed);
    let stats = common::render(&ctx, &scene, &mut r, &mut layer, &camera, 0.7, Default::default());
    let field = layer.field();
    let v = layer.visibility().unwrap();
    let uniform = *layer.last_frame_uniform();
    let levels = v.hiz.read(&ctx).unwrap();
    let expected = cpu::cull_clumps(
        &uniform,
        &v.params(&culling, uniform.view_proj()),
        &tile_records(field),
        (&field.read_clumps(&ctx).unwrap(), &field.read_trails(&ctx).unwrap()),
        &levels,
    );
    let states = v.read_tile_states(&ctx).unwrap();
    let tile_mismatch = states.iter().zip(&expected.tile_state).filter(|(a, b)| a != b).count();
    assert!(tile_mismatch <= 1, "{tile_mismatch} tiles differ from the CPU port");
    let gpu = v.read_visible(&ctx).unwrap();
    let set: std::collections::HashSet<u32> = gpu.iter().copied().collect();
    let only_cpu = expected.visible.iter().filter(|i| !set.contains(i)).count();
    let only_gpu = gpu.len() + only_cpu - expected.visible.len();
    let allowed = 2 + expected.visible.len() / 500;
    assert!(
        only_cpu + only_gpu <= allowed,
        "drawn clumps differ: {only_cpu} only on the CPU, {only_gpu} only on the GPU (of {})",
        expected.visible.len()
    );
    let c = stats.cull.unwrap().counters;
    assert_eq!(c.clumps_drawn as usize, gpu.len());
    assert_eq!(
        c.clumps_tested,
        c.clumps_drawn + c.clumps_deformed + c.clumps_distance + c.clumps_frustum + c.clumps_edge_on
    );
    assert_eq!(
        c.tiles_visible + c.tiles_frustum + c.tiles_occluded,
        field.tiles.len() as u32
    );
    eprintln!("GPU counters {c:?}\nCPU counters {:?}", expected.counters);
    // Compare each reason too, within the same float slack.
    let close = |a: u32, b: u32| a.abs_diff(b) as usize <= allowed;
    let e = expected.counters;
    assert!(close(c.clumps_distance, e.clumps_distance) && close(c.clumps_edge_on, e.clumps_edge_on));
    assert!(close(c.clumps_frustum, e.clumps_frustum));
}

#[test]
fn depth_pyramid_matches_cpu_reduction() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("depth_pyramid_matches_cpu_reduction");
    // No grass: the pyramid is built before the quads are drawn, so only
    // then is the final depth buffer the occluders' depth.
    let mut scene = Scene::default_scene_sized(seed, 24.0).unwrap();
    scene.maps = LayoutMaps::uniform((8, 8), 0.0, Vec3::Y, 0.0);
    // 90 rows halve to an odd 45: the last texel must take the extra row.
    for msaa in [1, 4] {
        let (mut r, mut layer) = host(&ctx, &scene, (2.0, seed), CullConfig::default(), (150, 90), msaa, None);
        let camera = random_camera(&scene, seed);
        common::render(&ctx, &scene, &mut r, &mut layer, &camera, 0.0, Default::default());
        if !r.targets().depth_sampleable {
            // Multisampled depth on GL: no pyramid, and the cull kernel is
            // told so (its occlusion stage is off).
            let v = layer.visibility().unwrap();
            assert!(!v.hiz.seeded());
            let params = v.params(&CullConfig::default(), glam::Mat4::IDENTITY);
            assert_eq!(params.stages & sward::visibility::gpu_types::stage::OCCLUSION, 0);
            continue;
        }
        let levels = layer.visibility().unwrap().hiz.read(&ctx).unwrap();
        assert_eq!(levels.len() as u32, hiz::level_count(150, 90));
        assert_eq!((levels.last().unwrap().width, levels.last().unwrap().height), (1, 1));
        // GL cannot copy depth textures to buffers: there the pyramid is
        // checked against its own reduction and the sky/ground split only.
        let depth_copies = ctx.adapter.as_ref().is_none_or(|a| {
            a.get_downlevel_capabilities()
                .flags
                .contains(wgpu::DownlevelFlags::DEPTH_TEXTURE_AND_BUFFER_COPIES)
        });
        if msaa == 1 && depth_copies {
            let depth = readback::read_f32_level(&ctx, &r.targets().depth_texture, 0).unwrap();
            let differ = depth.iter().zip(&levels[0].depth).filter(|(a, b)| a != b).count();
            assert_eq!(differ, 0, "level 0 differs from the depth buffer in {differ} texels");
        }
        // Some random cameras look down and see no sky (seeds 2119145551 and
        // 646194314 do): the reduction is still tested, on ground only.
        let far = levels[0].depth.iter().filter(|&&z| z == 1.0).count();
        assert!(far < levels[0].depth.len(), "the view shows ground");
        for k in 1..levels.len() {
            let expected = hiz::cpu::reduce(&levels[k - 1]);
            assert_eq!((expected.width, expected.height), (levels[k].width, levels[k].height));
            let differ = expected
                .depth
                .iter()
                .zip(&levels[k].depth)
                .filter(|(a, b)| a != b)
                .count();
            assert_eq!(
                differ, 0,
                "level {k} (msaa {msaa}): {differ} texels differ from the CPU reduction"
            );
        }
    }
}

#[test]
fn everything_behind_the_camera_is_culled() {
    let Some(ctx) = common::gpu() else { return };
    let scene = Scene::default_scene_sized(3, 24.0).unwrap();
    let (mut r, mut layer) = host(&ctx, &scene, (4.0, 3), CullConfig::default(), (96, 54), 1, None);
    let tiles = layer.field().tiles.len() as u32;
    let t = &scene.terrain;
    let edge = t.origin + Vec2::new(t.size.x + 2.0, t.size.y * 0.5);
    let eye = Vec3::new(edge.x, t.height(t.origin + t.size * 0.5) + 2.0, edge.y);
    let away = Camera::look_at(eye, eye + Vec3::new(10.0, -1.0, 0.0));
    let c = common::render(&ctx, &scene, &mut r, &mut layer, &away, 0.0, Default::default())
        .cull
        .unwrap()
        .counters;
    assert_eq!(c.tiles_frustum, tiles);
    assert_eq!((c.tiles_visible, c.clumps_drawn), (0, 0));
    // Turned around, the same camera sees the meadow.
    let back = Camera::look_at(eye, eye - Vec3::new(10.0, 1.0, 0.0));
    let c = common::render(&ctx, &scene, &mut r, &mut layer, &back, 0.0, Default::default())
        .cull
        .unwrap()
        .counters;
    assert!(c.tiles_visible > 0 && c.clumps_drawn > 0);
}

fn ray_hits_box(from: Vec3, to: Vec3, lo: Vec3, hi: Vec3) -> bool {
    let d = to - from;
    let (mut t0, mut t1) = (0.0f32, 1.0f32);
    for a in 0..3 {
        if d[a].abs() < 1e-9 {
            if from[a] < lo[a] || from[a] > hi[a] {
                return false;
            }
            continue;
        }
        let (mut n, mut f) = ((lo[a] - from[a]) / d[a], (hi[a] - from[a]) / d[a]);
        if n > f {
            std::mem::swap(&mut n, &mut f);
        }
        t0 = t0.max(n);
        t1 = t1.min(f);
    }
    t0 <= t1
}

#[test]
fn a_wall_hides_the_tiles_behind_it() {
    let Some(ctx) = common::gpu() else { return };
    let mut scene = common::scene_with(
        sward::Terrain::flat(Vec2::splat(32.0)).unwrap(),
        LayoutMaps::uniform((16, 16), 1.0, Vec3::Y, 0.5),
    );
    scene.colliders.clear();
    let center = scene.terrain.origin + scene.terrain.size * 0.5;
    let (half, at) = (Vec3::new(5.0, 2.5, 0.25), Vec3::new(center.x, 2.5, center.y - 8.0));
    scene.statics = vec![StaticMesh {
        name: "wall".into(),
        mesh: ColliderMesh::cuboid(half).unwrap(),
        transform: RigidTransform::at(at),
    }];
    let eye = Vec3::new(center.x, 1.6, center.y - 14.0);
    let camera = Camera::look_at(eye, Vec3::new(center.x, 0.5, center.y + 16.0));
    // GL samples no multisampled depth, so occlusion there needs one sample.
    let msaa = if ctx.adapter_info.backend == wgpu::Backend::Gl {
        1
    } else {
        4
    };
    let (mut r, mut layer) = host(&ctx, &scene, (4.0, 5), CullConfig::default(), (192, 108), msaa, None);
    let c = common::render(&ctx, &scene, &mut r, &mut layer, &camera, 0.0, Default::default())
        .cull
        .unwrap()
        .counters;
    let states = layer.visibility().unwrap().read_tile_states(&ctx).unwrap();
    let culled_image = r.read_rgba(&ctx).unwrap();
    let field = layer.field();
    // Tiles of which no sample point is in sight: inside the view and not
    // behind the wall. The part of a tile's box under the flat ground is
    // hidden by the ground, so the points start 5 cm above it.
    let (wlo, whi) = (at - half, at + half);
    let view_proj = layer.last_frame_uniform().view_proj();
    let in_sight = |p: Vec3| {
        let c = view_proj * p.extend(1.0);
        let inside = c.w > 0.0 && c.x.abs() <= c.w && c.y.abs() <= c.w && c.z >= 0.0 && c.z <= c.w;
        inside && !ray_hits_box(eye, p, wlo, whi)
    };
    let n = 8;
    let hidden: Vec<bool> = tile_records(field)
        .iter()
        .map(|t| {
            let (lo, hi) = (
                Vec3::from(t.bounds_min).max(Vec3::new(f32::MIN, 0.05, f32::MIN)),
                Vec3::from(t.bounds_max),
            );
            !(0..=n).any(|a| {
                (0..=n).any(|b| {
                    (0..=n).any(|c| in_sight(lo + (hi - lo) * Vec3::new(a as f32, b as f32, c as f32) / n as f32))
                })
            })
        })
        .collect();
    // Hidden by the wall, not merely outside the view.
    let hidden_count = (0..states.len())
        .filter(|&i| hidden[i] && states[i] != tile_state::CULLED_FRUSTUM)
        .count();
    let occluded: Vec<usize> = (0..states.len())
        .filter(|&i| states[i] == tile_state::OCCLUDED)
        .collect();
    eprintln!(
        "{hidden_count} tiles hidden behind the wall, {} culled as occluded",
        c.tiles_occluded
    );
    assert!(
        hidden_count >= 4,
        "the wall hides {hidden_count} tiles; the test needs more"
    );
    for &i in &occluded {
        let t = tile_records(field)[i];
        assert!(
            hidden[i],
            "tile {i} ({:?}..{:?}) is culled as occluded but part of it is in sight of {eye}",
            t.bounds_min, t.bounds_max
        );
    }
    assert!(
        2 * occluded.len() >= hidden_count,
        "only {} of {hidden_count} hidden tiles culled",
        occluded.len()
    );
    assert_eq!(c.tiles_occluded as usize, occluded.len());
    let open_culling = CullConfig {
        occlusion: false,
        ..CullConfig::default()
    };
    let (mut open, mut open_layer) = host(&ctx, &scene, (4.0, 5), open_culling, (192, 108), msaa, None);
    common::render(
        &ctx,
        &scene,
        &mut open,
        &mut open_layer,
        &camera,
        0.0,
        Default::default(),
    );
    let (mean, outliers) = image_difference(&culled_image, &open.read_rgba(&ctx).unwrap());
    assert!(
        mean < 0.05 && outliers == 0.0,
        "occlusion culling changed the picture: {mean} levels, {outliers} outliers"
    );
}

/// Runs `frames` frames of `scene`'s scripted colliders through the host
/// at 1/30 s, seen by `camera`; the last frame's statistics.
fn run_colliders(
    ctx: &GpuContext,
    scene: &Scene,
    (r, layer): (&mut Renderer, &mut GrassLayer),
    camera: &Camera,
    frames: u32,
) -> sward::FrameStats {
    let dt = 1.0 / 30.0;
    let ids: Vec<_> = scene
        .colliders
        .iter()
        .map(|c| layer.add_collider(c.shape.mesh().unwrap()).unwrap())
        .collect();
    let mut stats = Default::default();
    for f in 0..frames {
        let time = f as f32 * dt;
        for (id, c) in ids.iter().zip(&scene.colliders) {
            layer
                .set_rigid_transform(*id, c.transform(&scene.terrain, time))
                .unwrap();
        }
        r.render_frame(ctx, scene, layer, camera, time, dt, Default::default())
            .unwrap();
        stats = layer.wait_for_stats().unwrap().1;
    }
    stats
}

#[test]
fn culled_and_unculled_renders_agree() {
    let Some(ctx) = common::gpu() else { return };
    let scene = Scene::default_scene_sized(1, 32.0).unwrap();
    let sc = SimConfig {
        max_colliders: scene.colliders.len() as u32,
        ..Default::default()
    };
    let camera = scene.camera("trail").unwrap();
    let gpu_culling = CullConfig {
        lod: None,
        ..CullConfig::default()
    };
    let mut images = Vec::new();
    let mut refined_drawn = 0;
    for culling in [gpu_culling, CullConfig::paper()] {
        // The same field and the same ten steps: the same simulation state.
        let (mut r, mut layer) = host(&ctx, &scene, (8.0, 1), culling, (192, 108), 4, Some(sc));
        let stats = run_colliders(&ctx, &scene, (&mut r, &mut layer), &camera, 10);
        if let Some(c) = stats.cull {
            refined_drawn = c.counters.refined_drawn;
            assert!(c.counters.clumps_drawn < layer.field().clump_count);
        }
        images.push(r.read_rgba(&ctx).unwrap());
    }
    assert!(refined_drawn > 0, "the view shows no deformed clump");
    let (mean, outliers) = image_difference(&images[0], &images[1]);
    assert!(
        mean < AGREE_MEAN_LEVELS && outliers < AGREE_OUTLIER_FRACTION,
        "GPU-culled frame differs from the paper's: mean {mean:.3} levels, {:.3} % outliers",
        outliers * 100.0
    );
}

#[test]
fn refined_mesh_culling_matches_cpu_port() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("refined_mesh_culling_matches_cpu_port");
    let scene = Scene::default_scene_sized(seed, 32.0).unwrap();
    let sim = Some(SimConfig::default());
    // 6 px segments (the default): the trail's meshes at 128 x 72 fall into several levels.
    let lod = (CullConfig::default(), 6.0);
    let (mut r, mut layer) = host_lod(&ctx, &scene, (8.0, seed), lod, (128, 72), 1, sim);
    let trail = scene.camera("trail").unwrap();
    run_colliders(&ctx, &scene, (&mut r, &mut layer), &trail, 6);
    let mut seen = (0, 0);
    let mut levels_seen = [0u32; sward::render::refined_lod::LEVELS as usize];
    let paused = sward::FrameOptions {
        pause_simulation: true,
        ..Default::default()
    };
    for k in 0..3 {
        // Random views, and one at the colliders so some refined meshes are drawn.
        let camera = match k {
            0 => trail,
            _ => random_camera(&scene, seed ^ k),
        };
        let stats = common::render(&ctx, &scene, &mut r, &mut layer, &camera, 0.2, paused);
        let v = layer.visibility().unwrap();
        let u = *layer.last_frame_uniform();
        let pool = layer.simulation().unwrap().read_pool(&ctx).unwrap();
        let clumps = layer.field().read_clumps(&ctx).unwrap();
        let params = v.params(&CullConfig::default(), u.view_proj());
        let (expected, counters) = cpu::cull_refined(&params, u.view_proj(), &clumps, &pool.info);
        assert_eq!(
            v.read_visible_slots(&ctx).unwrap(),
            expected,
            "view {k}: slots per level of detail"
        );
        for (seen, list) in levels_seen.iter_mut().zip(&expected) {
            *seen += list.len() as u32;
        }
        let c = stats.cull.unwrap().counters;
        assert_eq!(
            (c.refined_tested, c.refined_culled, c.refined_drawn),
            (counters.refined_tested, counters.refined_culled, counters.refined_drawn)
        );
        seen = (seen.0 + c.refined_drawn, seen.1 + c.refined_culled);
    }
    assert!(seen.0 > 0, "no refined mesh was drawn in any view");
    let used = levels_seen.iter().filter(|&&n| n > 0).count();
    assert!(used >= 2, "the views use {used} level of detail: {levels_seen:?}");
}

const TEST_LOD: [f32; 4] = [4.0, 12.0, 0.25, 40.0];

#[test]
fn lod_scale_is_continuous_and_keeps_coverage() {
    let seed = common::fresh_seed("lod_scale_is_continuous_and_keeps_coverage");
    let step = 0.01;
    let clumps: Vec<u32> = (0..20_000).map(|i| pcg(seed ^ i)).collect();
    let mut worst_jump = 0.0f32;
    for &i in clumps.iter().take(2000) {
        let mut last = lod::scale(TEST_LOD, i, 0.0);
        for k in 1..(TEST_LOD[3] / step) as u32 + 20 {
            let s = lod::scale(TEST_LOD, i, k as f32 * step);
            worst_jump = worst_jump.max((s - last).abs());
            last = s;
        }
        assert_eq!(last, 0.0, "nothing is drawn beyond the cut-off");
    }
    // A popping LOD would jump by the full size (~1) in one step.
    assert!(worst_jump < 0.05, "size jumps by {worst_jump} within {step} m");
    for d in [0.0, 5.0, 8.0, 11.0, 20.0, 30.0] {
        let cover: f32 = clumps.iter().map(|&i| lod::scale(TEST_LOD, i, d).powi(2)).sum::<f32>() / clumps.len() as f32;
        assert!(
            (cover - 1.0).abs() < 0.04,
            "covered area at {d} m is {cover} of the full meadow's"
        );
    }
}

#[test]
fn lod_boundaries_give_bounded_frame_to_frame_change() {
    let Some(ctx) = common::gpu() else { return };
    let mut scene = Scene::default_scene_sized(2, 32.0).unwrap();
    scene.colliders.clear();
    let t = &scene.terrain;
    let c = t.origin + t.size * 0.5;
    let lod = Lod {
        start: TEST_LOD[0],
        end: TEST_LOD[1],
        min_density: TEST_LOD[2],
        max_distance: TEST_LOD[3],
    };
    let mut change = Vec::new();
    for lod in [Some(lod), None] {
        let culling = CullConfig {
            lod,
            ..CullConfig::default()
        };
        let (mut r, mut layer) = host(&ctx, &scene, (10.0, 2), culling, (160, 90), 4, None);
        let mut last: Option<Vec<u8>> = None;
        let mut worst = 0.0f64;
        for f in 0..5 {
            // 4 cm a frame toward the meadow: the fade band sweeps over clumps.
            let eye = Vec3::new(c.x - 10.0 + 0.04 * f as f32, t.height(c) + 1.8, c.y);
            let cam = Camera::look_at(eye, eye + Vec3::new(10.0, -1.5, 0.0));
            common::render(&ctx, &scene, &mut r, &mut layer, &cam, 0.5, Default::default());
            let img = r.read_rgba(&ctx).unwrap();
            if let Some(prev) = &last {
                worst = worst.max(image_difference(prev, &img).0);
            }
            last = Some(img);
        }
        change.push(worst);
    }
    eprintln!(
        "worst frame-to-frame change: LOD {:.3}, no LOD {:.3} levels",
        change[0], change[1]
    );
    assert!(
        change[0] <= change[1] * 1.5 + 0.1,
        "the LOD adds change between frames: {:.3} vs {:.3} levels",
        change[0],
        change[1]
    );
}

/// A flat 48 m meadow with one ball, and a simulation of it.
fn ball_meadow(ctx: &GpuContext) -> (Scene, Field, Simulation, sward::sim::ColliderId) {
    let scene = common::scene_with(
        sward::Terrain::flat(Vec2::splat(48.0)).unwrap(),
        LayoutMaps::uniform((16, 16), 1.0, Vec3::Y, 0.5),
    );
    let config = FieldConfig {
        density: 4.0,
        tile_size: 2.0,
        seed: 11,
        ..Default::default()
    };
    let field = Field::generate(ctx, &scene, &config, 4).unwrap();
    // The paper's recovery in the slots: the refined meshes are compared.
    let config = SimConfig {
        lasting_trails: false,
        ..Default::default()
    };
    let mut sim = Simulation::new(ctx, &field, config).unwrap();
    let ball = sim.add_collider(ctx, ColliderMesh::sphere(0.6, 12).unwrap()).unwrap();
    (scene, field, sim, ball)
}

#[test]
fn simulation_culling_skips_far_collisions_out_of_view_but_never_recovery() {
    use sward::sim::coarse::SimView;
    let Some(ctx) = common::gpu() else { return };
    let (scene, field, mut sim, ball) = ball_meadow(&ctx);
    let c = scene.terrain.origin + scene.terrain.size * 0.5;
    let eye = Vec3::new(c.x, 1.7, c.y);
    let forward = Camera::look_at(eye, eye + Vec3::new(10.0, -1.0, 0.0));
    let backward = Camera::look_at(eye, eye - Vec3::new(10.0, 1.0, 0.0));
    let dt = 1.0 / 30.0;
    // A ball 22 m behind the camera: the boxes of the tiles it touches (2 m
    // tiles grown by a clump's reach and a candidate cell) stay beyond the
    // kept radius and the margin.
    sim.set_transform(ball, RigidTransform::at(eye + Vec3::new(-22.0, -1.2, 0.0)))
        .unwrap();
    sim.set_view(Some(SimView::new(&forward, 16.0 / 9.0)));
    let s = sim.step(&ctx, &field, &scene.wind, 0.0, dt).unwrap();
    assert_eq!((s.colliding_tiles, s.contacts), (0, 0));
    assert!(s.skipped_tiles > 0);
    // 6 m behind it is within the kept radius: simulated.
    sim.set_transform(ball, RigidTransform::at(eye + Vec3::new(-6.0, -1.2, 0.0)))
        .unwrap();
    let s = sim.step(&ctx, &field, &scene.wind, dt, dt).unwrap();
    assert!(s.colliding_tiles > 0 && s.contacts > 0 && s.skipped_tiles == 0);

    // Trampled in view, then the camera turns away: recovery goes on exactly
    // as without simulation culling.
    let (_, field_b, mut plain, ball_b) = ball_meadow(&ctx);
    let (_, field_a, mut culled, ball_a) = ball_meadow(&ctx);
    culled.set_view(Some(SimView::new(&forward, 16.0 / 9.0)));
    let mut recovering = 0;
    for f in 0..16 {
        let t = f as f32 * dt;
        let at = if f < 6 {
            eye + Vec3::new(6.0 + 0.2 * f as f32, -1.2, 0.0)
        } else {
            eye + Vec3::new(6.0, 30.0, 0.0)
        };
        if f == 6 {
            culled.set_view(Some(SimView::new(&backward, 16.0 / 9.0)));
        }
        for (sim, field, id) in [(&mut plain, &field_b, ball_b), (&mut culled, &field_a, ball_a)] {
            sim.set_transform(id, RigidTransform::at(at)).unwrap();
            let s = sim.step(&ctx, field, &scene.wind, t, dt).unwrap();
            if f >= 6 && std::ptr::eq(field, &field_a) {
                recovering = recovering.max(s.recovering_tiles);
            }
        }
    }
    assert!(recovering > 0, "nothing recovered out of view");
    // Slots are handed out by atomics in any order: compare clump by clump.
    let by_clump = |sim: &Simulation| {
        let pool = sim.read_pool(&ctx).unwrap();
        let verts = (sim.config().rows * sim.config().cols) as usize;
        let mut m: Vec<(u32, u32, f32, Vec<[f32; 4]>)> = pool
            .info
            .iter()
            .enumerate()
            .filter(|(_, i)| i.clump != u32::MAX)
            .map(|(s, i)| {
                (
                    i.clump,
                    i.last_hit,
                    i.recover,
                    pool.vertices[s * verts..(s + 1) * verts].to_vec(),
                )
            })
            .collect();
        m.sort_by_key(|e| e.0);
        m
    };
    let (a, b) = (by_clump(&culled), by_clump(&plain));
    assert!(!b.is_empty(), "no clump is deformed any more");
    assert_eq!(a.len(), b.len(), "deformed clumps differ with simulation culling");
    for (x, y) in a.iter().zip(&b) {
        assert_eq!((x.0, x.1, x.2), (y.0, y.1, y.2), "slot state of clump {} differs", x.0);
        assert!(
            x.3 == y.3,
            "refined mesh of clump {} differs with simulation culling",
            x.0
        );
    }
}
