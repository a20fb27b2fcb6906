//! The collision system (§5): cube maps, the collision and recover passes
//! against their CPU ports, and correctness beyond agreement.

use crate::common;
use glam::{Quat, Vec2, Vec3};
use std::collections::HashMap;
use sward::base::collider::{ColliderMesh, RigidTransform};
use sward::field::clump::NO_SLOT;
use sward::field::trail::{unpack_dir, Trail};
use sward::sim::cpu::{self, CpuCollider, RefinedMesh};
use sward::sim::cubemap::{self, EMPTY_TEXEL};
use sward::sim::{ColliderId, ColliderModel, RecoverMode};
use sward::{Clump, Field, FieldConfig, GpuContext, LayoutMaps, Scene, SimConfig, Simulation, Terrain, Wind};

/// Flat 12 m meadow, dense, with the given wind strength.
pub(crate) fn meadow(ctx: &GpuContext, seed: u32, wind: f32) -> (Scene, Field) {
    meadow_on(ctx, seed, wind, Terrain::flat(Vec2::splat(12.0)).unwrap())
}

/// A dense meadow over `terrain`, with the given wind strength.
pub(crate) fn meadow_on(ctx: &GpuContext, seed: u32, wind: f32, terrain: Terrain) -> (Scene, Field) {
    let mut scene = common::scene_with(terrain, LayoutMaps::uniform((16, 16), 1.0, Vec3::Y, 0.5));
    scene.wind.strength = wind;
    let config = FieldConfig {
        density: 24.0,
        tile_size: 2.0,
        seed,
        ..Default::default()
    };
    let field = Field::generate(ctx, &scene, &config, 4).unwrap();
    (scene, field)
}

pub(crate) fn sim_with(
    ctx: &GpuContext,
    field: &Field,
    config: SimConfig,
    shapes: Vec<(ColliderMesh, RigidTransform)>,
) -> (Simulation, Vec<ColliderId>) {
    let mut sim = Simulation::new(ctx, field, config).unwrap();
    let ids = shapes
        .into_iter()
        .map(|(m, t)| {
            let id = sim.add_collider(ctx, m).unwrap();
            sim.set_transform(id, t).unwrap();
            id
        })
        .collect();
    (sim, ids)
}

/// A simulation of colliders of `meshes` 50 m above the grass, stepped
/// once: their cube maps and volumes are made, no clump is touched.
fn stepped_above_the_grass(
    ctx: &GpuContext,
    field: &Field,
    config: SimConfig,
    meshes: &[ColliderMesh],
) -> (Simulation, Vec<ColliderId>) {
    let shapes = meshes
        .iter()
        .map(|m| (m.clone(), RigidTransform::at(Vec3::new(0.0, 50.0, 0.0))))
        .collect();
    let (mut sim, ids) = sim_with(ctx, field, config, shapes);
    sim.step(ctx, field, &Wind::default(), 0.0, 1.0 / 60.0).unwrap();
    (sim, ids)
}

#[test]
fn distance_volumes_match_the_cpu_bake_and_the_shapes() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("distance volumes");
    let mut r = common::random_stream(seed);
    let (_, field) = meadow(&ctx, 1, 0.0);
    let radius = 0.3 + 0.4 * r();
    let meshes = [
        ColliderMesh::sphere(radius, 12).unwrap(),
        ColliderMesh::cuboid(Vec3::new(0.3 + 0.3 * r(), 0.2 + 0.2 * r(), 0.3 + 0.3 * r())).unwrap(),
        ColliderMesh::torus(0.5 + 0.3 * r(), 0.15 + 0.1 * r(), 12).unwrap(),
    ];
    let res = 16;
    // Two slots of finer volumes: the sphere and the box get one (voxels
    // of about 3.5 cm, at most 32 a side), the torus, third, the coarse 16.
    let config = SimConfig {
        volume_resolution: res,
        fine_volume_resolution: 32,
        max_fine_shapes: 2,
        ..Default::default()
    };
    let (sim, ids) = stepped_above_the_grass(&ctx, &field, config, &meshes);
    for (k, (mesh, id)) in meshes.iter().zip(ids).enumerate() {
        let gpu = sim.read_volume(&ctx, id).unwrap();
        let half = mesh.bounding_cube().1;
        let wanted = sward::sim::volume::shape_resolution(half, res, 32);
        let expected = if k < 2 { wanted } else { res };
        assert!(
            wanted > res,
            "shape {k} wants a finer volume (the torus finds no slot left)"
        );
        assert_eq!(gpu.resolution, expected, "shape {k}'s voxels per side");
        let res = gpu.resolution;
        let cpu = sward::sim::volume::cpu::bake(mesh, res);
        assert_eq!(
            (gpu.center, gpu.half),
            (cpu.center, cpu.half),
            "shape {k}: the volume's cube"
        );
        let far = gpu
            .voxels
            .iter()
            .zip(&cpu.voxels)
            .filter(|(g, c)| (*g - *c).abs() > 1e-4 && c.abs() > 1e-3)
            .count();
        assert_eq!(far, 0, "shape {k}: {far} voxels differ from the CPU bake");
        // Inside is negative: the volume's middle voxels of the sphere and
        // the box, the corners of all three outside.
        let at = |x: u32, y: u32, z: u32| gpu.voxels[((z * res + y) * res + x) as usize];
        if k < 2 {
            assert!(at(res / 2, res / 2, res / 2) < 0.0, "shape {k}: inside at the centre");
        } else {
            assert!(at(res / 2, res / 2, res / 2) > 0.0, "the torus's hole is outside");
        }
        assert!(at(0, 0, 0) > 0.0 && at(res - 1, res - 1, res - 1) > 0.0);
    }
    // The sphere's voxels: the distance to a sphere, less at most how far
    // the mesh, which holds the sphere, reaches past it.
    let v = sward::sim::volume::cpu::bake(&meshes[0], res);
    let reach = meshes[0].positions.iter().map(|p| p.length()).fold(0.0, f32::max) - radius;
    assert!(
        reach > 0.0 && reach < 0.05 * radius,
        "the mesh reaches {reach} m past the sphere"
    );
    for z in 0..res {
        for y in 0..res {
            for x in 0..res {
                let p = sward::sim::volume::voxel_centre(glam::UVec3::new(x, y, z), v.center, v.half, res);
                let d = v.voxels[((z * res + y) * res + x) as usize];
                let exact = p.length() - radius;
                assert!(
                    d >= exact - reach - 1e-4 && d <= exact + 1e-4,
                    "sphere at {p}: {d} against {exact}"
                );
            }
        }
    }
}

#[test]
fn cube_maps_match_ray_casting() {
    let Some(ctx) = common::gpu() else { return };
    let (_, field) = meadow(&ctx, 1, 0.0);
    let meshes = [
        ColliderMesh::sphere(0.5, 12).unwrap(),
        ColliderMesh::cuboid(Vec3::new(0.4, 0.3, 0.6)).unwrap(),
        ColliderMesh::torus(0.7, 0.25, 12).unwrap(),
    ];
    let res = 32;
    let config = SimConfig {
        cube_resolution: res,
        ..Default::default()
    };
    let (sim, ids) = stepped_above_the_grass(&ctx, &field, config, &meshes);
    for (mesh, id) in meshes.iter().zip(ids) {
        let gpu = sim.read_cube_map(&ctx, id).unwrap();
        let (mut both, mut disagree_hit, mut far) = (0, 0, 0);
        for face in 0..6 {
            let cpu = cubemap::cpu::render_face(mesh, face, res);
            for (g, c) in gpu.faces[face].iter().zip(&cpu) {
                let (gh, ch) = (g[0] < EMPTY_TEXEL, c[0] < EMPTY_TEXEL);
                if gh != ch {
                    disagree_hit += 1;
                } else if gh {
                    both += 1;
                    if (g[0] - c[0]).abs() > 1e-3
                        || Vec3::from_slice(&g[1..]).distance(Vec3::from_slice(&c[1..])) > 0.02
                    {
                        far += 1;
                    }
                }
            }
        }
        let texels = 6 * res * res;
        assert!(both > texels as usize / 4, "{both} hit texels");
        // Only silhouette texels may differ in coverage (rasterisation rules vs ray through the centre).
        assert!(
            disagree_hit as f32 <= 0.03 * texels as f32,
            "{disagree_hit} coverage mismatches"
        );
        assert!(
            far as f32 <= 0.01 * both as f32,
            "{far} of {both} texels differ in distance or normal"
        );
    }
}

pub(crate) fn cpu_colliders(ctx: &GpuContext, sim: &Simulation, ids: &[ColliderId]) -> Vec<CpuCollider> {
    let model = sim.config().collider_model;
    sim.collider_records()
        .into_iter()
        .zip(ids)
        .map(|(record, &id)| CpuCollider {
            record,
            map: sim.read_cube_map(ctx, id).unwrap(),
            volume: (model == ColliderModel::DistanceVolume).then(|| sim.read_volume(ctx, id).unwrap()),
            model,
        })
        .collect()
}

/// Refined meshes by clump index, from a pool snapshot.
pub(crate) fn meshes_by_clump(
    clumps: &[Clump],
    pool: &sward::sim::PoolSnapshot,
    verts: usize,
) -> HashMap<u32, RefinedMesh> {
    let mut out = HashMap::new();
    for (i, c) in clumps.iter().enumerate() {
        if c.slot == NO_SLOT {
            continue;
        }
        let s = c.slot as usize;
        let v = |b: &[[f32; 4]]| {
            b[s * verts..(s + 1) * verts]
                .iter()
                .map(|p| Vec3::from_slice(&p[..3]))
                .collect()
        };
        let info = pool.info[s];
        assert_eq!(info.clump, i as u32, "slot {s} owner");
        out.insert(
            i as u32,
            RefinedMesh {
                vertices: v(&pool.vertices),
                contact: v(&pool.contact),
                last_hit: info.last_hit,
                recover: info.recover,
            },
        );
    }
    out
}

/// Replays the last step on the CPU from the clumps and refined meshes
/// before it (the collision pass over its colliding ranges, against every
/// collider in `colliders`, then the recover pass over its recover ranges)
/// and compares every refined mesh with the GPU's: (compared, mismatched).
/// With lasting trails the trails are replayed and compared too (a
/// refined mesh clears its clump's trail, a clump leaving contact gets one);
/// the pool is taken to have room. `ground`: the heightfield the simulation
/// was given ([`Simulation::set_ground`]), if any. Returns the refined
/// meshes and trails compared and those that differ.
pub(crate) fn replay_and_compare(
    ctx: &GpuContext,
    field: &Field,
    sim: &Simulation,
    (clumps_before, trails_before): (&[Clump], &[Trail]),
    mut cpu_meshes: HashMap<u32, RefinedMesh>,
    (colliders, ground): (&[CpuCollider], Option<&Terrain>),
    verts: usize,
) -> (usize, usize) {
    let (colliding, recovering, params) = sim.last_work();
    let mut cpu_trails = trails_before.to_vec();
    for range in colliding {
        for i in range.clone() {
            let c = &clumps_before[i as usize];
            let trail = trails_before[i as usize];
            if let Some(m) = cpu::collide_clump(&params, c, cpu_meshes.get(&i), trail, colliders, ground) {
                cpu_meshes.insert(i, m);
                cpu_trails[i as usize] = Trail::NONE;
            }
        }
    }
    for range in recovering {
        for i in range.clone() {
            if let Some(m) = cpu_meshes.get_mut(&i) {
                match cpu::recover_clump(&params, &clumps_before[i as usize], m) {
                    cpu::Recovered::Kept => {}
                    cpu::Recovered::Spent => {
                        cpu_meshes.remove(&i);
                    }
                    cpu::Recovered::Trail(t) => {
                        cpu_meshes.remove(&i);
                        cpu_trails[i as usize] = t;
                    }
                }
            }
        }
    }
    let clumps_after = field.read_clumps(ctx).unwrap();
    let gpu_meshes = meshes_by_clump(&clumps_after, &sim.read_pool(ctx).unwrap(), verts);
    let keys: std::collections::HashSet<u32> = cpu_meshes.keys().chain(gpu_meshes.keys()).copied().collect();
    let mismatched = keys
        .iter()
        .filter(|k| match (cpu_meshes.get(k), gpu_meshes.get(k)) {
            (Some(a), Some(b)) => !a.vertices.iter().zip(&b.vertices).all(|(x, y)| x.distance(*y) < 1e-3),
            _ => true,
        })
        .count();
    let gpu_trails = field.read_trails(ctx).unwrap();
    let trails: Vec<usize> = (0..cpu_trails.len())
        .filter(|&i| cpu_trails[i] != Trail::NONE || gpu_trails[i] != Trail::NONE)
        .collect();
    let trails_mismatched = trails
        .iter()
        .filter(|&&i| !same_trail(cpu_trails[i], gpu_trails[i]))
        .count();
    (keys.len() + trails.len(), mismatched + trails_mismatched)
}

/// Trails made at the same clock, bent within a hundredth of a radian.
fn same_trail(a: Trail, b: Trail) -> bool {
    a.since == b.since && unpack_dir(a.dir).distance(unpack_dir(b.dir)) < 1e-2
}

#[test]
fn collision_and_recover_passes_match_cpu() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("collision_and_recover_passes_match_cpu");
    let mut r = common::random_stream(seed);
    // The distance volumes (the default), the paper's cube maps and the
    // bounding-sphere baseline of the benchmarks: all checked. Lasting trails (the default) replace the refined meshes'
    // recovery: both recover modes run without them.
    for (mode, model, lasting_trails) in [
        (RecoverMode::FrameRateIndependent, ColliderModel::DistanceVolume, true),
        (RecoverMode::FrameRateIndependent, ColliderModel::DistanceCubeMap, true),
        (RecoverMode::FrameRateIndependent, ColliderModel::DistanceCubeMap, false),
        (RecoverMode::Paper, ColliderModel::DistanceCubeMap, false),
        (RecoverMode::FrameRateIndependent, ColliderModel::BoundingSphere, true),
    ] {
        // The clumps carry the simulation's state: a fresh field for each simulation.
        let (scene, field) = meadow(&ctx, seed, 0.4);
        let config = SimConfig {
            recover_duration: 0.3,
            recover_mode: mode,
            collider_model: model,
            stiffness: 0.3 + 0.6 * r(),
            lasting_trails,
            ..Default::default()
        };
        let shapes = vec![
            (
                ColliderMesh::sphere(0.4 + 0.3 * r(), 12).unwrap(),
                RigidTransform::default(),
            ),
            (
                ColliderMesh::cuboid(Vec3::new(0.3 + 0.3 * r(), 0.25, 0.3 + 0.3 * r())).unwrap(),
                RigidTransform::default(),
            ),
            (ColliderMesh::torus(0.6, 0.2, 12).unwrap(), RigidTransform::default()),
        ];
        let (mut sim, ids) = sim_with(&ctx, &field, config, shapes);
        let start: Vec<Vec2> = (0..3).map(|_| Vec2::new(r() * 8.0 - 4.0, r() * 8.0 - 4.0)).collect();
        let vel: Vec<Vec2> = (0..3).map(|_| Vec2::new(r() - 0.5, r() - 0.5) * 3.0).collect();
        let verts = (config.rows * config.cols) as usize;
        let (mut compared, mut mismatched, mut contacts) = (0usize, 0usize, 0u32);
        let dt = 1.0 / 30.0;
        for frame in 0..24 {
            let t = frame as f32 * dt;
            for (k, &id) in ids.iter().enumerate() {
                // Colliders leave the field for the last frames, so recovery is compared too.
                let p = if frame < 16 {
                    start[k] + vel[k] * t
                } else {
                    Vec2::splat(100.0)
                };
                let tr = RigidTransform {
                    rotation: Quat::from_rotation_y(t * (k as f32 + 1.0)),
                    translation: Vec3::new(p.x, 0.2 + 0.1 * k as f32, p.y),
                    // Scaled colliders: the cube-map push-out's scale is compared
                    // too (the sphere baseline's radius already carries it; scaled
                    // up it meets more clumps at rounding distance of its surface).
                    scale: if model == ColliderModel::BoundingSphere {
                        1.0
                    } else {
                        [0.8, 1.0, 1.3][k]
                    },
                };
                sim.set_transform(id, tr).unwrap();
            }
            let clumps_before = field.read_clumps(&ctx).unwrap();
            let trails_before = field.read_trails(&ctx).unwrap();
            let pool_before = sim.read_pool(&ctx).unwrap();
            let cpu_meshes = meshes_by_clump(&clumps_before, &pool_before, verts);
            let stats = sim.step(&ctx, &field, &scene.wind, t, dt).unwrap();
            contacts += stats.contacts;
            let colliders = cpu_colliders(&ctx, &sim, &ids);
            let before = (&clumps_before[..], &trails_before[..]);
            let (c, m) = replay_and_compare(&ctx, &field, &sim, before, cpu_meshes, (&colliders, None), verts);
            compared += c;
            mismatched += m;
        }
        eprintln!("{mode:?} {model:?} lasting trails {lasting_trails}: {contacts} contacts, {mismatched} of {compared} refined meshes and trails differ");
        assert!(
            contacts > 100,
            "{mode:?}: only {contacts} contacts; the test needs collisions"
        );
        assert!(compared > 100, "{mode:?}: compared {compared} meshes");
        // A vertex within float rounding of a texel border may go either way
        // on either side, and a clump that flips stays different for the
        // frame. Until 2026-12-17 the kernel also clamped to the ground
        // clearance every vertex of a touched clump, pushed or not, where the
        // CPU port clamps only pushed ones: spheres differed in up to 9.6 %
        // of the meshes, cube maps in up to 1 %. Since the kernel clamps
        // only pushed vertices: 1 mesh of 78,000 in 18 simulations.
        let allowed = 0.005;
        assert!(
            mismatched as f32 <= allowed * compared as f32,
            "{mode:?} {model:?}: {mismatched} of {compared} refined meshes differ"
        );
    }
}

/// Signed distance to the analytic shapes used below.
fn sphere_sd(p: Vec3, c: Vec3, r: f32) -> f32 {
    p.distance(c) - r
}

fn box_sd(p: Vec3, c: Vec3, half: Vec3) -> f32 {
    let q = (p - c).abs() - half;
    q.max(Vec3::ZERO).length() + q.max_element().min(0.0)
}

#[test]
fn resting_shapes_leave_no_vertex_inside_and_far_clumps_alone() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("resting_shapes_leave_no_vertex_inside");
    let (scene, field) = meadow(&ctx, seed, 0.3);
    let res = 64;
    // Both rest on the ground (a collider reaching below it would meet
    // blades that the ground clamp holds up).
    let (sc, sr) = (Vec3::new(-2.0, 0.6, -1.0), 0.6);
    let (bc, bh) = (Vec3::new(2.0, 0.3, 1.5), Vec3::new(0.5, 0.3, 0.7));
    // The paper's cube maps: the bound below is in their texels.
    let config = SimConfig {
        cube_resolution: res,
        collider_model: ColliderModel::DistanceCubeMap,
        ..Default::default()
    };
    let shapes = vec![
        (ColliderMesh::sphere(sr, 24).unwrap(), RigidTransform::at(sc)),
        (ColliderMesh::cuboid(bh).unwrap(), RigidTransform::at(bc)),
    ];
    let (mut sim, _) = sim_with(&ctx, &field, config, shapes);
    let dt = 1.0 / 60.0;
    for f in 0..20 {
        sim.step(&ctx, &field, &scene.wind, f as f32 * dt, dt).unwrap();
    }
    let wind = scene.wind.uniform(19.0 * dt);
    let clumps = field.read_clumps(&ctx).unwrap();
    let pool = sim.read_pool(&ctx).unwrap();
    let verts = (config.rows * config.cols) as usize;
    let meshes = meshes_by_clump(&clumps, &pool, verts);
    assert!(meshes.len() > 50, "only {} clumps deformed", meshes.len());
    // One texel of each shape's cube map.
    let sphere_texel = 2.0 * sr * 1.05 / res as f32;
    let box_texel = 2.0 * bh.max_element() * 1.05 / res as f32;
    let records = sim.collider_records();
    for (&i, m) in &meshes {
        let c = &clumps[i as usize];
        let q = c.wind_corners(&wind);
        let rest = cpu::wind_grid(&q, config.rows, config.cols);
        for (k, v) in m.vertices.iter().enumerate() {
            if k < config.cols as usize {
                assert!(
                    v.distance(rest[k]) < 1e-5,
                    "clump {i}: ground vertex {k} moved from {} to {v}",
                    rest[k]
                );
                continue;
            }
            let ds = sphere_sd(*v, sc, sr);
            let db = box_sd(*v, bc, bh);
            assert!(
                ds > -1.5 * sphere_texel,
                "clump {i} vertex {k} is {:.4} m inside the sphere (texel {sphere_texel:.4})",
                -ds
            );
            assert!(
                db > -1.5 * box_texel,
                "clump {i} vertex {k} is {:.4} m inside the box (texel {box_texel:.4})",
                -db
            );
        }
        // Only clumps whose bounding sphere met a collider's in some step
        // may deform (the wind moves the spheres from step to step).
        let near = (0..20).any(|f| {
            let q = c.wind_corners(&scene.wind.uniform(f as f32 * dt));
            let centre = (q[0] + q[1] + q[2] + q[3]) * 0.25;
            let radius = q.iter().map(|p| p.distance(centre)).fold(0.0, f32::max);
            records
                .iter()
                .any(|r| centre.distance(Vec3::from_slice(&r.sphere[..3])) < radius + r.sphere[3])
        });
        assert!(near, "clump {i} deformed away from every collider (seed {seed})");
    }
}

#[test]
fn pool_overflow_is_counted_and_everything_recovers() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("pool_overflow_is_counted");
    let (scene, field) = meadow(&ctx, seed, 0.3);
    let config = SimConfig {
        pool_capacity: 16,
        recover_duration: 0.5,
        ..Default::default()
    };
    let shapes = vec![(
        ColliderMesh::sphere(1.0, 16).unwrap(),
        RigidTransform::at(Vec3::new(0.0, 0.6, 0.0)),
    )];
    let (mut sim, ids) = sim_with(&ctx, &field, config, shapes);
    let dt = 1.0 / 30.0;
    let s = sim.step(&ctx, &field, &scene.wind, 0.0, dt).unwrap();
    assert_eq!(s.deformed, 16, "the pool fills");
    assert!(s.pool_overflow > 0, "further contacts are counted");
    let clumps = field.read_clumps(&ctx).unwrap();
    let with_slot: Vec<u32> = clumps.iter().filter(|c| c.slot != NO_SLOT).map(|c| c.slot).collect();
    assert_eq!(with_slot.len(), 16);
    let mut sorted = with_slot.clone();
    sorted.sort();
    sorted.dedup();
    assert_eq!(sorted.len(), 16, "every slot has one owner");
    assert!(sorted.iter().all(|&s| s < 16));

    // A NaN transform is rejected before it reaches the GPU; the old one stays.
    let bad = RigidTransform::at(Vec3::new(f32::NAN, 0.0, 0.0));
    assert!(sim.set_transform(ids[0], bad).is_err());
    assert!(sim.collider_records()[0].sphere.iter().all(|v| v.is_finite()));

    sim.set_transform(ids[0], RigidTransform::at(Vec3::new(100.0, 0.0, 0.0)))
        .unwrap();
    let mut t = dt;
    let mut last = s;
    while t < 2.0 {
        last = sim.step(&ctx, &field, &scene.wind, t, dt).unwrap();
        t += dt;
    }
    assert_eq!(last.deformed, 0, "occupancy returns to zero after the recover time");
    assert_eq!((last.colliding_tiles, last.recovering_tiles), (0, 0));
    assert!(field.read_clumps(&ctx).unwrap().iter().all(|c| c.slot == NO_SLOT));
    let pool = sim.read_pool(&ctx).unwrap();
    assert_eq!(pool.counters.free_count, 16);
    assert!(pool.info.iter().all(|i| i.clump == NO_SLOT));
}

fn displaced_mesh(c: &Clump, p: &sward::sim::gpu_types::SimParams) -> RefinedMesh {
    let mut v = cpu::wind_grid(&c.wind_corners(&p.wind), p.rows, p.cols);
    for (k, x) in v.iter_mut().enumerate().skip(p.cols as usize) {
        *x += Vec3::new(0.3, -0.2, 0.1) * (k as f32 / 15.0);
    }
    RefinedMesh {
        contact: v.clone(),
        vertices: v,
        last_hit: 0,
        recover: 1.0,
    }
}

/// Runs recovery at `fps` and samples the vertices at the given times.
fn recover_at(fps: u32, mode: u32, samples: &[f32]) -> Vec<Vec<Vec3>> {
    let clump = Clump {
        position: [0.3, 0.0, -0.2],
        orientation: sward::field::clump::pack_orientation(Vec3::Y, 0.4),
        size: sward::field::clump::pack2x16float(Vec2::new(0.6, 0.5)),
        lean: 0,
        info: 77 << 8,
        slot: 0,
    };
    let wind = Wind::default();
    let dt = 1.0 / fps as f32;
    let mut p = sward::sim::gpu_types::SimParams {
        wind: wind.uniform(0.0),
        rows: 5,
        cols: 3,
        spring_iterations: 2,
        frame: 0,
        stiffness: 0.5,
        dt,
        recover_duration: 2.5,
        recover_mode: mode,
        ..Default::default()
    };
    let mut mesh = displaced_mesh(&clump, &p);
    let mut out = Vec::new();
    for n in 1..=(samples.last().unwrap() * fps as f32).round() as u32 {
        p.frame = n;
        p.wind = wind.uniform(n as f32 * dt);
        cpu::recover_clump(&p, &clump, &mut mesh);
        if samples.iter().any(|&s| (s * fps as f32).round() as u32 == n) {
            out.push(mesh.vertices.clone());
        }
    }
    out
}

#[test]
fn default_recovery_is_frame_rate_independent_paper_recovery_is_not() {
    // Times on the frame grid of 30, 60 and 144 fps alike (multiples of 1/6 s).
    let samples = [1.0 / 6.0, 1.0 / 3.0, 0.5, 1.0, 2.0];
    let max_diff = |a: &[Vec<Vec3>], b: &[Vec<Vec3>]| {
        a.iter()
            .zip(b)
            .flat_map(|(x, y)| x.iter().zip(y).map(|(p, q)| p.distance(*q)))
            .fold(0.0f32, f32::max)
    };
    let [r30, r60, r144] = [30, 60, 144].map(|f| recover_at(f, 0, &samples));
    assert!(
        max_diff(&r30, &r60) < 1e-4 && max_diff(&r30, &r144) < 1e-4,
        "independent mode: {} / {}",
        max_diff(&r30, &r60),
        max_diff(&r30, &r144)
    );
    let [p30, p144] = [30, 144].map(|f| recover_at(f, 1, &samples[..1]));
    assert!(
        max_diff(&p30, &p144) > 1e-2,
        "paper mode should depend on the frame rate: {}",
        max_diff(&p30, &p144)
    );
}

#[test]
fn recovered_vertices_reach_the_wind_pose() {
    let samples = [2.5];
    let v = recover_at(60, 0, &samples).pop().unwrap();
    let clump = Clump {
        position: [0.3, 0.0, -0.2],
        orientation: sward::field::clump::pack_orientation(Vec3::Y, 0.4),
        size: sward::field::clump::pack2x16float(Vec2::new(0.6, 0.5)),
        lean: 0,
        info: 77 << 8,
        slot: 0,
    };
    let w = cpu::wind_grid(&clump.wind_corners(&Wind::default().uniform(2.5)), 5, 3);
    let err = v.iter().zip(&w).map(|(a, b)| a.distance(*b)).fold(0.0f32, f32::max);
    assert!(
        err < 1e-3,
        "after the recover time the mesh is {err} m from the wind pose"
    );
}

#[test]
fn bad_colliders_are_clear_errors() {
    let e = ColliderMesh::new("empty", vec![Vec3::ZERO; 3], vec![]).unwrap_err();
    assert!(
        e.to_string().contains("empty") && e.to_string().contains("triangle"),
        "{e}"
    );
    let e = ColliderMesh::new("nan", vec![Vec3::ZERO, Vec3::X, Vec3::NAN], vec![0, 1, 2]).unwrap_err();
    assert!(e.to_string().contains("not finite"), "{e}");
    let e = ColliderMesh::new("flat", vec![Vec3::ZERO, Vec3::X, Vec3::X * 2.0], vec![0, 1, 2]).unwrap_err();
    assert!(e.to_string().contains("degenerate"), "{e}");
    // An open mesh is accepted (with a warning): a cube map can still be made.
    let open = ColliderMesh::new("open", vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![0, 1, 2]).unwrap();
    assert_eq!(open.open_edges(), 3);
    let dir = std::env::temp_dir().join("sward-tests");
    std::fs::create_dir_all(&dir).unwrap();
    let obj = dir.join("broken.obj");
    std::fs::write(&obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n").unwrap();
    let e = ColliderMesh::from_obj(&obj).unwrap_err();
    assert!(
        e.to_string().contains("broken.obj") && e.to_string().contains("line 4"),
        "{e}"
    );
    let tet = dir.join("tet.obj");
    std::fs::write(
        &tet,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
    )
    .unwrap();
    assert_eq!(ColliderMesh::from_obj(&tet).unwrap().indices.len(), 12);
    for t in [
        RigidTransform::at(Vec3::new(0.0, f32::INFINITY, 0.0)),
        RigidTransform {
            rotation: Quat::from_xyzw(0.0, 0.0, 0.0, 2.0),
            ..Default::default()
        },
        RigidTransform {
            scale: 0.0,
            ..Default::default()
        },
    ] {
        assert!(t.validate().is_err(), "{t:?}");
    }
}

/// What a distance cube map can represent is accepted: several closed
/// parts, parts that touch, parts that share an edge (four triangles at it).
#[test]
fn multi_part_meshes_are_accepted_and_closed() {
    let a = ColliderMesh::cuboid(Vec3::splat(0.5)).unwrap();
    let part = |offset: Vec3| a.positions.iter().map(move |p| *p + offset);
    let join = |offsets: &[Vec3]| {
        let mut positions = Vec::new();
        let mut indices = Vec::new();
        for (k, o) in offsets.iter().enumerate() {
            positions.extend(part(*o));
            indices.extend(a.indices.iter().map(|i| i + (k * a.positions.len()) as u32));
        }
        ColliderMesh::new("parts", positions, indices).unwrap()
    };
    // Apart, face to face, and edge to edge (the shared edge has 4 triangles).
    for offsets in [
        [Vec3::ZERO, Vec3::new(3.0, 0.0, 0.0)],
        [Vec3::ZERO, Vec3::new(1.0, 0.0, 0.0)],
        [Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0)],
    ] {
        let m = join(&offsets);
        assert_eq!(m.open_edges(), 0, "{offsets:?}");
        assert!(
            m.signed_distance(offsets[1]) < -0.4,
            "{offsets:?}: inside the second part"
        );
        assert!(m.signed_distance(Vec3::new(0.0, 10.0, 0.0)) > 8.0);
    }
}

#[test]
fn builtin_meshes_are_closed_and_outward() {
    for m in [
        ColliderMesh::sphere(0.5, 8).unwrap(),
        ColliderMesh::cuboid(Vec3::ONE).unwrap(),
        ColliderMesh::capsule(0.3, 0.5, 8).unwrap(),
        ColliderMesh::torus(1.0, 0.3, 8).unwrap(),
    ] {
        let (c, _) = m.bounding_cube();
        let outward = m
            .positions
            .iter()
            .zip(&m.normals)
            .filter(|(p, n)| (**p - c).dot(**n) > 0.0)
            .count();
        // The torus's inner ring faces the centre; everything else faces away.
        assert!(
            outward * 10 >= m.positions.len() * 6,
            "{outward} of {} normals point outward",
            m.positions.len()
        );
    }
}

#[test]
fn animated_collider_rebuilds_its_cube_map_rigid_one_does_not() {
    let Some(ctx) = common::gpu() else { return };
    let (scene, field) = meadow(&ctx, 5, 0.0);
    let shapes = vec![
        (
            ColliderMesh::sphere(0.5, 8).unwrap(),
            RigidTransform::at(Vec3::new(0.0, 20.0, 0.0)),
        ),
        (
            ColliderMesh::cuboid(Vec3::splat(0.5)).unwrap(),
            RigidTransform::at(Vec3::new(3.0, 20.0, 0.0)),
        ),
    ];
    let (mut sim, ids) = sim_with(&ctx, &field, SimConfig::default(), shapes);
    let dt = 1.0 / 30.0;
    assert_eq!(
        sim.step(&ctx, &field, &scene.wind, 0.0, dt).unwrap().cube_maps_rendered,
        2
    );
    sim.set_transform(ids[1], RigidTransform::at(Vec3::new(1.0, 0.3, 0.0)))
        .unwrap();
    assert_eq!(
        sim.step(&ctx, &field, &scene.wind, dt, dt).unwrap().cube_maps_rendered,
        0,
        "a rigid collider keeps its map"
    );
    let before = sim.read_cube_map(&ctx, ids[0]).unwrap();
    // Squash the sphere to half its height: the top face sees the surface further away.
    let squashed: Vec<Vec3> = ColliderMesh::sphere(0.5, 8)
        .unwrap()
        .positions
        .iter()
        .map(|p| *p * Vec3::new(1.0, 0.5, 1.0))
        .collect();
    sim.set_vertices(&ctx, ids[0], squashed).unwrap();
    assert_eq!(
        sim.step(&ctx, &field, &scene.wind, 2.0 * dt, dt)
            .unwrap()
            .cube_maps_rendered,
        1
    );
    let after = sim.read_cube_map(&ctx, ids[0]).unwrap();
    let res = before.resolution as usize;
    let centre = (res / 2) * res + res / 2;
    // Face 3 looks up from below (-y axis): its centre texel is the sphere's bottom.
    assert!(
        after.faces[3][centre][0] > before.faces[3][centre][0] + 0.1,
        "{:?} vs {:?}",
        after.faces[3][centre],
        before.faces[3][centre]
    );
    assert!(sim.set_vertices(&ctx, ids[0], vec![Vec3::ZERO; 3]).is_err());
}

#[test]
fn the_builtin_meshes_lie_on_or_just_outside_their_shapes() {
    use sward::scene::motion::Shape;
    let shapes = [
        Shape::Sphere { radius: 0.7 },
        Shape::Box {
            half: Vec3::new(0.3, 0.5, 0.9),
        },
        Shape::Capsule {
            radius: 0.3,
            half_length: 0.6,
        },
        Shape::Torus {
            major: 0.8,
            minor: 0.25,
        },
    ];
    for s in shapes {
        let mesh = s.mesh().unwrap();
        // The meshes hold their shapes: the vertices on or just outside.
        for v in mesh.vertices() {
            let d = s.signed_distance(Vec3::from(v.position));
            assert!(
                (-1e-4..0.015).contains(&d),
                "{s:?}: vertex {:?} at distance {d}",
                v.position
            );
        }
        assert!(s.signed_distance(Vec3::new(0.0, 3.0, 0.0)) > 1.0, "{s:?}: far point");
    }
    assert!(Shape::Sphere { radius: 1.0 }.signed_distance(Vec3::ZERO) < -0.99);
}

/// One clock: a caller whose `time` does not follow its steps (it stands
/// still, as a paused clock, or runs 20x ahead of them, as a time scale or
/// dropped frames would) still sees every tile stop recovering and the pool
/// drain after the recover time, counted in steps of `dt`.
#[test]
fn recovery_follows_the_steps_not_the_callers_time() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("recovery_follows_the_steps");
    let (scene, field) = meadow(&ctx, seed, 0.3);
    let dt = 1.0 / 30.0;
    for speed in [0.0f32, 20.0] {
        let config = SimConfig {
            recover_duration: 0.5,
            ..Default::default()
        };
        let shapes = vec![(
            ColliderMesh::sphere(1.0, 16).unwrap(),
            RigidTransform::at(Vec3::new(0.0, 0.6, 0.0)),
        )];
        let (mut sim, ids) = sim_with(&ctx, &field, config, shapes);
        let s = sim.step(&ctx, &field, &scene.wind, 0.0, dt).unwrap();
        assert!(s.deformed > 0, "the sphere deforms clumps");
        sim.set_transform(ids[0], RigidTransform::at(Vec3::new(100.0, 0.0, 0.0)))
            .unwrap();
        // 2 s of steps: four recover times.
        let mut last = s;
        for n in 1..=60 {
            last = sim.step(&ctx, &field, &scene.wind, n as f32 * dt * speed, dt).unwrap();
        }
        assert_eq!(last.deformed, 0, "time at {speed}x the steps: the pool drains");
        assert_eq!(
            (last.colliding_tiles, last.recovering_tiles),
            (0, 0),
            "time at {speed}x the steps: no tile is left recovering"
        );
        assert_eq!(sim.read_pool(&ctx).unwrap().counters.free_count, 32768);
        assert!(field.read_clumps(&ctx).unwrap().iter().all(|c| c.slot == NO_SLOT));
    }
}

/// Eq. (4)-(5) with a scaled collider: the cube map measures in object
/// space, the push is in metres. A sphere mesh of radius r at scale s must
/// push exactly as one of radius r * s at scale 1 (the same world shape,
/// and its map has the same texels in the world), and the vertices it
/// pushed (no springs: the push alone moved them) must not be left inside
/// the analytic scaled sphere by more than a texel and the mesh's facets.
#[test]
fn push_out_honours_the_collider_scale() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("push_out_honours_the_collider_scale");
    let (radius, segments, res) = (1.0, 32, 128);
    // Both meshes' volumes at the coarse resolution: a finer volume is
    // chosen by the mesh's own size, which would give the two different
    // voxels in the world.
    let config = SimConfig {
        cube_resolution: res,
        spring_iterations: 0,
        max_fine_shapes: 0,
        ..Default::default()
    };
    let verts = (config.rows * config.cols) as usize;
    let run = |mesh_radius: f32, scale: f32| {
        let (scene, field) = meadow(&ctx, seed, 0.0);
        // Resting on the ground: the ground clamp then holds no pushed vertex.
        let transform = RigidTransform {
            rotation: Quat::from_rotation_y(0.4),
            translation: Vec3::new(0.3, mesh_radius * scale, -0.2),
            scale,
        };
        let shapes = vec![(ColliderMesh::sphere(mesh_radius, segments).unwrap(), transform)];
        let (mut sim, _) = sim_with(&ctx, &field, config, shapes);
        sim.step(&ctx, &field, &scene.wind, 0.0, 1.0 / 60.0).unwrap();
        let clumps = field.read_clumps(&ctx).unwrap();
        let meshes = meshes_by_clump(&clumps, &sim.read_pool(&ctx).unwrap(), verts);
        let wind = scene.wind.uniform(0.0);
        let rest: HashMap<u32, Vec<Vec3>> = meshes
            .keys()
            .map(|&i| {
                (
                    i,
                    cpu::wind_grid(&clumps[i as usize].wind_corners(&wind), config.rows, config.cols),
                )
            })
            .collect();
        (meshes, rest, transform)
    };
    for scale in [0.5f32, 2.0] {
        let (scaled, rest, transform) = run(radius, scale);
        let (unit, _, _) = run(radius * scale, 1.0);
        assert!(
            scaled.len() > 10,
            "scale {scale}: only {} clumps deformed",
            scaled.len()
        );
        let shape = sward::scene::motion::Shape::Sphere { radius };
        let texel = 2.0 * radius * 1.05 / res as f32 * scale;
        let facets = radius * (1.0 - (std::f32::consts::PI / segments as f32).cos()) * scale;
        let object_from_world = transform.matrix().inverse();
        let (mut pushed, mut worst_in, mut worst_diff, mut differ) = (0, 0.0f32, 0.0f32, 0);
        for (i, m) in &scaled {
            let Some(u) = unit.get(i) else {
                differ += 1;
                continue;
            };
            for ((v, w), r) in m
                .vertices
                .iter()
                .zip(&u.vertices)
                .zip(&rest[i])
                .skip(config.cols as usize)
            {
                worst_diff = worst_diff.max(v.distance(*w));
                if v.distance(*r) > 1e-4 {
                    pushed += 1;
                    let d = shape.signed_distance(object_from_world.transform_point3(*v)) * scale;
                    worst_in = worst_in.max(-d);
                }
            }
        }
        eprintln!(
            "scale {scale}: {} deformed ({} at scale 1), {pushed} vertices pushed, \
             deepest {worst_in:.4} m inside, largest difference to scale 1 {worst_diff:.5} m",
            scaled.len(),
            unit.len()
        );
        assert!(pushed > 20, "scale {scale}: only {pushed} vertices pushed");
        assert!(
            differ <= scaled.len() / 50 && scaled.len().abs_diff(unit.len()) <= scaled.len() / 50,
            "scale {scale}: {differ} clumps deformed only when scaled"
        );
        assert!(
            worst_diff < 2e-3,
            "scale {scale}: pushed {worst_diff} m away from the unscaled push"
        );
        assert!(
            worst_in <= 1.5 * texel + facets,
            "scale {scale}: a pushed vertex is {worst_in} m inside the scaled sphere"
        );
    }
}

/// The paper's arbitrary objects: `scenes/arch.toml` slides a concave mesh
/// (two walls and a roof, three closed boxes that touch) along its channel.
/// Clumps in the channel's middle pass under the roof untouched; clumps at
/// the walls are pushed aside.
#[test]
fn a_concave_arch_pushes_at_its_walls_and_spares_the_grass_under_its_roof() {
    let Some(ctx) = common::gpu() else { return };
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    let loaded = sward::scene::file::load(&dir.join("arch.toml")).unwrap();
    let scene = loaded.scene;
    let arch = &scene.colliders[0];
    assert!(matches!(arch.shape, sward::scene::motion::Shape::Mesh(_)));
    let field = Field::generate(&ctx, &scene, &loaded.field, 4).unwrap();
    let mut sim = Simulation::new(&ctx, &field, loaded.sim).unwrap();
    let id = sim.add_collider(&ctx, arch.shape.mesh().unwrap()).unwrap();
    let dt = 1.0 / 30.0;
    let steps = 120;
    let clumps_before = field.read_clumps(&ctx).unwrap();
    // Clumps whose root the roof passed over, in the channel's middle band
    // (0.8 m from either wall: beyond any clump's reach).
    let mut under_roof = std::collections::HashSet::new();
    for n in 0..steps {
        let t = n as f32 * dt;
        let tr = arch.transform(&scene.terrain, t);
        sim.set_transform(id, tr).unwrap();
        sim.step(&ctx, &field, &scene.wind, t, dt).unwrap();
        let local = tr.matrix().inverse();
        for (i, c) in clumps_before.iter().enumerate() {
            let p = local.transform_point3(Vec3::from(c.position));
            if p.x.abs() < 1.2 && p.z.abs() < 0.4 {
                under_roof.insert(i);
            }
        }
    }
    let clumps = field.read_clumps(&ctx).unwrap();
    // Deformed: a refined mesh, or the lasting trail of one.
    let trails = field.read_trails(&ctx).unwrap();
    let is_deformed = |i: usize| clumps[i].slot != NO_SLOT || trails[i] != Trail::NONE;
    let end = arch
        .transform(&scene.terrain, (steps - 1) as f32 * dt)
        .matrix()
        .inverse();
    let deformed: Vec<usize> = (0..clumps.len()).filter(|&i| is_deformed(i)).collect();
    let touched_under_roof = under_roof.iter().filter(|&&i| is_deformed(i)).count();
    let at_walls = deformed
        .iter()
        .filter(|&&i| {
            let z = end.transform_point3(Vec3::from(clumps[i].position)).z.abs();
            (1.0..=1.9).contains(&z)
        })
        .count();
    eprintln!(
        "arch: {} clumps passed under the roof, {touched_under_roof} of them deformed; {} deformed, {at_walls} at the walls",
        under_roof.len(),
        deformed.len()
    );
    assert!(
        under_roof.len() > 50,
        "only {} clumps passed under the roof",
        under_roof.len()
    );
    assert_eq!(touched_under_roof, 0, "clumps under the roof were deformed");
    assert!(at_walls > 50, "only {at_walls} clumps pushed at the walls");
}

#[test]
fn a_removed_collider_touches_nothing_its_clumps_recover_and_its_id_is_reused() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("a_removed_collider_touches_nothing");
    let (scene, field) = meadow(&ctx, seed, 0.3);
    let config = SimConfig {
        recover_duration: 0.4,
        ..Default::default()
    };
    let shapes = vec![
        (
            ColliderMesh::sphere(0.8, 16).unwrap(),
            RigidTransform::at(Vec3::new(-2.0, 0.5, 0.0)),
        ),
        (
            ColliderMesh::cuboid(Vec3::splat(0.6)).unwrap(),
            RigidTransform::at(Vec3::new(2.5, 0.4, 2.5)),
        ),
    ];
    let (mut sim, ids) = sim_with(&ctx, &field, config, shapes);
    let dt = 1.0 / 30.0;
    let s = sim.step(&ctx, &field, &scene.wind, 0.0, dt).unwrap();
    assert!(
        s.contacts > 0 && s.deformed > 0,
        "both colliders stand in the grass: {s:?}"
    );

    sim.remove_collider(ids[0]).unwrap();
    assert_eq!(sim.collider_count(), 1);
    assert!(
        sim.set_transform(ids[0], RigidTransform::default()).is_err(),
        "a removed id is gone"
    );
    assert!(sim.remove_collider(ids[0]).is_err());
    let mut t = dt;
    while t < 1.0 {
        sim.step(&ctx, &field, &scene.wind, t, dt).unwrap();
        t += dt;
    }
    // Only the box's clumps are still deformed: none lies within reach of the removed sphere.
    let clumps = field.read_clumps(&ctx).unwrap();
    let deformed: Vec<&Clump> = clumps.iter().filter(|c| c.slot != NO_SLOT).collect();
    assert!(!deformed.is_empty(), "the box still deforms clumps");
    for c in &deformed {
        let p = Vec3::from_slice(&c.position);
        assert!(
            p.distance(Vec3::new(-2.0, 0.0, 0.0)) > 1.5,
            "a clump at {p} under the removed sphere is still deformed"
        );
    }
    // The freed id is given to the next collider, whose cube map is its own.
    let again = sim.add_collider(&ctx, ColliderMesh::sphere(0.3, 12).unwrap()).unwrap();
    assert_eq!(again, ids[0]);
    sim.set_transform(again, RigidTransform::at(Vec3::new(100.0, 0.0, 0.0)))
        .unwrap();
    sim.step(&ctx, &field, &scene.wind, t, dt).unwrap();
    let map = sim.read_cube_map(&ctx, again).unwrap();
    let (mut alone, _) = sim_with(
        &ctx,
        &field,
        config,
        vec![(
            ColliderMesh::sphere(0.3, 12).unwrap(),
            RigidTransform::at(Vec3::splat(100.0)),
        )],
    );
    alone.step(&ctx, &field, &scene.wind, 0.0, dt).unwrap();
    let fresh = alone.read_cube_map(&ctx, ColliderId(0)).unwrap();
    assert!(
        map.faces == fresh.faces,
        "the reused layers hold the new collider's cube map, not the removed one's"
    );
}

/// A crowd: 600 colliders of two meshes (a capsule and a sphere at several
/// scales) share two distance cube maps. The collision pass tests each
/// clump against only the colliders its octree leaf met; the CPU port,
/// tested against every collider, must agree, so a leaf list that missed a
/// collider would show. A collider whose vertices change gets a map of its
/// own; a full shape table is a clear error and leaves the crowd as it was.
#[test]
fn a_crowd_shares_cube_maps_and_matches_the_cpu_port() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("a_crowd_shares_cube_maps");
    let mut r = common::random_stream(seed);
    let mut scene = common::scene_with(
        Terrain::flat(Vec2::splat(24.0)).unwrap(),
        LayoutMaps::uniform((16, 16), 1.0, Vec3::Y, 0.5),
    );
    scene.wind.strength = 0.3;
    let config = FieldConfig {
        density: 10.0,
        tile_size: 2.0,
        seed,
        ..Default::default()
    };
    let field = Field::generate(&ctx, &scene, &config, 4).unwrap();
    let sim_config = SimConfig {
        cube_resolution: 16,
        max_colliders: 700,
        max_shapes: 3,
        pool_capacity: 16384,
        ..Default::default()
    };
    let capsule = ColliderMesh::capsule(0.2, 0.15, 8).unwrap();
    let ball = ColliderMesh::sphere(0.3, 8).unwrap();
    let n = 600;
    let shapes: Vec<(ColliderMesh, RigidTransform)> = (0..n)
        .map(|k| {
            let mesh = if k % 3 == 0 { ball.clone() } else { capsule.clone() };
            (mesh, RigidTransform::default())
        })
        .collect();
    let (mut sim, ids) = sim_with(&ctx, &field, sim_config, shapes);
    assert_eq!(sim.shape_count(), 2, "600 colliders of two meshes hold two shapes");
    let start: Vec<Vec2> = (0..n)
        .map(|_| Vec2::new(r() * 22.0 - 11.0, r() * 22.0 - 11.0))
        .collect();
    let vel: Vec<Vec2> = (0..n).map(|_| Vec2::new(r() - 0.5, r() - 0.5) * 2.0).collect();
    let scale: Vec<f32> = (0..n).map(|_| 0.7 + 0.8 * r()).collect();
    let verts = (sim_config.rows * sim_config.cols) as usize;
    let (mut compared, mut mismatched, mut contacts) = (0usize, 0usize, 0u32);
    let dt = 1.0 / 30.0;
    let mut cpu: Vec<CpuCollider> = Vec::new();
    for frame in 0..6 {
        let t = frame as f32 * dt;
        for (k, &id) in ids.iter().enumerate() {
            let p = start[k] + vel[k] * t;
            let tr = RigidTransform {
                rotation: Quat::from_rotation_x(0.3 * k as f32) * Quat::from_rotation_y(t + k as f32),
                translation: Vec3::new(p.x, 0.25, p.y),
                scale: scale[k],
            };
            sim.set_transform(id, tr).unwrap();
        }
        let clumps_before = field.read_clumps(&ctx).unwrap();
        let trails_before = field.read_trails(&ctx).unwrap();
        let cpu_meshes = meshes_by_clump(&clumps_before, &sim.read_pool(&ctx).unwrap(), verts);
        let stats = sim.step(&ctx, &field, &scene.wind, t, dt).unwrap();
        if frame == 0 {
            assert_eq!(stats.cube_maps_rendered, 2, "one map per shape");
            // The two maps, read once (every collider of a mesh has the same).
            let maps = [
                sim.read_cube_map(&ctx, ids[0]).unwrap(),
                sim.read_cube_map(&ctx, ids[1]).unwrap(),
            ];
            assert_eq!(maps[0], sim.read_cube_map(&ctx, ids[3]).unwrap());
            let volumes = [
                sim.read_volume(&ctx, ids[0]).unwrap(),
                sim.read_volume(&ctx, ids[1]).unwrap(),
            ];
            assert_eq!(volumes[0], sim.read_volume(&ctx, ids[3]).unwrap());
            cpu = sim
                .collider_records()
                .into_iter()
                .enumerate()
                .map(|(k, record)| CpuCollider {
                    record,
                    map: maps[(k % 3 != 0) as usize].clone(),
                    volume: Some(volumes[(k % 3 != 0) as usize].clone()),
                    model: sim.config().collider_model,
                })
                .collect();
        } else {
            assert_eq!(stats.cube_maps_rendered, 0, "rigid colliders keep their maps");
            for (c, record) in cpu.iter_mut().zip(sim.collider_records()) {
                c.record = record;
            }
        }
        contacts += stats.contacts;
        let before = (&clumps_before[..], &trails_before[..]);
        let (c, m) = replay_and_compare(&ctx, &field, &sim, before, cpu_meshes, (&cpu, None), verts);
        compared += c;
        mismatched += m;
    }
    eprintln!("crowd of {n}: {contacts} contacts, {mismatched} of {compared} refined meshes differ");
    assert!(compared > 500, "compared {compared} meshes; the test needs contacts");
    // Texel-border rounding, as in collision_and_recover_passes_match_cpu.
    assert!(
        mismatched as f32 <= 0.005 * compared as f32,
        "{mismatched} of {compared} meshes differ (seed {seed})"
    );

    // A new mesh takes the third and last shape; a fourth is refused, an
    // equal mesh is not (it shares).
    let extra = sim
        .add_collider(&ctx, ColliderMesh::cuboid(Vec3::splat(0.2)).unwrap())
        .unwrap();
    let e = sim
        .add_collider(&ctx, ColliderMesh::torus(0.4, 0.1, 8).unwrap())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("3 distinct collider meshes") && e.contains("max_shapes"),
        "{e}"
    );
    assert_eq!(sim.collider_count(), n + 1, "the refused collider was not added");
    sim.add_collider(&ctx, ColliderMesh::cuboid(Vec3::splat(0.2)).unwrap())
        .unwrap();
    // Changing one capsule's vertices needs a shape of its own: refused
    // while the table is full, with the collider unchanged ...
    let squashed: Vec<Vec3> = capsule
        .positions
        .iter()
        .map(|p| *p * Vec3::new(1.0, 0.6, 1.0))
        .collect();
    assert!(sim.set_vertices(&ctx, ids[1], squashed.clone()).is_err());
    assert_eq!(sim.shape_count(), 3);
    // ... and given one once a shape is free; the other capsules keep theirs.
    sim.remove_collider(extra).unwrap();
    sim.remove_collider(ColliderId(n as u32 + 1)).unwrap();
    assert_eq!(sim.shape_count(), 2, "the box's shape is freed with its last collider");
    sim.set_vertices(&ctx, ids[1], squashed).unwrap();
    assert_eq!(sim.shape_count(), 3);
    let stats = sim.step(&ctx, &field, &scene.wind, 1.0, dt).unwrap();
    assert_eq!(
        stats.cube_maps_rendered, 1,
        "only the changed collider's map is rendered"
    );
    assert_ne!(
        sim.read_cube_map(&ctx, ids[1]).unwrap(),
        sim.read_cube_map(&ctx, ids[2]).unwrap()
    );
}
