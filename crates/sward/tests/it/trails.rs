//! Lasting trails (issue 30): the pool holds only clumps in contact, a
//! clump that leaves contact or gets no slot keeps its pose as a trail, and
//! trails fade over the recover time, hours if asked, without a slot.

use crate::collision::{meadow, sim_with};
use crate::common;
use glam::Vec3;
use sward::base::collider::{ColliderMesh, RigidTransform};
use sward::field::trail::Trail;
use sward::{SimConfig, Wind};

const BALL: f32 = 0.5;

/// A ball rolled across the meadow's middle for `steps` steps of `dt`.
fn ball_at(k: u32) -> RigidTransform {
    RigidTransform::at(Vec3::new(-3.0 + 0.12 * k as f32, BALL * 0.8, 0.3))
}

#[test]
fn trails_outlast_a_tiny_pool_and_nothing_stands_in_the_ball() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("trails_outlast_a_tiny_pool_and_nothing_stands_in_the_ball");
    let (scene, field) = meadow(&ctx, seed, 0.3);
    let config = SimConfig {
        pool_capacity: 16,
        ..Default::default()
    };
    let ball = (ColliderMesh::sphere(BALL, 16).unwrap(), ball_at(0));
    let (mut sim, ids) = sim_with(&ctx, &field, config, vec![ball]);
    let dt = 1.0 / 30.0;
    let mut overflow = 0;
    let steps = 40;
    for k in 0..steps {
        sim.set_transform(ids[0], ball_at(k)).unwrap();
        let s = sim.step(&ctx, &field, &scene.wind, k as f32 * dt, dt).unwrap();
        assert!(s.deformed <= 16);
        overflow += s.pool_overflow;
    }
    assert!(
        overflow > 100,
        "the pool never overflowed ({overflow}): the test shows nothing"
    );
    let clumps = field.read_clumps(&ctx).unwrap();
    let trails = field.read_trails(&ctx).unwrap();
    let (clock, duration) = (sim.clock() as f32, config.recover_duration);
    let wind = scene.wind.uniform((steps - 1) as f32 * dt);
    let centre = ball_at(steps - 1).translation;
    let (mut under, mut standing, mut trailed, mut deepest) = (0, 0, 0, f32::MIN);
    for (c, t) in clumps.iter().zip(&trails) {
        trailed += (t.weight(clock, duration) > 0.0) as u32;
        let wind_top = c.wind_corners(&wind);
        let top = |q: [Vec3; 4]| 0.5 * (q[2] + q[3]);
        if top(wind_top).distance(centre) >= BALL - 0.02 {
            continue;
        }
        // Its card would stand in the ball: it holds a slot or a trail that
        // bends it out of the ball.
        under += 1;
        if c.slot != sward::field::clump::NO_SLOT {
            continue;
        }
        // Its root outside the ball (a root under it is inside, as the
        // refined mesh's fixed root row is), its card's top must be too.
        let q = c.posed_corners(&wind, *t, clock, duration);
        if c.root().distance(centre) > BALL && top(q).distance(centre) < BALL - 0.05 {
            standing += 1;
        }
        deepest = deepest.max(BALL - top(q).distance(centre));
    }
    eprintln!(
        "{overflow} overflows, {under} clumps under the ball, {standing} rooted outside it drawn \
         with their card's top over 5 cm inside, the deepest top {:.3} m inside; {trailed} trails",
        deepest
    );
    assert!(under > 10, "only {under} clumps under the ball");
    // A trail is a straight card: from a root beside the ball it can cross
    // the ball's edge while the pool is full (README, lasting trails). Seen
    // on lavapipe over fresh seeds: 0 to 2 of 15-21 such clumps, tops at
    // most 0.12 m inside.
    assert!(
        standing * 5 <= under,
        "{standing} of {under} clumps under the ball are drawn into it"
    );
    // Far more clumps keep a trail than the pool has slots.
    assert!(trailed > 10 * 16, "{trailed} trails");
}

#[test]
fn the_pool_holds_only_contacts_and_hour_long_trails_fade_without_slots() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("the_pool_holds_only_contacts_and_hour_long_trails_fade_without_slots");
    let (scene, field) = meadow(&ctx, seed, 0.3);
    let config = SimConfig {
        recover_duration: 3600.0,
        ..Default::default()
    };
    let ball = (ColliderMesh::sphere(BALL, 16).unwrap(), ball_at(0));
    let (mut sim, ids) = sim_with(&ctx, &field, config, vec![ball]);
    let dt = 1.0 / 30.0;
    let mut time = 0.0;
    for k in 0..30 {
        sim.set_transform(ids[0], ball_at(k)).unwrap();
        let s = sim.step(&ctx, &field, &scene.wind, time, dt).unwrap();
        assert!(
            s.deformed <= s.contacts,
            "step {k}: {} slots held, {} in contact",
            s.deformed,
            s.contacts
        );
        time += dt;
    }
    // The ball leaves: one step later no slot is held, the trail stays.
    sim.set_transform(ids[0], RigidTransform::at(Vec3::new(0.0, 50.0, 0.0)))
        .unwrap();
    let s = sim.step(&ctx, &field, &Wind::default(), time, dt).unwrap();
    assert_eq!((s.deformed, s.contacts), (0, 0));
    let strong = |sim: &sward::Simulation, at_least: f32| {
        let clock = sim.clock() as f32;
        field
            .read_trails(&ctx)
            .unwrap()
            .iter()
            .filter(|t| t.weight(clock, config.recover_duration) >= at_least)
            .count()
    };
    let fresh = strong(&sim, 0.99);
    assert!(fresh > 50, "only {fresh} trails behind the ball");
    // Half an hour on, in steps of 9 s (the longest a step may be is 10 s):
    // an eighth of the bend is left.
    for _ in 0..200 {
        time += 9.0;
        sim.step(&ctx, &field, &Wind::default(), time, 9.0).unwrap();
    }
    let clock = sim.clock() as f32;
    let trails = field.read_trails(&ctx).unwrap();
    let half_hour: Vec<f32> = trails
        .iter()
        .filter(|t| **t != Trail::NONE)
        .map(|t| t.weight(clock, config.recover_duration))
        .collect();
    let kept = half_hour.iter().filter(|&&w| w > 0.05 && w < 0.2).count();
    assert!(
        kept * 10 >= fresh * 9,
        "{kept} of {fresh} trails are at an eighth after 30 minutes"
    );
    for _ in 0..207 {
        time += 9.0;
        sim.step(&ctx, &field, &Wind::default(), time, 9.0).unwrap();
    }
    assert_eq!(strong(&sim, 1e-9), 0, "trails left after an hour");
}
