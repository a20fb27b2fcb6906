//! Soak: thousands of simulation steps with many moving colliders, then
//! none. The state stays finite, every slot has at most one owner, and
//! once the colliders are gone the pool drains completely.

use crate::common;
use glam::{Quat, Vec2, Vec3};
use std::collections::HashSet;
use sward::base::collider::{ColliderMesh, RigidTransform};
use sward::field::clump::NO_SLOT;
use sward::sim::PoolSnapshot;
use sward::{Clump, Field, FieldConfig, LayoutMaps, SimConfig, Simulation, Terrain};

const COLLIDERS: usize = 24;
const MOVING_STEPS: u32 = 4800;
const RECOVER: f32 = 3.0;
const CAPACITY: u32 = 384;
const CHECK_EVERY: u32 = 150;

/// Every clump and every pool vertex finite; each slot owned by at most one
/// clump, and the slot's record names that clump; free + owned = capacity.
fn check_state(step: u32, clumps: &[Clump], pool: &PoolSnapshot) {
    for (i, c) in clumps.iter().enumerate() {
        let size = sward::field::clump::unpack2x16float(c.size);
        let lean = sward::field::clump::unpack2x16float(c.lean);
        assert!(
            c.position.iter().all(|v| v.is_finite()) && c.yaw().is_finite() && size.is_finite() && lean.is_finite(),
            "step {step}: clump {i} is not finite: {c:?}"
        );
    }
    for (k, v) in pool.vertices.iter().chain(&pool.contact).enumerate() {
        assert!(v.iter().all(|x| x.is_finite()), "step {step}: pool vertex {k} is {v:?}");
    }
    let mut owned = HashSet::new();
    for (i, c) in clumps.iter().enumerate().filter(|(_, c)| c.slot != NO_SLOT) {
        assert!(
            c.slot < CAPACITY,
            "step {step}: clump {i} holds slot {} of {CAPACITY}",
            c.slot
        );
        assert!(owned.insert(c.slot), "step {step}: slot {} is owned twice", c.slot);
        assert_eq!(
            pool.info[c.slot as usize].clump, i as u32,
            "step {step}: slot {} is held by clump {i} but records clump {}",
            c.slot, pool.info[c.slot as usize].clump
        );
        assert!(pool.info[c.slot as usize].recover.is_finite());
    }
    let free = pool.counters.free_count;
    assert!(free >= 0, "step {step}: free count {free}");
    assert_eq!(
        free as usize + owned.len(),
        CAPACITY as usize,
        "step {step}: {free} free + {} owned slots != capacity {CAPACITY}",
        owned.len()
    );
    let on_stack: HashSet<u32> = pool.free[..free as usize].iter().copied().collect();
    assert_eq!(
        on_stack.len(),
        free as usize,
        "step {step}: a slot is twice on the free stack"
    );
    assert!(
        on_stack.is_disjoint(&owned),
        "step {step}: an owned slot is also on the free stack"
    );
}

/// Where collider `k` is at time `t`: each circles its own centre, at its
/// own speed and radius, rolling over the meadow (spheres and tori
/// lying on it, boxes and capsules sunk a little).
fn place(k: usize, t: f32, shape_height: f32) -> RigidTransform {
    let h = sward::field::generate::pcg(k as u32 * 7919 + 1);
    let r01 = |n: u32| sward::field::generate::rand01(sward::field::generate::pcg(h ^ n));
    let centre = Vec2::new(r01(1) * 16.0 - 8.0, r01(2) * 16.0 - 8.0);
    let radius = 1.0 + r01(3) * 4.0;
    let speed = (0.5 + r01(4) * 2.5) / radius * if r01(5) > 0.5 { 1.0 } else { -1.0 };
    let a = r01(6) * std::f32::consts::TAU + speed * t;
    let p = centre + Vec2::from_angle(a) * radius;
    RigidTransform {
        rotation: Quat::from_rotation_y(a * 1.7) * Quat::from_rotation_x(t * 0.9 + k as f32),
        translation: Vec3::new(p.x, shape_height, p.y),
        scale: 0.8 + r01(7) * 0.5,
    }
}

#[test]
fn thousands_of_steps_with_many_colliders_stay_consistent_and_drain() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("soak");
    let mut scene = common::scene_with(
        Terrain::flat(Vec2::splat(20.0)).unwrap(),
        LayoutMaps::uniform((16, 16), 1.0, glam::Vec3::Y, 0.6),
    );
    scene.wind.strength = 0.4;
    let config = FieldConfig {
        density: 10.0,
        tile_size: 2.0,
        seed,
        ..Default::default()
    };
    let field = Field::generate(&ctx, &scene, &config, 4).unwrap();
    let sim_config = SimConfig {
        pool_capacity: CAPACITY,
        recover_duration: RECOVER,
        max_colliders: COLLIDERS as u32,
        cube_resolution: 16,
        ..Default::default()
    };
    let mut sim = Simulation::new(&ctx, &field, sim_config).unwrap();
    let shapes = [
        (ColliderMesh::sphere(0.5, 10).unwrap(), 0.45),
        (ColliderMesh::cuboid(Vec3::new(0.4, 0.3, 0.6)).unwrap(), 0.2),
        (ColliderMesh::capsule(0.3, 0.4, 8).unwrap(), 0.3),
        (ColliderMesh::torus(0.6, 0.2, 10).unwrap(), 0.2),
    ];
    let ids: Vec<_> = (0..COLLIDERS)
        .map(|k| sim.add_collider(&ctx, shapes[k % 4].0.clone()).unwrap())
        .collect();
    let dt = 1.0 / 60.0;
    let drain_steps = ((RECOVER * 1.05 + 0.1) / dt).ceil() as u32 + 30;
    let total = MOVING_STEPS + drain_steps;
    let (mut peak, mut overflowed) = (0, false);
    let mut last = None;
    for step in 0..total {
        let t = step as f32 * dt;
        for (k, &id) in ids.iter().enumerate() {
            let tr = if step < MOVING_STEPS {
                place(k, t, shapes[k % 4].1)
            } else {
                // Lifted far above the meadow: no clump is touched again.
                RigidTransform::at(Vec3::new(0.0, 500.0 + k as f32 * 3.0, 0.0))
            };
            sim.set_transform(id, tr).unwrap();
        }
        let s = sim.step(&ctx, &field, &scene.wind, t, dt).unwrap();
        peak = peak.max(s.deformed);
        overflowed |= s.pool_overflow > 0;
        if step % CHECK_EVERY == 0 || step + 1 == total {
            let clumps = field.read_clumps(&ctx).unwrap();
            let pool = sim.read_pool(&ctx).unwrap();
            check_state(step, &clumps, &pool);
        }
        last = Some(s);
    }
    let last = last.unwrap();
    eprintln!(
        "soak: {total} steps, {} clumps, peak pool occupancy {peak}/{CAPACITY}, overflow seen: {overflowed}",
        field.clump_count
    );
    assert!(peak > CAPACITY / 4, "the colliders deformed clumps (peak {peak})");
    assert_eq!(last.deformed, 0, "occupancy is back to 0 after the recover time");
    assert_eq!((last.colliding_tiles, last.recovering_tiles), (0, 0));
    let clumps = field.read_clumps(&ctx).unwrap();
    assert!(clumps.iter().all(|c| c.slot == NO_SLOT), "no clump keeps a slot");
    let pool = sim.read_pool(&ctx).unwrap();
    assert_eq!(pool.counters.free_count, CAPACITY as i32, "the free stack is full");
    let mut free = pool.free.clone();
    free.sort();
    assert_eq!(
        free,
        (0..CAPACITY).collect::<Vec<_>>(),
        "every slot is on the free stack once"
    );
    assert!(pool.info.iter().all(|i| i.clump == NO_SLOT));
}
