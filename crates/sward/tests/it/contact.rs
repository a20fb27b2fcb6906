//! Issue 31: contact that holds. For each collider shape, on a random
//! meadow and seed, the refined vertices of the clumps in contact after the
//! shape crossed it lie outside its exact surface: at most 1 % more than
//! 1 mm inside, none more than 1 cm, with a mean gap of at most 5 mm
//! (vertices pinned between a shape resting on the grass and the ground
//! excepted: no pose of a blade is outside there). The last step is
//! replayed on the CPU port too. The box and the arch cross rough hills
//! too, where the ground bends away within a blade's reach.

use crate::collision::{cpu_colliders, meadow, meadow_on, meshes_by_clump, replay_and_compare, sim_with};
use crate::common;
use glam::{Quat, Vec2, Vec3};
use sward::base::collider::{ColliderMesh, RigidTransform};
use sward::scene::motion::Shape;
use sward::sim::cpu::GROUND_CLEARANCE;
use sward::{GpuContext, SimConfig, Terrain};

/// A shape, how high its centre rests above the ground, its scale,
/// whether it rolls (a ball) or slides, and the amplitude of the hills it
/// crosses (0: flat ground).
struct Case {
    name: &'static str,
    shape: Shape,
    lift: f32,
    scale: f32,
    rolls: bool,
    hills: f32,
}

/// What the last step left: vertices of the clumps in contact, those more
/// than 1 mm and 1 cm inside (not pinned), the pinned ones, the deepest
/// (not pinned) and the mean gap, metres.
#[derive(Debug, Default)]
struct Contact {
    vertices: u32,
    inside_mm: u32,
    inside_cm: u32,
    pinned: u32,
    deepest: f32,
    mean_gap: f32,
}

fn cross(ctx: &GpuContext, case: &Case, seed: u32) -> Contact {
    let mut r = common::random_stream(seed);
    // Over rough hills (the default rolling hills at amplitude `hills`) the
    // finest octave bends the ground by centimetres under a blade.
    let (scene, field) = match case.hills {
        0.0 => meadow(ctx, seed, 0.3),
        h => meadow_on(
            ctx,
            seed,
            0.3,
            Terrain::rolling_hills(Vec2::splat(12.0), h, 97, seed).unwrap(),
        ),
    };
    let ground = (case.hills != 0.0).then_some(&scene.terrain);
    let config = SimConfig::default();
    let mesh = case.shape.mesh().unwrap();
    let (mut sim, ids) = sim_with(ctx, &field, config, vec![(mesh, RigidTransform::at(Vec3::Y * 50.0))]);
    if let Some(t) = ground {
        sim.set_ground(ctx, t).unwrap();
    }
    let height = |p: Vec3| scene.terrain.height(Vec2::new(p.x, p.z));
    let heading = r() * std::f32::consts::TAU;
    let dir = Vec3::new(heading.cos(), 0.0, heading.sin());
    let start = Vec3::new(r() * 4.0 - 2.0, 0.0, r() * 4.0 - 2.0) - dir * 1.0;
    let (speed, dt, steps) = (1.5, 1.0 / 60.0, 48);
    let yaw = Quat::from_rotation_y(r() * std::f32::consts::TAU);
    let place = |t: f32| {
        let travelled = speed * t;
        let rotation = if case.rolls {
            Quat::from_axis_angle(Vec3::Y.cross(dir).normalize(), -travelled / case.lift) * yaw
        } else {
            yaw
        };
        let at = start + dir * travelled;
        RigidTransform {
            rotation,
            translation: at + Vec3::Y * (height(at) + case.lift),
            scale: case.scale,
        }
    };
    let verts = (config.rows * config.cols) as usize;
    for step in 0..steps {
        let t = step as f32 * dt;
        sim.set_transform(ids[0], place(t)).unwrap();
        if step + 1 == steps {
            // The last step, replayed on the CPU port.
            let clumps = field.read_clumps(ctx).unwrap();
            let trails = field.read_trails(ctx).unwrap();
            let before = meshes_by_clump(&clumps, &sim.read_pool(ctx).unwrap(), verts);
            sim.step(ctx, &field, &scene.wind, t, dt).unwrap();
            let colliders = cpu_colliders(ctx, &sim, &ids);
            let (compared, mismatched) = replay_and_compare(
                ctx,
                &field,
                &sim,
                (&clumps, &trails),
                before,
                (&colliders, ground),
                verts,
            );
            assert!(
                mismatched * 50 <= compared,
                "{}: {mismatched} of {compared} refined meshes differ from the CPU port",
                case.name
            );
        } else {
            sim.step(ctx, &field, &scene.wind, t, dt).unwrap();
        }
    }
    let object_from_world = place((steps - 1) as f32 * dt).matrix().inverse();
    let distance = |p: Vec3| case.shape.signed_distance(object_from_world.transform_point3(p)) * case.scale;
    let pool = sim.read_pool(ctx).unwrap();
    let frame = sim.last_work().2.frame;
    let cols = config.cols as usize;
    let mut out = Contact::default();
    let (mut gaps, mut clumps) = (0.0, 0);
    for (slot, info) in pool.info.iter().enumerate() {
        if info.clump == u32::MAX || info.last_hit != frame {
            continue;
        }
        clumps += 1;
        let mut nearest = f32::INFINITY;
        for v in &pool.vertices[slot * verts + cols..(slot + 1) * verts] {
            let p = Vec3::from_slice(&v[..3]);
            let d = distance(p);
            nearest = nearest.min(d);
            out.vertices += 1;
            // The shape reaches down to where a blade may lie.
            let pinned = distance(Vec3::new(p.x, height(p) + GROUND_CLEARANCE, p.z)) < 0.0;
            if d < -1e-3 && pinned {
                out.pinned += 1;
            } else if d < -1e-3 {
                out.inside_mm += 1;
                out.inside_cm += (d < -1e-2) as u32;
                out.deepest = out.deepest.max(-d);
            }
        }
        gaps += nearest.max(0.0);
    }
    out.mean_gap = gaps / clumps.max(1) as f32;
    out
}

fn check(case: Case) {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed(case.name);
    let c = cross(&ctx, &case, seed);
    eprintln!("{}: {c:?}", case.name);
    assert!(
        c.vertices >= 120,
        "{}: only {} vertices in contact",
        case.name,
        c.vertices
    );
    assert!(
        c.inside_mm * 100 <= c.vertices,
        "{}: {} of {} vertices > 1 mm inside (deepest {} m)",
        case.name,
        c.inside_mm,
        c.vertices,
        c.deepest
    );
    assert_eq!(
        c.inside_cm, 0,
        "{}: vertices > 1 cm inside (deepest {} m)",
        case.name, c.deepest
    );
    assert!(c.mean_gap <= 5e-3, "{}: mean gap {} m", case.name, c.mean_gap);
}

#[test]
fn contact_holds_for_a_rolling_sphere() {
    let shape = Shape::Sphere { radius: 0.5 };
    check(Case {
        name: "sphere",
        shape,
        lift: 0.5,
        scale: 1.0,
        rolls: true,
        hills: 0.0,
    });
}

#[test]
fn contact_holds_for_a_scaled_sphere() {
    let shape = Shape::Sphere { radius: 0.5 };
    check(Case {
        name: "sphere scaled 1.6x",
        shape,
        lift: 0.8,
        scale: 1.6,
        rolls: true,
        hills: 0.0,
    });
}

#[test]
fn contact_holds_for_a_yawed_box() {
    let shape = Shape::Box {
        half: Vec3::new(0.5, 0.4, 0.5),
    };
    check(Case {
        name: "box",
        shape,
        lift: 0.4,
        scale: 1.0,
        rolls: false,
        hills: 0.0,
    });
}

#[test]
fn contact_holds_for_a_box_on_hills() {
    let shape = Shape::Box {
        half: Vec3::new(0.5, 0.4, 0.5),
    };
    check(Case {
        name: "box on hills",
        shape,
        lift: 0.4,
        scale: 1.0,
        rolls: false,
        hills: 4.0,
    });
}

#[test]
fn contact_holds_for_a_capsule() {
    let shape = Shape::Capsule {
        radius: 0.3,
        half_length: 0.4,
    };
    check(Case {
        name: "capsule",
        shape,
        lift: 0.7,
        scale: 1.0,
        rolls: false,
        hills: 0.0,
    });
}

#[test]
fn contact_holds_for_a_torus() {
    let shape = Shape::Torus { major: 0.6, minor: 0.2 };
    check(Case {
        name: "torus",
        shape,
        lift: 0.2,
        scale: 1.0,
        rolls: false,
        hills: 0.0,
    });
}

#[test]
fn contact_holds_for_the_concave_arch() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/arch.obj");
    let mesh = ColliderMesh::from_obj(std::path::Path::new(path)).unwrap();
    let lift = -mesh.positions.iter().map(|p| p.y).fold(f32::INFINITY, f32::min);
    let shape = Shape::Mesh(std::sync::Arc::new(mesh));
    check(Case {
        name: "arch",
        shape: shape.clone(),
        lift,
        scale: 1.0,
        rolls: false,
        hills: 0.0,
    });
    // Over hills its walls stand clear of the ground in places: blades
    // reach up under their inner edges (4 cm deep at 32³ voxels).
    check(Case {
        name: "arch on hills",
        shape,
        lift,
        scale: 1.0,
        rolls: false,
        hills: 4.0,
    });
}

/// A ball at 10 m/s across the meadow at 60 steps a second (17 cm a step,
/// a third of its diameter) leaves a continuous trail: every clump rooted
/// within 15 cm of its path is bent (holds a refined mesh or a lasting
/// trail), with no gap between the steps.
#[test]
fn a_fast_ball_leaves_a_continuous_trail() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("fast ball");
    let mut r = common::random_stream(seed);
    let (scene, field) = meadow(&ctx, seed, 0.3);
    let radius = 0.25;
    let mesh = ColliderMesh::sphere(radius, 16).unwrap();
    let config = SimConfig::default();
    let (mut sim, ids) = sim_with(&ctx, &field, config, vec![(mesh, RigidTransform::at(Vec3::Y * 50.0))]);
    let heading = r() * std::f32::consts::TAU;
    let dir = Vec3::new(heading.cos(), 0.0, heading.sin());
    let start = -dir * 4.0 + Vec3::Y * radius;
    let (speed, dt, steps) = (10.0, 1.0 / 60.0, 48);
    let axis = Vec3::Y.cross(dir).normalize();
    for step in 0..steps {
        let t = step as f32 * dt;
        let tr = RigidTransform {
            rotation: Quat::from_axis_angle(axis, -speed * t / radius),
            translation: start + dir * speed * t,
            scale: 1.0,
        };
        sim.set_transform(ids[0], tr).unwrap();
        sim.step(&ctx, &field, &scene.wind, t, dt).unwrap();
    }
    let travelled = speed * (steps - 1) as f32 * dt;
    let clumps = field.read_clumps(&ctx).unwrap();
    let trails = field.read_trails(&ctx).unwrap();
    let (mut near, mut bent) = (0, 0);
    let mut unbent = Vec::new();
    for (c, trail) in clumps.iter().zip(&trails) {
        let p = c.root() - start;
        let along = p.dot(dir);
        let across = (p - dir * along - Vec3::Y * p.y).length();
        // Away from where the ball entered and stopped.
        if across > 0.15 || along < 0.3 || along > travelled - 0.3 {
            continue;
        }
        near += 1;
        if c.slot != sward::field::clump::NO_SLOT || *trail != sward::field::trail::Trail::NONE {
            bent += 1;
        } else {
            unbent.push(along);
        }
    }
    assert!(near >= 40, "only {near} clumps along the path");
    assert_eq!(
        bent,
        near,
        "{} of {near} clumps along the path stand, at {unbent:?} m along it",
        near - bent
    );
}
