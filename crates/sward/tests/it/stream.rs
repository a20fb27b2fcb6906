//! Streaming open worlds (issue 17): tiles generated around the eye into
//! recycled slots, identical each time, kept while trampled, never missing.

use crate::common;
use glam::{Vec2, Vec3};
use sward::field::generate::{cpu, GenParams};
use sward::field::stream::StreamConfig;
use sward::field::SlotUse;
use sward::gpu::GpuTimer;
use sward::{Clump, Field, FieldConfig, GpuContext, Scene, Terrain};

fn stream_config(radius: f32) -> StreamConfig {
    StreamConfig {
        radius,
        prefetch: 8.0,
        prefetch_per_frame: 16,
        slots: 0,
    }
}

/// A streamed field over hilly ground of `size` metres with random maps.
fn streamed(ctx: &GpuContext, seed: u32, size: f32, radius: f32) -> (Scene, Field) {
    let terrain = Terrain::rolling_hills(Vec2::splat(size), 6.0, 129, seed).unwrap();
    let scene = common::scene_with(terrain, common::random_maps(seed, 64));
    let config = FieldConfig {
        density: 8.0,
        seed,
        stream: Some(stream_config(radius)),
        ..Default::default()
    };
    let field = Field::generate(ctx, &scene, &config, 4).unwrap();
    (scene, field)
}

/// Streams to `eye` with nothing busy and runs the generation.
fn stream_to(ctx: &GpuContext, field: &mut Field, eye: Vec3) -> Vec<u32> {
    let changed = field.stream_to(ctx, eye, |_| SlotUse::Idle).unwrap();
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    field.record_stream(&mut enc, &mut GpuTimer::inert());
    ctx.queue.submit([enc.finish()]);
    ctx.wait_idle().unwrap();
    changed
}

/// The clumps of the slot holding `tile`.
fn tile_clumps(field: &Field, clumps: &[Clump], tile: u32) -> Vec<Clump> {
    let slot = field.stream().unwrap().slot_of(tile).expect("tile resident");
    let leaf = &field.octree.nodes[slot as usize + 1];
    clumps[leaf.clumps.start as usize..leaf.clumps.end as usize].to_vec()
}

/// The CPU port's clumps of one tile.
fn cpu_tile(p: &GenParams, scene: &Scene, tile: u32) -> Vec<Clump> {
    cpu::generate(p, &scene.terrain, &scene.maps, &[tile]).1
}

#[test]
fn a_tile_generated_twice_is_byte_identical_and_matches_the_cpu_port() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("stream identical");
    let (scene, mut field) = streamed(&ctx, seed, 400.0, 20.0);
    let a = Vec3::new(60.0, 0.0, 70.0);
    let first = stream_to(&ctx, &mut field, a);
    assert!(!first.is_empty());
    let stream = field.stream().unwrap();
    let near = stream.tiles_near(Vec2::new(a.x, a.z), 20.0);
    let clumps = field.read_clumps(&ctx).unwrap();
    let mut before = Vec::new();
    for &t in &near {
        let got = tile_clumps(&field, &clumps, t);
        common::assert_matches_cpu(&got, &cpu_tile(&field.params, &scene, t), &format!("tile {t}"));
        before.push((t, field.stream().unwrap().slot_of(t).unwrap(), got));
    }
    assert!(
        before.iter().map(|b| b.2.len()).sum::<usize>() > 100,
        "enough clumps to compare"
    );

    // Far away: the tiles leave (nothing is busy), other tiles take slots.
    stream_to(&ctx, &mut field, Vec3::new(-150.0, 0.0, -140.0));
    assert!(near.iter().all(|&t| field.stream().unwrap().slot_of(t).is_none()));
    // Back: generated again, mostly into other slots, byte for byte the same.
    stream_to(&ctx, &mut field, a);
    let clumps = field.read_clumps(&ctx).unwrap();
    let mut moved = 0;
    for (t, slot, old) in &before {
        let again = tile_clumps(&field, &clumps, *t);
        assert!(
            bytemuck::cast_slice::<Clump, u8>(&again) == bytemuck::cast_slice::<Clump, u8>(old),
            "tile {t} generated again differs"
        );
        moved += (field.stream().unwrap().slot_of(*t) != Some(*slot)) as usize;
    }
    assert!(moved > 0, "some tile came back in another slot");
}

#[test]
fn flying_over_a_large_world_never_leaves_a_hole() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("stream flight");
    let radius = 24.0;
    let (scene, mut field) = streamed(&ctx, seed, 2048.0, radius);
    let slots = field.stream().unwrap().slots();
    // 20 m/s at 30 frames a second along a curve over the world.
    let mut generated = 0;
    for frame in 0..240 {
        let t = frame as f32 / 30.0;
        let eye = Vec3::new(200.0 + 20.0 * t, 3.0, 300.0 + 400.0 * (t * 0.05).sin());
        let changed = stream_to(&ctx, &mut field, eye);
        generated += changed.len();
        let stream = field.stream().unwrap();
        for tile in stream.tiles_near(Vec2::new(eye.x, eye.z), radius) {
            let slot = stream
                .slot_of(tile)
                .unwrap_or_else(|| panic!("frame {frame}: tile {tile} not resident"));
            let leaf = &field.octree.nodes[slot as usize + 1];
            assert_eq!(field.octree.tile_order[slot as usize], tile);
            let want = cpu::tile_clump_count(&field.params, &scene.maps.packed(), tile);
            assert_eq!(leaf.clumps.len() as u32, want, "frame {frame}: tile {tile}'s range");
        }
        assert!(stream.resident_tiles() as u32 <= slots);
        if frame % 60 == 59 {
            // What the GPU wrote is what the CPU port makes, for a random resident tile.
            let clumps = field.read_clumps(&ctx).unwrap();
            let near = stream.tiles_near(Vec2::new(eye.x, eye.z), radius);
            let t = near[(sward::field::generate::pcg(seed + frame) as usize) % near.len()];
            let got = tile_clumps(&field, &clumps, t);
            common::assert_matches_cpu(
                &got,
                &cpu_tile(&field.params, &scene, t),
                &format!("frame {frame}, tile {t}"),
            );
        }
    }
    assert!(generated > 200, "the flight streamed tiles in ({generated})");
    // The pool did not grow with the world: the clump buffer is the pool's.
    let s = field.stream().unwrap();
    assert_eq!(field.clumps.size(), s.slots() as u64 * s.capacity() as u64 * 32);
}

#[test]
fn a_pool_too_small_for_the_ring_asks_for_a_larger_one() {
    let Some(ctx) = common::gpu() else { return };
    let terrain = Terrain::flat(Vec2::splat(1000.0)).unwrap();
    let scene = common::scene_with(terrain, sward::LayoutMaps::uniform((8, 8), 1.0, Vec3::Y, 0.5));
    let config = FieldConfig {
        stream: Some(StreamConfig {
            slots: 40,
            ..stream_config(30.0)
        }),
        ..Default::default()
    };
    let err = Field::generate(&ctx, &scene, &config, 4)
        .err()
        .expect("40 slots cannot hold a 30 m disc");
    let msg = err.to_string();
    assert!(msg.contains("40 slots") && msg.contains("use at least"), "{msg}");

    // Enough for the disc, but not once tiles are kept while they recover.
    let need = StreamConfig::tiles_within(30.0, Vec2::splat(4.0));
    let config = FieldConfig {
        stream: Some(StreamConfig {
            slots: need,
            prefetch: 0.0,
            ..stream_config(30.0)
        }),
        ..Default::default()
    };
    let mut field = Field::generate(&ctx, &scene, &config, 4).unwrap();
    field
        .stream_to(&ctx, Vec3::new(100.0, 0.0, 100.0), |_| SlotUse::Busy)
        .unwrap();
    let resident = field.stream().unwrap().resident_tiles();
    assert_eq!(field.stream().unwrap().shortfall().missing, 0);
    // Far off with every tile busy: the free slots take the nearest tiles,
    // the rest are missing, and the shortfall asks for a larger pool.
    let far = Vec3::new(-300.0, 0.0, -300.0);
    field.stream_to(&ctx, far, |_| SlotUse::Busy).unwrap();
    let s = field.stream().unwrap();
    let short = s.shortfall();
    assert_eq!(short.kept as usize, resident, "the busy tiles stay");
    assert_eq!(s.resident_tiles(), need as usize, "every slot in use");
    assert!(short.missing > 0 && short.missing < short.needed, "{short:?}");
    let near = s.tiles_near(Vec2::new(far.x, far.z), 30.0);
    let (held, left): (Vec<u32>, Vec<u32>) = near.iter().partition(|&&t| s.slot_of(t).is_some());
    assert_eq!(left.len() as u32, short.missing);
    assert_eq!(
        held.len() as u32,
        need - resident as u32,
        "the free slots took the nearest tiles"
    );
    assert!(near.iter().position(|t| left.contains(t)) > near.iter().rposition(|t| held.contains(t)));
    let msg = short.error(s.slots(), 30.0).unwrap().to_string();
    assert!(
        msg.contains(&format!("pool of {need} slots")) && msg.contains("kept") && msg.contains("use at least"),
        "{msg}"
    );
    // Once idle, the old tiles make room.
    field.stream_to(&ctx, far, |_| SlotUse::Idle).unwrap();
    let s = field.stream().unwrap();
    assert_eq!(s.shortfall().missing, 0);
    assert!(near.iter().all(|&t| s.slot_of(t).is_some()));

    // A pool of exactly the disc's worst case: the ring ahead gives its
    // idle tiles back whenever the disc needs their slots.
    let config = FieldConfig {
        stream: Some(StreamConfig {
            slots: need,
            prefetch: 12.0,
            ..stream_config(30.0)
        }),
        ..Default::default()
    };
    let mut field = Field::generate(&ctx, &scene, &config, 4).unwrap();
    for frame in 0..120 {
        let eye = Vec3::new(-200.0 + 1.5 * frame as f32, 0.0, 40.0 * (frame as f32 * 0.05).sin());
        field.stream_to(&ctx, eye, |_| SlotUse::Idle).unwrap();
        let s = field.stream().unwrap();
        assert_eq!(s.shortfall().missing, 0, "frame {frame}");
        assert!(s
            .tiles_near(Vec2::new(eye.x, eye.z), 30.0)
            .iter()
            .all(|&t| s.slot_of(t).is_some()));
    }
    // Bad configuration values name themselves.
    for (bad, name) in [
        (
            StreamConfig {
                radius: f32::NAN,
                ..Default::default()
            },
            "stream radius",
        ),
        (
            StreamConfig {
                prefetch: -1.0,
                ..Default::default()
            },
            "stream prefetch",
        ),
        (
            StreamConfig {
                slots: 70_000,
                ..Default::default()
            },
            "stream slots",
        ),
        // Far more tiles than any pool: refused at once, not counted tile by tile.
        (
            StreamConfig {
                radius: 90_000.0,
                ..Default::default()
            },
            "65535 slots",
        ),
    ] {
        let c = FieldConfig {
            stream: Some(bad),
            ..Default::default()
        };
        let msg = Field::generate(&ctx, &scene, &c, 4).err().unwrap().to_string();
        assert!(msg.contains(name), "{msg}");
    }
}

#[test]
fn a_trampled_tile_left_and_reentered_within_its_recover_time_is_still_trampled() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("stream trampled");
    let terrain = Terrain::flat(Vec2::splat(512.0)).unwrap();
    let scene = common::scene_with(terrain, sward::LayoutMaps::uniform((8, 8), 1.0, Vec3::Y, 0.3));
    let field_config = FieldConfig {
        density: 10.0,
        seed,
        stream: Some(stream_config(16.0)),
        ..Default::default()
    };
    let textures = sward::render::GrassImages::procedural(32, 2, seed)
        .unwrap()
        .upload(&ctx);
    let field = Field::generate(&ctx, &scene, &field_config, textures.layers).unwrap();
    let rc = sward::RendererConfig {
        width: 64,
        height: 36,
        msaa: 1,
    };
    // The paper's recovery in the pool's slots (lasting trails leave with
    // their tile instead: `trails_leave_with_an_evicted_tile_and_come_back`).
    let lc = sward::LayerConfig {
        shadows: None,
        sim: Some(sward::SimConfig {
            lasting_trails: false,
            ..Default::default()
        }),
        ..Default::default()
    };
    let (mut r, mut layer) = common::host(&ctx, &scene, field, textures, rc, lc);
    let ball = layer
        .add_collider(sward::base::collider::ColliderMesh::sphere(0.6, 16).unwrap())
        .unwrap();
    let p = Vec3::new(102.0, 0.3, 102.0);
    layer.set_transform(ball, glam::Mat4::from_translation(p)).unwrap();
    let mut time = 0.0;
    let mut frame = |layer: &mut sward::GrassLayer, r: &mut sward::Renderer, eye: Vec3, dt: f32| {
        time += dt;
        let camera = sward::Camera::look_at(eye, eye + Vec3::new(0.0, -0.3, -1.0));
        r.render_frame(&ctx, &scene, layer, &camera, time, dt, Default::default())
            .unwrap();
        layer.wait_for_stats().unwrap().1
    };
    let near = Vec3::new(102.0, 2.0, 108.0);
    for _ in 0..4 {
        frame(&mut layer, &mut r, near, 1.0 / 30.0);
    }
    let tile = |layer: &sward::GrassLayer| {
        let g = &layer.field().tiles;
        let t = ((Vec2::new(p.x, p.z) - g.origin) / g.tile_size).floor().as_uvec2();
        t.y * g.count.x + t.x
    };
    let t = tile(&layer);
    // Deformed: a refined mesh, or a lasting trail still bending the card.
    let deformed = |layer: &sward::GrassLayer| {
        let field = layer.field();
        let clumps = field.read_clumps(&ctx).unwrap();
        let trails = field.read_trails(&ctx).unwrap();
        let sim = layer.simulation().unwrap();
        let (clock, duration) = (sim.clock() as f32, sim.config().recover_duration);
        let slot = field.stream().unwrap().slot_of(t)?;
        let leaf = &field.octree.nodes[slot as usize + 1];
        let range = leaf.clumps.start as usize..leaf.clumps.end as usize;
        Some((
            slot,
            clumps[range.clone()]
                .iter()
                .zip(&trails[range])
                .filter(|(c, t)| c.slot != sward::field::clump::NO_SLOT || t.weight(clock, duration) > 0.0)
                .count(),
        ))
    };
    let (slot, trampled) = deformed(&layer).expect("the ball's tile is resident");
    assert!(trampled > 0, "the ball deformed clumps of its tile");
    // An untouched tile as near: it will leave, the trampled one stays.
    let untouched = t + 3;
    assert!(layer.field().stream().unwrap().slot_of(untouched).is_some());

    // The ball lifts away and the camera flies 300 m off, well within the
    // recover time (10 s).
    layer
        .set_transform(ball, glam::Mat4::from_translation(Vec3::new(-150.0, 50.0, -150.0)))
        .unwrap();
    let far = Vec3::new(-150.0, 2.0, -140.0);
    for _ in 0..6 {
        let stats = frame(&mut layer, &mut r, far, 0.2);
        assert!(stats.total_tiles > 0);
    }
    let stream = layer.field().stream().unwrap();
    assert!(stream.slot_of(untouched).is_none(), "an idle tile out of range leaves");
    let (kept, still) = deformed(&layer).expect("the trampled tile is kept while it recovers");
    assert_eq!(kept, slot, "it keeps its slot");
    assert!(still > 0, "and its deformation");

    // Back within the recover time: the same clumps, still trampled.
    frame(&mut layer, &mut r, near, 0.2);
    let (back, again) = deformed(&layer).unwrap();
    assert_eq!(back, slot);
    assert!(again > 0, "still trampled on return");

    // Away for longer than the recover time, in steps of 4 s (the recover
    // window of 10.6 s closes between two steps): the last step the tile
    // recovers in frees every pool slot, and the frame after it leaves.
    let mut last = None;
    for _ in 0..5 {
        last = Some(frame(&mut layer, &mut r, far, 4.0));
    }
    assert!(
        deformed(&layer).is_none(),
        "a recovered tile out of range leaves its slot"
    );
    let sim = last.unwrap().sim.unwrap();
    assert_eq!(sim.deformed, 0, "no refined mesh is left behind: {sim:?}");
}

/// The trail words of the resident tile `t` (`None`: not resident), with
/// the pool slot of each clump.
fn tile_trails(ctx: &GpuContext, layer: &sward::GrassLayer, t: u32) -> Option<Vec<(sward::field::trail::Trail, u32)>> {
    let field = layer.field();
    let slot = field.stream().unwrap().slot_of(t)?;
    let leaf = &field.octree.nodes[slot as usize + 1];
    let range = leaf.clumps.start as usize..leaf.clumps.end as usize;
    let trails = field.read_trails(ctx).unwrap();
    let clumps = field.read_clumps(ctx).unwrap();
    Some(
        trails[range.clone()]
            .iter()
            .copied()
            .zip(clumps[range].iter().map(|c| c.slot))
            .collect(),
    )
}

#[test]
fn trails_leave_with_an_evicted_tile_and_come_back() {
    // 1,024 balls walk across a 1 km streamed world for three simulated
    // minutes with an hour's recover time. The camera watches the first
    // trail being made, flies 400 m off along the crowd, and comes back.
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("stream trails archived");
    let terrain = Terrain::flat(Vec2::splat(1024.0)).unwrap();
    let scene = common::scene_with(terrain, sward::LayoutMaps::uniform((8, 8), 1.0, Vec3::Y, 0.3));
    let field_config = FieldConfig {
        density: 3.0,
        seed,
        stream: Some(stream_config(20.0)),
        ..Default::default()
    };
    let textures = sward::render::GrassImages::procedural(32, 2, seed)
        .unwrap()
        .upload(&ctx);
    let field = Field::generate(&ctx, &scene, &field_config, textures.layers).unwrap();
    let rc = sward::RendererConfig {
        width: 32,
        height: 18,
        msaa: 1,
    };
    let duration = 3600.0;
    let lc = sward::LayerConfig {
        shadows: None,
        sim: Some(sward::SimConfig {
            recover_duration: duration,
            ..Default::default()
        }),
        ..Default::default()
    };
    let (mut r, mut layer) = common::host(&ctx, &scene, field, textures, rc, lc);
    let ball = sward::base::collider::ColliderMesh::sphere(0.5, 12).unwrap();
    let ids: Vec<_> = (0..1024).map(|_| layer.add_collider(ball.clone()).unwrap()).collect();
    // A 32 x 32 grid 32 m apart, walking +x at 1.2 m/s (0.3 m a step).
    let mover = |i: usize, t: f32| {
        Vec3::new(
            -496.0 + 32.0 * (i % 32) as f32 + 1.2 * t,
            0.4,
            -496.0 + 32.0 * (i / 32) as f32,
        )
    };
    let first = 16 * 32 + 16;
    let dt = 0.25;
    let mut t = 0.0f32;
    // The frame at `t` (s); the balls where they are then.
    let frame = |layer: &mut sward::GrassLayer, r: &mut sward::Renderer, eye: Vec3, t: f32| {
        for (i, &id) in ids.iter().enumerate() {
            layer
                .set_transform(id, glam::Mat4::from_translation(mover(i, t)))
                .unwrap();
        }
        let camera = sward::Camera::look_at(eye, eye + Vec3::new(1.0, -0.4, 0.0));
        r.render_frame(&ctx, &scene, layer, &camera, t, dt, Default::default())
            .unwrap();
        let stats = layer.wait_for_stats().unwrap().1;
        assert_eq!(stats.tiles_missing, 0, "at {t} s the pool was short: {stats:?}");
        stats
    };
    let behind = |i: usize, t: f32| mover(i, t) + Vec3::new(-3.0, 1.6, 0.0);
    // 15 s watching the first ball.
    let mut contacts = 0;
    while t < 15.0 {
        t += dt;
        contacts += frame(&mut layer, &mut r, behind(first, t), t).sim.unwrap().contacts;
    }
    assert!(contacts > 0, "the first ball touched no grass");
    let g = layer.field().tiles;
    let tile_of = |p: Vec3| {
        let c = ((Vec2::new(p.x, p.z) - g.origin) / g.tile_size).floor().as_uvec2();
        c.y * g.count.x + c.x
    };
    // The tiles of the trail so far, but for the ball's own.
    let mut trail_tiles: Vec<u32> = (0..14).map(|k| tile_of(mover(first, k as f32))).collect();
    trail_tiles.dedup();
    trail_tiles.retain(|&k| k != tile_of(mover(first, t)));
    let read = |layer: &sward::GrassLayer| -> Option<Vec<_>> {
        trail_tiles
            .iter()
            .map(|&k| tile_trails(&ctx, layer, k))
            .collect::<Option<Vec<_>>>()
            .map(|v| v.concat())
    };
    let before = read(&layer).expect("the trail's tiles are resident");
    let trailed = before.iter().filter(|(w, _)| w.since != 0).count();
    assert!(trailed > 20, "only {trailed} trails behind the ball");

    // Two and a half minutes 400 m away, following the crowd's row there.
    let mut left = false;
    let mut archived = 0;
    while t < 165.0 {
        t += dt;
        frame(&mut layer, &mut r, behind(first + 12 * 32, t), t);
        let stream = layer.field().stream().unwrap();
        left |= trail_tiles.iter().all(|&k| stream.slot_of(k).is_none());
        archived = archived.max(layer.field().trail_archive().unwrap().tiles());
    }
    assert!(left, "the trail's tiles never left the pool");
    assert!(archived > 0, "no evicted tile kept its trails");
    let bytes = layer.field().trail_archive().unwrap().bytes();

    // Back where the first trail was made.
    t += dt;
    frame(&mut layer, &mut r, mover(first, 10.0) + Vec3::new(0.0, 1.6, 0.0), t);
    let after = read(&layer).expect("the trail's tiles streamed back");
    let mut same = 0;
    for ((b, _), (a, slot)) in before.iter().zip(&after).filter(|((b, _), _)| b.since != 0) {
        if a == b {
            same += 1;
        } else {
            // Only a ball of the crowd passing again may change it.
            let newer = f32::from_bits(a.since) > f32::from_bits(b.since);
            assert!(
                newer || *slot != sward::field::clump::NO_SLOT,
                "a trail changed with no contact: {b:?} -> {a:?}"
            );
        }
    }
    eprintln!("{same} of {trailed} trails came back unchanged; {bytes} bytes archived in up to {archived} tiles");
    assert!(
        same * 10 >= trailed * 8,
        "{same} of {trailed} trails came back unchanged ({bytes} bytes archived in {archived} tiles)"
    );
    let sim = layer.simulation().unwrap();
    let clock = sim.clock() as f32;
    // 150 s into an hour: (1 - 150 / 3600)^3 = 0.88 of the bend is left.
    let showing = after.iter().filter(|(w, _)| w.weight(clock, duration) > 0.8).count();
    assert!(
        showing * 10 >= trailed * 8,
        "{showing} of {trailed} trails still bend their cards"
    );
}

#[test]
fn the_detail_patch_lies_on_the_heightfield_and_its_skirt_below_it() {
    let seed = common::fresh_seed("detail patch");
    let t = Terrain::rolling_hills(Vec2::splat(2048.0), 14.0, 1025, seed).unwrap();
    let corner = glam::UVec2::new(pcg_in(seed, 900), pcg_in(seed ^ 5, 900));
    let patch = t.mesh_patch(corner, 64, 64, 3.0, |_| 1.0);
    let (v, idx, (lo, hi)) = (patch.vertices, patch.indices, patch.rect);
    let cell = t.cell_size();
    assert!(
        (hi - lo - cell * 64.0).abs().max_element() < 1e-2,
        "64 quads at the heightfield's spacing"
    );
    assert!(lo.cmpge(t.origin).all() && hi.cmple(t.origin + t.size).all());
    let grid = 65 * 65;
    for (k, p) in v.iter().enumerate() {
        let g = Vec2::new(p.position[0], p.position[2]);
        let ground = t.height(g);
        if k < grid {
            // A sample of the heightfield: exactly its height.
            let s = (g - t.origin) / cell;
            assert!((s - s.round()).abs().max_element() < 1e-3, "vertex {k} off the samples");
            assert!((p.position[1] - ground).abs() < 1e-4);
        } else {
            assert!((ground - p.position[1] - 3.0).abs() < 1e-4, "skirt vertex {k} 3 m down");
        }
    }
    assert_eq!(v.len(), grid + 4 * 64, "one skirt vertex per border vertex");
    assert!(idx.iter().all(|&i| (i as usize) < v.len()));
    assert_eq!(idx.len(), 64 * 64 * 6 + 4 * 64 * 6);
    // Clamped to the terrain: a corner past the far edge still fits.
    let (lo, hi) = t.mesh_patch(glam::UVec2::splat(5000), 64, 64, 3.0, |_| 1.0).rect;
    assert!(hi.cmple(t.origin + t.size + 1e-3).all() && (hi - lo - cell * 64.0).abs().max_element() < 1e-2);
}

#[test]
fn the_detail_patch_rings_meet_without_cracks_at_a_fraction_of_the_triangles() {
    use std::collections::HashMap;
    let seed = common::fresh_seed("detail rings");
    let t = Terrain::rolling_hills(Vec2::splat(2048.0), 14.0, 1025, seed).unwrap();
    let corner = glam::UVec2::new(pcg_in(seed, 700), pcg_in(seed ^ 9, 700));
    let uniform = t.mesh_patch(corner, 256, 256, 3.0, |_| 1.0);
    let rings = t.mesh_patch(corner, 256, 32, 3.0, |_| 1.0);
    assert_eq!(uniform.rect, rings.rect, "the same ground rectangle");
    assert_eq!(
        uniform.fine_indices as usize,
        uniform.indices.len() - 2048 * 3,
        "one ring, then the skirt"
    );
    assert_eq!(rings.fine_indices, 64 * 64 * 6, "the finest ring first");
    // The chunks (frustum culling's units) cover every triangle once, ring
    // by ring, and bound their vertices.
    let mut next = 0;
    for c in &rings.chunks {
        assert_eq!(c.indices.start, next, "chunks in order, without gaps");
        next = c.indices.end;
        assert_eq!(c.ring == 0, c.indices.end <= rings.fine_indices, "{c:?}");
        for &i in &rings.indices[c.indices.start as usize..c.indices.end as usize] {
            let p = Vec3::from(rings.vertices[i as usize].position);
            let inside = p.cmpge(c.bounds.min - 1e-3).all() && p.cmple(c.bounds.max + 1e-3).all();
            assert!(inside, "vertex {i} at {p} outside its chunk {c:?}");
        }
    }
    assert_eq!(next as usize, rings.indices.len(), "the skirt's chunk last");
    assert!(rings.chunks.len() > 8, "{} chunks", rings.chunks.len());
    let (v, idx, uniform) = (rings.vertices, rings.indices, uniform.indices);
    // Rings of 1, 2 and 4 samples' spacing: 20,480 triangles and the skirt's
    // 512, against 131,072 and 2,048.
    assert_eq!(idx.len() / 3, 20_480 + 512);
    assert!(idx.len() * 6 < uniform.len(), "{} against {}", idx.len(), uniform.len());
    // Vertices by ground position (on a 2 m grid) and whether of the
    // skirt (the last vertices, one per border vertex of the outer ring).
    type Key = (i64, i64, bool);
    let mut height: HashMap<Key, f32> = HashMap::new();
    let skirt_from = v.len() - 4 * 64;
    let key = |i: u32| {
        let p = Vec3::from(v[i as usize].position);
        (
            (p.x * 100.0).round() as i64,
            (p.z * 100.0).round() as i64,
            i as usize >= skirt_from,
        )
    };
    let mut uses: HashMap<(Key, Key), u32> = HashMap::new();
    for tri in idx.chunks_exact(3) {
        for k in 0..3 {
            let (a, b) = (key(tri[k]), key(tri[(k + 1) % 3]));
            for (q, i) in [(a, tri[k]), (b, tri[(k + 1) % 3])] {
                let y = v[i as usize].position[1];
                let was = *height.entry(q).or_insert(y);
                assert!((was - y).abs() < 1e-4, "two heights at {q:?}");
            }
            *uses.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    let single = |a: Key, b: Key| uses.get(&(a.min(b), a.max(b))) == Some(&1);
    let mid = |a: Key, b: Key| ((a.0 + b.0) / 2, (a.1 + b.1) / 2, a.2);
    let reflect = |p: Key, q: Key| (2 * q.0 - p.0, 2 * q.1 - p.1, p.2);
    // An edge of a coarser ring whose halves are the finer ring's edges.
    let coarse = |a: Key, b: Key| single(a, mid(a, b)) && single(mid(a, b), b);
    let mut t_junctions = 0;
    for (&(a, b), &n) in &uses {
        assert!(n <= 2, "an edge of {n} triangles");
        if n == 2 || (a.2 && b.2) {
            continue; // inside the mesh, or the skirt's lower rim
        }
        let half = coarse(a, reflect(a, b)) || coarse(reflect(b, a), b);
        assert!(coarse(a, b) || half, "an open edge at {a:?}-{b:?}: a crack");
        if coarse(a, b) {
            // The finer ring's sample on the coarser ring's edge.
            let m = height[&mid(a, b)];
            assert!(
                (m - (height[&a] + height[&b]) * 0.5).abs() < 1e-4,
                "a step at {:?}",
                mid(a, b)
            );
            t_junctions += 1;
        }
    }
    // Two rings' borders, 32 coarse edges a side each.
    assert_eq!(t_junctions, 4 * (32 + 32));
}

fn pcg_in(seed: u32, n: u32) -> u32 {
    sward::field::generate::pcg(seed) % n
}
