//! CPU time of the coarse phase (§5.1) against the collider count, on a
//! 0.92M-clump field's octree (49 x 49 tiles of 4 m, one tile per leaf, as
//! `Field::generate` builds it), with moving colliders: the octree descent
//! (each node against the colliders that met its parent), the first
//! descent (every collider at every visited node), and the whole
//! `CoarsePhase::update` (its grid lookup of the leaves, the states, the
//! ranges and their collider lists), medians of 200 steps after 20.
//! Usage: `cargo run --release -p sward --example coarse_bench`.
use glam::Vec3;
use std::time::Instant;
use sward::field::octree::{Aabb, Octree};
use sward::sim::coarse::{overlapped_nodes, BoundingSphere, CoarsePhase};

/// The earlier test: every collider at every visited node.
fn every_collider(octree: &Octree, colliders: &[BoundingSphere]) -> Vec<bool> {
    let meets =
        |s: &BoundingSphere, b: &Aabb| s.center.clamp(b.min, b.max).distance_squared(s.center) <= s.radius * s.radius;
    let mut hit = vec![false; octree.nodes.len()];
    let mut stack = vec![0u32];
    while let Some(i) = stack.pop() {
        let node = &octree.nodes[i as usize];
        if !colliders.iter().any(|s| meets(s, &node.bounds)) {
            continue;
        }
        hit[i as usize] = true;
        stack.extend(&node.children);
    }
    hit
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let n = 49u32;
    let height = |x: f32, z: f32| 3.0 * (x * 0.05).sin() * (z * 0.04).cos();
    let tiles: Vec<Aabb> = (0..n * n)
        .map(|t| {
            let (x, z) = ((t % n) as f32 * 4.0, (t / n) as f32 * 4.0);
            let h = [
                height(x, z),
                height(x + 4.0, z),
                height(x, z + 4.0),
                height(x + 4.0, z + 4.0),
            ];
            let lo = h.iter().copied().fold(f32::MAX, f32::min);
            let hi = h.iter().copied().fold(f32::MIN, f32::max) + 0.6;
            Aabb {
                min: Vec3::new(x, lo, z),
                max: Vec3::new(x + 4.0, hi, z + 4.0),
            }
        })
        .collect();
    let octree = Octree::build(&tiles, 1);
    let side = n as f32 * 4.0;
    let mut rng = 12345u32;
    let mut next = move || {
        rng = rng.wrapping_mul(747796405).wrapping_add(2891336453);
        (rng >> 8) as f32 / 16777216.0
    };
    println!(
        "{} tiles, {} octree nodes; ms per step (median of 200)",
        tiles.len(),
        octree.nodes.len()
    );
    println!("colliders | octree descent | every collider | whole update (grid lookup)");
    for count in [1usize, 16, 64, 256, 1024, 4096] {
        let mut spheres: Vec<BoundingSphere> = (0..count)
            .map(|_| {
                let (x, z) = (next() * side, next() * side);
                BoundingSphere {
                    center: Vec3::new(x, height(x, z) + 0.5, z),
                    radius: 0.5 + next(),
                }
            })
            .collect();
        let mut coarse = CoarsePhase::new(&octree);
        let mut lists = Vec::new();
        let (mut ours, mut theirs, mut whole) = (Vec::new(), Vec::new(), Vec::new());
        for step in 0..220 {
            for s in &mut spheres {
                s.center.x = (s.center.x + 0.05).rem_euclid(side);
            }
            let t = Instant::now();
            let a = overlapped_nodes(&octree, &spheres, &mut lists).hit;
            let t_ours = t.elapsed().as_secs_f64() * 1e3;
            let t = Instant::now();
            let b = every_collider(&octree, &spheres);
            let t_theirs = t.elapsed().as_secs_f64() * 1e3;
            assert_eq!(a, b, "the two tests disagree");
            let t = Instant::now();
            let r = coarse.update(&spheres, step as f64 / 60.0, 10.0, None);
            let t_whole = t.elapsed().as_secs_f64() * 1e3;
            std::hint::black_box(r);
            if step >= 20 {
                ours.push(t_ours);
                theirs.push(t_theirs);
                whole.push(t_whole);
            }
        }
        println!(
            "{count:9} | {:14.4} | {:14.4} | {:.4}",
            median(ours),
            median(theirs),
            median(whole)
        );
    }
}
