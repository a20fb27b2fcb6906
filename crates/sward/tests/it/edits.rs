//! Runtime edits (issue 18): mow, paint, erase and keep-out volumes, each
//! regenerating only the tiles it touches; grass queries.

use crate::common;
use glam::{Mat4, Vec2, Vec3};
use sward::field::clump::NO_SLOT;
use sward::field::generate::cpu;
use sward::field::SlotUse;
use sward::scene::edits::{Edit, EditShape};
use sward::scene::keep_out::KeepOut;
use sward::{Clump, Field, FieldConfig, GpuContext, GrassLayer, Renderer, Scene, Terrain};

/// An editable field on hills of 24 m with random maps, a layer with the
/// simulation, and a host at 64x36.
fn editable(ctx: &GpuContext, seed: u32, scene: &Scene) -> (Renderer, GrassLayer) {
    let config = FieldConfig {
        density: 12.0,
        tile_size: 3.0,
        seed,
        editable: true,
        ..Default::default()
    };
    let textures = sward::render::GrassImages::procedural(32, 2, seed).unwrap().upload(ctx);
    let field = Field::generate(ctx, scene, &config, textures.layers).unwrap();
    let rc = sward::RendererConfig {
        width: 64,
        height: 36,
        msaa: 1,
    };
    let lc = sward::LayerConfig {
        shadows: None,
        ..Default::default()
    };
    common::host(ctx, scene, field, textures, rc, lc)
}

fn frame(
    ctx: &GpuContext,
    scene: &Scene,
    r: &mut Renderer,
    layer: &mut GrassLayer,
    time: f32,
    pause: bool,
) -> sward::FrameStats {
    let camera = sward::Camera::look_at(Vec3::new(12.0, 8.0, -4.0), Vec3::new(12.0, 0.0, 12.0));
    let options = sward::FrameOptions {
        pause_simulation: pause,
        ..Default::default()
    };
    common::render(ctx, scene, r, layer, &camera, time, options)
}

/// Every tile's clumps (by tile index), from the slots of an editable field.
fn by_tile(ctx: &GpuContext, field: &Field) -> Vec<Vec<Clump>> {
    let clumps = field.read_clumps(ctx).unwrap();
    let stream = field.stream().unwrap();
    (0..field.tiles.len() as u32)
        .map(|t| {
            let slot = stream.slot_of(t).expect("an editable field holds every tile");
            let leaf = &field.octree.nodes[slot as usize + 1];
            clumps[leaf.clumps.start as usize..leaf.clumps.end as usize].to_vec()
        })
        .collect()
}

fn hills(seed: u32) -> Scene {
    let mut scene = common::scene_with(common::random_terrain(seed), common::random_maps(seed, 48));
    scene.statics.clear();
    scene.colliders.clear();
    scene
}

/// A point `(x, z)` metres from the terrain's smallest corner.
fn at(scene: &Scene, x: f32, z: f32) -> Vec2 {
    scene.terrain.origin + Vec2::new(x, z)
}

/// A ball of `radius` centred 0.4 m above the ground at `p`, pressing into
/// the grass for 3 frames: trampled grass under it.
fn trample(
    ctx: &GpuContext,
    scene: &Scene,
    (r, layer): (&mut Renderer, &mut GrassLayer),
    p: Vec2,
    radius: f32,
) -> sward::sim::ColliderId {
    let ball = layer
        .add_collider(sward::base::collider::ColliderMesh::sphere(radius, 16).unwrap())
        .unwrap();
    let y = scene.terrain.height(p);
    layer
        .set_transform(ball, Mat4::from_translation(Vec3::new(p.x, y + 0.4, p.y)))
        .unwrap();
    for i in 0..3 {
        frame(ctx, scene, r, layer, i as f32 / 60.0, false);
    }
    ball
}

fn tile_of(field: &Field, p: Vec2) -> u32 {
    let g = &field.tiles;
    let t = ((p - g.origin) / g.tile_size).floor().as_uvec2();
    t.y * g.count.x + t.x
}

#[test]
fn a_mowed_strip_is_at_most_the_mow_height_and_other_tiles_keep_their_clumps_and_state() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("edits mow");
    let scene = hills(seed);
    let (mut r, mut layer) = editable(&ctx, seed, &scene);
    // A ball tramples a tile far from the strip.
    let ball_at = at(&scene, 4.5, 19.5);
    trample(&ctx, &scene, (&mut r, &mut layer), ball_at, 0.7);
    let before = by_tile(&ctx, layer.field());
    let trampled = tile_of(layer.field(), ball_at);
    assert!(
        before[trampled as usize].iter().any(|c| c.slot != NO_SLOT),
        "the ball deformed clumps of its tile"
    );

    let (min, max) = (at(&scene, 14.0, 2.0), at(&scene, 17.0, 22.0));
    let height = 0.12;
    let mow = Edit::Mow {
        shape: EditShape::Rect { min, max },
        height,
    };
    // The texels it edits, on a copy of the edit maps: the tiles reading them.
    let rect = layer
        .field()
        .edit_maps()
        .unwrap()
        .clone()
        .apply(&mow, &scene.terrain)
        .unwrap()
        .unwrap();
    let expected: Vec<u32> = sward::field::tiles_reading(&layer.field().params, &rect).collect();
    let regenerated = layer.edit(&mow).unwrap();
    assert_eq!(regenerated, expected.len());
    assert!(
        !expected.contains(&trampled),
        "the trampled tile lies outside the strip"
    );
    // The next frame, with the simulation paused so nothing else moves.
    let stats = frame(&ctx, &scene, &mut r, &mut layer, 3.0 / 60.0, true);
    assert_eq!(stats.tiles_edited as usize, regenerated, "{stats}");
    let after = by_tile(&ctx, layer.field());
    let field = layer.field();
    let maps = field.layout_maps().unwrap();
    let mut mowed = 0;
    for t in 0..field.tiles.len() as u32 {
        if !expected.contains(&t) {
            assert!(
                after[t as usize] == before[t as usize],
                "tile {t} outside the strip is byte-identical"
            );
            continue;
        }
        // A regenerated tile is the CPU port's over the edited maps.
        let cpu_clumps = cpu::generate(&field.params, &scene.terrain, maps, &[t]).1;
        common::assert_matches_cpu(&after[t as usize], &cpu_clumps, &format!("mowed tile {t}"));
        for c in &after[t as usize] {
            let p = Vec2::new(c.root().x, c.root().z);
            // Roots lie within a cell of the texel they read: well inside
            // the strip every clump is capped.
            if p.cmpgt(min + 0.6).all() && p.cmplt(max - 0.6).all() {
                assert!(c.size().y <= height + 1e-3, "clump at {p} is {} m tall", c.size().y);
                mowed += 1;
            }
        }
    }
    assert!(mowed > 20, "{mowed} clumps inside the strip");
    assert!(expected.len() * 2 < field.tiles.len(), "most tiles are untouched");
    assert!(
        after[trampled as usize].iter().any(|c| c.slot != NO_SLOT),
        "the trampled tile outside the strip keeps its state"
    );
}

#[test]
fn paint_then_erase_restores_the_original_tiles_exactly_and_undo_does_too() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("edits paint erase");
    let mut scene = hills(seed);
    // A bare band across the middle: paint grows grass there, erase removes it.
    let (w, h) = scene.maps.resolution;
    for j in 0..h {
        for i in 0..w {
            if (20..28).contains(&j) {
                scene.maps.extent[(j * w + i) as usize] = 0;
            }
        }
    }
    let (mut r, mut layer) = editable(&ctx, seed, &scene);
    frame(&ctx, &scene, &mut r, &mut layer, 0.0, true);
    let original = by_tile(&ctx, layer.field());
    let count = |t: &[Vec<Clump>]| t.iter().map(|c| c.len()).sum::<usize>();

    let band = EditShape::Rect {
        min: at(&scene, 0.0, 10.0),
        max: at(&scene, 24.0, 14.0),
    };
    let paint = Edit::Paint {
        center: at(&scene, 11.0, 12.0),
        radius: 1.8,
        strength: 1.0,
    };
    layer.edit(&paint).unwrap();
    frame(&ctx, &scene, &mut r, &mut layer, 0.0, true);
    let painted = by_tile(&ctx, layer.field());
    assert!(
        count(&painted) > count(&original) + 20,
        "paint grows grass on the bare band: {} -> {}",
        count(&original),
        count(&painted)
    );
    layer.edit(&Edit::Erase(band.clone())).unwrap();
    frame(&ctx, &scene, &mut r, &mut layer, 0.0, true);
    assert!(
        by_tile(&ctx, layer.field()) == original,
        "erasing the band restores the original tiles"
    );

    // Undo both, then paint and paint back: the original each time.
    layer.undo_edit().unwrap().unwrap();
    frame(&ctx, &scene, &mut r, &mut layer, 0.0, true);
    assert!(
        by_tile(&ctx, layer.field()) == painted,
        "undoing the erase brings the paint back"
    );
    layer.undo_edit().unwrap().unwrap();
    frame(&ctx, &scene, &mut r, &mut layer, 0.0, true);
    assert!(
        by_tile(&ctx, layer.field()) == original,
        "undoing the paint restores the original"
    );
    let thin = |s: f32| Edit::Paint {
        center: at(&scene, 6.0, 5.0),
        radius: 2.5,
        strength: s,
    };
    layer.edit(&thin(-0.6)).unwrap();
    frame(&ctx, &scene, &mut r, &mut layer, 0.0, true);
    assert!(
        count(&by_tile(&ctx, layer.field())) < count(&original),
        "negative paint thins the grass"
    );
    layer.edit(&thin(0.6)).unwrap();
    frame(&ctx, &scene, &mut r, &mut layer, 0.0, true);
    assert!(
        by_tile(&ctx, layer.field()) == original,
        "painting back restores the original"
    );
    assert!(layer.undo_edit().unwrap().is_some(), "the last paint can be undone");
}

#[test]
fn an_edit_over_trampled_grass_returns_its_refined_meshes_to_the_pool() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("edits release");
    let scene = hills(seed);
    let (mut r, mut layer) = editable(&ctx, seed, &scene);
    // Where the random maps grow the most grass (some seeds leave a
    // clearing at any one point).
    let density = |p: Vec2| layer.grass_at(p, 0.8).unwrap().density;
    let ball_at = [(10.0, 10.0), (6.0, 6.0), (14.0, 14.0), (6.0, 14.0), (14.0, 6.0)]
        .map(|(x, z)| at(&scene, x, z))
        .into_iter()
        .max_by(|a, b| density(*a).total_cmp(&density(*b)))
        .unwrap();
    let y = scene.terrain.height(ball_at);
    let ball = trample(&ctx, &scene, (&mut r, &mut layer), ball_at, 0.8);
    // A paused frame takes the last step's counts; the pool stays as it left it.
    frame(&ctx, &scene, &mut r, &mut layer, 3.0 / 60.0, true);
    let sim = layer.simulation().unwrap();
    let before = sim.read_pool(&ctx).unwrap();
    let held = before.info.iter().filter(|s| s.clump != NO_SLOT).count();
    assert!(held > 3, "the ball holds refined meshes ({held})");
    // The counts per leaf match the CPU port of the count kernel.
    let first = sward::sim::deformed::leaf_first(layer.field());
    let (_, counts) = layer.simulation().unwrap().deformed_per_leaf().expect("counts arrived");
    assert_eq!(
        counts,
        sward::sim::deformed::cpu::count(&before.info, &first).as_slice()
    );
    let q = layer.grass_at(ball_at, 0.5).unwrap();
    assert!(q.deformed > 0.0, "the query sees the trampled grass: {q:?}");

    // Erase under the ball, the ball lifted away; the release runs before
    // the regeneration, the simulation paused.
    layer
        .set_transform(ball, Mat4::from_translation(Vec3::new(ball_at.x, y + 50.0, ball_at.y)))
        .unwrap();
    let shape = EditShape::Circle {
        center: ball_at,
        radius: 1.0,
    };
    let regenerated_tiles: Vec<u32> = {
        let changed = layer.edit(&Edit::Erase(shape)).unwrap();
        assert!(changed > 0);
        (0..layer.field().tiles.len() as u32)
            .filter(|&t| {
                let (lo, hi) = layer.field().tiles.rect(t);
                ball_at.clamp(lo, hi).distance(ball_at) < 1.0
            })
            .collect()
    };
    frame(&ctx, &scene, &mut r, &mut layer, 3.0 / 60.0, true);
    let sim = layer.simulation().unwrap();
    let after = sim.read_pool(&ctx).unwrap();
    let stream = layer.field().stream().unwrap();
    let cap = stream.capacity();
    let slots: Vec<u32> = regenerated_tiles.iter().map(|&t| stream.slot_of(t).unwrap()).collect();
    // The CPU port over the pool before: the same owners after.
    let mut info = before.info.clone();
    let mut free = vec![0u32; info.len()];
    let mut counters = sward::sim::gpu_types::PoolCounters {
        free_count: before.counters.free_count,
        ..Default::default()
    };
    let p = sward::sim::release::ReleaseParams {
        tile_capacity: cap,
        pool_capacity: info.len() as u32,
        _pad: [0; 2],
    };
    let mask = sward::sim::release::cpu::mask(&slots, (stream.slots() as usize).div_ceil(32));
    sward::sim::release::cpu::release(&p, &mask, &mut info, &mut free, &mut counters);
    let owners = |v: &[sward::sim::gpu_types::SlotInfo]| v.iter().map(|s| s.clump).collect::<Vec<_>>();
    assert_eq!(
        owners(&after.info),
        owners(&info),
        "the GPU releases what the CPU port does"
    );
    assert_eq!(after.counters.free_count, counters.free_count);
    for s in &after.info {
        if s.clump != NO_SLOT {
            assert!(
                !slots.contains(&(s.clump / cap)),
                "no slot is owned inside a regenerated tile"
            );
        }
    }
    let still = after.info.iter().filter(|s| s.clump != NO_SLOT).count();
    assert_eq!(
        still as i32 + after.counters.free_count,
        after.info.len() as i32,
        "every pool slot is held or free: none leaked"
    );
}

#[test]
fn a_keep_out_box_has_no_clump_inside_from_the_scene_and_at_run_time() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("edits keep out");
    let mut scene = hills(seed);
    scene.maps = sward::LayoutMaps::uniform((48, 48), 1.0, Vec3::Y, 0.5);
    let c = at(&scene, 8.0, 15.0);
    let boxed = KeepOut::Box {
        center: Vec3::new(c.x, scene.terrain.height(c), c.y),
        half_extents: Vec3::new(2.0, 1.5, 1.2),
        yaw: 0.6,
    };
    scene.keep_out.push(boxed.clone());
    scene.apply_keep_out(1.0 / 12f32.sqrt()).unwrap();
    let (pa, pb) = (at(&scene, 16.0, 6.0), at(&scene, 20.0, 8.0));
    let capsule = KeepOut::Capsule {
        a: Vec3::new(pa.x, scene.terrain.height(pa), pa.y),
        b: Vec3::new(pb.x, scene.terrain.height(pb), pb.y),
        radius: 1.0,
    };
    let (mut r, mut layer) = editable(&ctx, seed, &scene);
    layer.edit(&Edit::Erase(EditShape::Volume(capsule.clone()))).unwrap();
    frame(&ctx, &scene, &mut r, &mut layer, 0.0, true);
    let clumps = layer.field().read_clumps(&ctx).unwrap();
    let field = layer.field();
    let live: Vec<&Clump> = field
        .octree
        .leaves()
        .flat_map(|l| &clumps[l.clumps.start as usize..l.clumps.end as usize])
        .collect();
    // Boxes and capsules are grown by a root's reach from its texel: no
    // root lies inside them.
    let lifted = |c: &Clump| c.root() + Vec3::Y * sward::scene::keep_out::TEST_HEIGHT;
    for c in &live {
        assert!(!boxed.contains(lifted(c)), "clump at {} inside the box", c.root());
        assert!(!capsule.contains(lifted(c)), "clump at {} inside the capsule", c.root());
    }
    // Grass grows right around them.
    let around = live
        .iter()
        .filter(|c| Vec2::new(c.root().x, c.root().z).distance(c_xz(&boxed)) < 4.0)
        .count();
    assert!(around > 10, "grass grows around the box ({around})");
    let q = layer.grass_at(c, 0.6).unwrap();
    assert_eq!(q.density, 0.0, "the query sees no grass in the box: {q:?}");
}

fn c_xz(k: &KeepOut) -> Vec2 {
    let c = k.bounds().center();
    Vec2::new(c.x, c.z)
}

#[test]
fn edits_saved_as_pngs_load_back_with_the_scene_bit_for_bit() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("edits save");
    let dir = std::env::temp_dir().join(format!("sward-edits-{seed}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let toml = dir.join("meadow.toml");
    std::fs::write(
        &toml,
        "[terrain]\nsize = 24.0\nseed = 3\n[grass]\ndensity = 10.0\ntile_size = 3.0\neditable = true\n",
    )
    .unwrap();
    let loaded = sward::scene::file::load(&toml).unwrap();
    let scene = loaded.scene;
    assert!(loaded.field.editable, "[grass] editable reaches the field");
    let textures = sward::render::GrassImages::procedural(32, 2, seed)
        .unwrap()
        .upload(&ctx);
    let field = Field::generate(&ctx, &scene, &loaded.field, textures.layers).unwrap();
    let rc = sward::RendererConfig {
        width: 64,
        height: 36,
        msaa: 1,
    };
    let (mut r, mut layer) = common::host(&ctx, &scene, field, textures, rc, common::no_sim());
    layer
        .edit(&Edit::Mow {
            shape: EditShape::Circle {
                center: at(&scene, 5.0, 5.0),
                radius: 3.0,
            },
            height: 0.1,
        })
        .unwrap();
    layer
        .edit(&Edit::Paint {
            center: at(&scene, 15.0, 12.0),
            radius: 4.0,
            strength: -0.7,
        })
        .unwrap();
    layer
        .edit(&Edit::Erase(EditShape::Rect {
            min: at(&scene, 2.0, 18.0),
            max: at(&scene, 9.0, 20.0),
        }))
        .unwrap();
    frame(&ctx, &scene, &mut r, &mut layer, 0.0, true);
    let edited = by_tile(&ctx, layer.field());
    layer.save_edits(&sward::scene::file::edits_dir(&toml)).unwrap();

    // The scene file again: its .edits folder is read, and the field is the edited one.
    let again = sward::scene::file::load(&toml).unwrap();
    assert_eq!(&again.scene.maps.edits.resolution(), &scene.maps.resolution);
    let textures = sward::render::GrassImages::procedural(32, 2, seed)
        .unwrap()
        .upload(&ctx);
    let field = Field::generate(&ctx, &again.scene, &again.field, textures.layers).unwrap();
    assert!(by_tile(&ctx, &field) == edited, "the saved edits give the same clumps");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_whole_field_answers_queries_and_refuses_edits_clearly() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("edits whole field");
    let mut scene = hills(seed);
    scene.maps = sward::LayoutMaps::uniform((48, 48), 1.0, Vec3::Y, 0.5);
    let config = FieldConfig {
        density: 12.0,
        tile_size: 3.0,
        seed,
        ..Default::default()
    };
    let textures = sward::render::GrassImages::procedural(32, 2, seed)
        .unwrap()
        .upload(&ctx);
    let field = Field::generate(&ctx, &scene, &config, textures.layers).unwrap();
    assert!(!field.is_editable());
    let rc = sward::RendererConfig {
        width: 64,
        height: 36,
        msaa: 1,
    };
    let lc = sward::LayerConfig {
        shadows: None,
        ..Default::default()
    };
    let (mut r, mut layer) = common::host(&ctx, &scene, field, textures, rc, lc);
    let p = at(&scene, 12.0, 12.0);
    trample(&ctx, &scene, (&mut r, &mut layer), p, 0.8);
    frame(&ctx, &scene, &mut r, &mut layer, 3.0 / 60.0, true);
    let near = layer.grass_at(p, 0.5).unwrap();
    let far = layer.grass_at(at(&scene, 2.0, 2.0), 0.5).unwrap();
    assert!(near.deformed > 0.0, "{near:?}");
    assert_eq!(far.deformed, 0.0, "{far:?}");
    // Full extent everywhere: 12 clumps/m², the mean height of the maps.
    assert!((near.density - 12.0).abs() < 1e-3, "{near:?}");
    assert!((far.standing_height - 0.45).abs() < 1e-3, "{far:?}");
    assert!(layer.grass_at(p, f32::NAN).is_err());
    let e = layer
        .edit(&Edit::Erase(EditShape::Circle { center: p, radius: 1.0 }))
        .unwrap_err()
        .to_string();
    assert!(e.contains("not editable") && e.contains("FieldConfig::editable"), "{e}");
}

#[test]
fn a_streamed_field_takes_edits_now_where_resident_and_later_where_not() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("edits streamed");
    let terrain = Terrain::rolling_hills(Vec2::splat(400.0), 6.0, 129, seed).unwrap();
    let scene = common::scene_with(terrain, common::random_maps(seed, 64));
    let config = FieldConfig {
        density: 8.0,
        seed,
        stream: Some(sward::field::stream::StreamConfig {
            radius: 20.0,
            prefetch: 4.0,
            prefetch_per_frame: 16,
            slots: 0,
        }),
        ..Default::default()
    };
    let mut field = Field::generate(&ctx, &scene, &config, 4).unwrap();
    let run = |field: &mut Field| {
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        field.record_stream(&mut enc, &mut sward::gpu::GpuTimer::inert());
        ctx.queue.submit([enc.finish()]);
        ctx.wait_idle().unwrap();
    };
    let near = at(&scene, 100.0, 100.0);
    let far = at(&scene, 300.0, 300.0);
    field
        .stream_to(&ctx, Vec3::new(near.x, 0.0, near.y), |_| SlotUse::Idle)
        .unwrap();
    run(&mut field);
    // A mow where the eye is and an erase where no tile is resident yet
    // (the maps' texels are 6.25 m: rectangles well over a tile).
    let around = |c: Vec2| EditShape::Rect {
        min: c - 12.0,
        max: c + 12.0,
    };
    let mow = Edit::Mow {
        shape: around(near),
        height: 0.05,
    };
    let now = field.apply_edit(&ctx.queue, &mow).unwrap();
    assert!(!now.is_empty(), "the mow regenerates resident tiles");
    let erase = Edit::Erase(around(far));
    assert!(
        field.apply_edit(&ctx.queue, &erase).unwrap().is_empty(),
        "nothing is resident there yet"
    );
    run(&mut field);
    let check = |field: &Field, p: Vec2| -> Vec<Clump> {
        let t = tile_of(field, p);
        let slot = field.stream().unwrap().slot_of(t).expect("the tile is resident");
        let leaf = &field.octree.nodes[slot as usize + 1];
        let clumps = field.read_clumps(&ctx).unwrap();
        let gpu = clumps[leaf.clumps.start as usize..leaf.clumps.end as usize].to_vec();
        let maps = field.layout_maps().unwrap();
        let cpu_clumps = cpu::generate(&field.params, &scene.terrain, maps, &[t]).1;
        common::assert_matches_cpu(&gpu, &cpu_clumps, &format!("tile {t} at {p}"));
        gpu
    };
    let mowed = check(&field, near);
    assert!(
        !mowed.is_empty() && mowed.iter().all(|c| c.size().y <= 0.05 + 1e-3),
        "the resident tile is mowed now"
    );
    field
        .stream_to(&ctx, Vec3::new(far.x, 0.0, far.y), |_| SlotUse::Idle)
        .unwrap();
    run(&mut field);
    let erased = check(&field, far);
    assert!(
        erased.is_empty(),
        "the tile streamed in later is erased ({} clumps)",
        erased.len()
    );
}

#[test]
fn erased_grass_leaves_soil_in_the_demo_ground_and_undo_brings_the_floor_back() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("edits ground colour");
    let mut scene = hills(seed);
    scene.maps = sward::LayoutMaps::uniform((48, 48), 1.0, Vec3::Y, 0.3);
    let (mut r, mut layer) = editable(&ctx, seed, &scene);
    let centre = at(&scene, 12.0, 12.0);
    let ground = Vec3::new(centre.x, scene.terrain.height(centre), centre.y);
    let camera = sward::Camera::look_at(ground + Vec3::new(0.0, 6.0, 0.01), ground);
    let options = sward::FrameOptions {
        pause_simulation: true,
        ..Default::default()
    };
    // Mean red minus green of the frame's middle 16x8 pixels (0..=255).
    let red_over_green = |r: &mut Renderer, layer: &mut GrassLayer| {
        common::render(&ctx, &scene, r, layer, &camera, 0.0, options);
        let rgba = r.read_rgba(&ctx).unwrap();
        let mut sum = 0.0;
        for y in 14..22 {
            for x in 24..40 {
                let p = &rgba[(y * 64 + x) * 4..][..3];
                sum += p[0] as f32 - p[1] as f32;
            }
        }
        sum / 128.0
    };
    let grown = red_over_green(&mut r, &mut layer);
    assert!(grown < 0.0, "grass and its floor are green: red - green = {grown}");
    let erase = Edit::Erase(EditShape::Circle {
        center: centre,
        radius: 3.0,
    });
    assert!(layer.edit(&erase).unwrap() > 0);
    let erased = red_over_green(&mut r, &mut layer);
    assert!(erased > 3.0, "erased grass leaves brown soil: red - green = {erased}");
    layer.undo_edit().unwrap().unwrap();
    let back = red_over_green(&mut r, &mut layer);
    assert!(back < 0.0, "undo brings grass and floor back: red - green = {back}");
}
