//! Octree invariants (§4, §5.1) and view culling over it.

use crate::common;
use glam::Vec3;
use sward::scene::{Camera, Frustum};
use sward::{Field, FieldConfig, Scene};

fn default_field(ctx: &sward::GpuContext, seed: u32) -> (Scene, Field) {
    let scene = Scene::default_scene(seed);
    let config = FieldConfig {
        density: 4.0,
        seed,
        ..Default::default()
    };
    let field = Field::generate(ctx, &scene, &config, 4).unwrap();
    (scene, field)
}

#[test]
fn octree_invariants_hold() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("octree_invariants_hold");
    let (_, field) = default_field(&ctx, seed);
    let tree = &field.octree;
    let n = field.clump_count;
    assert!(n > 1000);

    // Leaves partition [0, n): every clump in exactly one leaf.
    let mut leaf_ranges: Vec<_> = tree.leaves().map(|l| l.clumps.clone()).collect();
    leaf_ranges.sort_by_key(|r| r.start);
    let mut next = 0;
    for r in &leaf_ranges {
        assert_eq!(r.start, next, "leaf ranges must tile the clump buffer");
        next = r.end;
    }
    assert_eq!(next, n);
    let mut owner = vec![0u32; n as usize];
    for l in tree.leaves() {
        for i in l.clumps.clone() {
            owner[i as usize] += 1;
        }
    }
    assert!(owner.iter().all(|&c| c == 1));

    // Parents contain their children, in bounds and in ranges.
    assert_eq!(tree.nodes[0].clumps, 0..n);
    for node in &tree.nodes {
        for &c in &node.children {
            let child = &tree.nodes[c as usize];
            assert!(node.bounds.contains(&child.bounds));
            assert!(node.clumps.start <= child.clumps.start && child.clumps.end <= node.clumps.end);
        }
    }

    // Each tile appears once in the order, and every clump's quad (with the
    // strongest wind) lies inside its leaf's bounds.
    let mut order = tree.tile_order.clone();
    order.sort();
    assert_eq!(order, (0..field.tiles.len() as u32).collect::<Vec<_>>());
    let clumps = field.read_clumps(&ctx).unwrap();
    let wind = sward::Wind {
        strength: 3.0,
        ..Default::default()
    }
    .uniform(1.7);
    for leaf in tree.leaves() {
        for i in leaf.clumps.clone() {
            let c = &clumps[i as usize];
            for p in c.rest_corners().into_iter().chain(c.wind_corners(&wind)) {
                assert!(
                    leaf.bounds.contains_point(p),
                    "clump {i} corner {p} outside {:?}",
                    leaf.bounds
                );
            }
        }
    }
}

#[test]
fn culling_keeps_what_the_camera_sees() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("culling_keeps_what_the_camera_sees");
    let (_, field) = default_field(&ctx, seed);
    let frustum = |eye: Vec3, target: Vec3| Frustum::from_view_proj(Camera::look_at(eye, target).view_proj(16.0 / 9.0));

    // High above, looking down: every tile visible, one merged range.
    let (ranges, tiles) = field
        .octree
        .visible_ranges(&frustum(Vec3::new(0.0, 150.0, 0.01), Vec3::ZERO));
    assert_eq!(tiles, field.tiles.len() as u32);
    assert_eq!(ranges, vec![0..field.clump_count]);

    // Outside the field, looking away from it: nothing.
    let (ranges, tiles) = field
        .octree
        .visible_ranges(&frustum(Vec3::new(60.0, 2.0, 0.0), Vec3::new(120.0, 2.0, 0.0)));
    assert_eq!((tiles, ranges.len()), (0, 0));

    // A view along +x from the centre: only tiles ahead; every drawn range
    // belongs to tiles whose bounds meet the frustum.
    let f = frustum(Vec3::new(0.0, 3.0, 0.0), Vec3::new(10.0, 0.0, 0.0));
    let (ranges, tiles) = field.octree.visible_ranges(&f);
    assert!(tiles > 0 && tiles < field.tiles.len() as u32);
    let clumps = field.read_clumps(&ctx).unwrap();
    for r in &ranges {
        for i in r.clone() {
            assert!(
                clumps[i as usize].position[0] > -field.tiles.tile_size.x * 2.0,
                "clump {i} behind the camera was drawn"
            );
        }
    }
    // Adjacent ranges are merged.
    assert!(ranges.windows(2).all(|w| w[0].end < w[1].start));
}

/// The coarse phase's hierarchical test (each node against the colliders
/// that met its parent) marks exactly the nodes that some bounding sphere
/// meets, tested one by one, and lists for each leaf exactly the spheres
/// that meet it; the coarse phase's grid lookup finds the same lists:
/// random tile boxes, up to 4,096 spheres.
#[test]
fn hierarchical_coarse_phase_matches_testing_every_leaf() {
    use sward::field::octree::{Aabb, Octree};
    use sward::sim::coarse::{overlapped_nodes, BoundingSphere, CoarsePhase};
    let seed = common::fresh_seed("hierarchical_coarse_phase");
    let mut rng = seed;
    let mut next = move || {
        rng = rng.wrapping_mul(747796405).wrapping_add(2891336453);
        (rng >> 8) as f32 / 16777216.0
    };
    let meets =
        |s: &BoundingSphere, b: &Aabb| s.center.clamp(b.min, b.max).distance_squared(s.center) <= s.radius * s.radius;
    let mut lists = Vec::new();
    for case in 0..6 {
        let n = 8 + (next() * 40.0) as u32;
        let tiles: Vec<Aabb> = (0..n * n)
            .map(|t| {
                let min = Vec3::new((t % n) as f32 * 4.0, -next() * 3.0, (t / n) as f32 * 4.0);
                Aabb {
                    min,
                    max: min + Vec3::new(4.0, 0.5 + next() * 3.0, 4.0),
                }
            })
            .collect();
        let mut octree = Octree::build(&tiles, 1 + (next() * 8.0) as usize);
        let slots: Vec<u32> = (0..tiles.len()).map(|_| 1 + (next() * 5.0) as u32).collect();
        octree.assign_clumps(&slots);
        let count = [0, 1, 16, 256, 1024, 4096][case];
        let side = n as f32 * 4.0;
        let spheres: Vec<BoundingSphere> = (0..count)
            .map(|_| BoundingSphere {
                center: Vec3::new(
                    next() * side * 1.2 - 0.1 * side,
                    next() * 6.0 - 3.0,
                    next() * side * 1.2 - 0.1 * side,
                ),
                radius: 0.2 + next() * 2.0,
            })
            .collect();
        let overlaps = overlapped_nodes(&octree, &spheres, &mut lists);
        let mut leaves_hit = 0;
        for (i, node) in octree.nodes.iter().enumerate() {
            let want = spheres.iter().any(|s| meets(s, &node.bounds));
            assert_eq!(
                overlaps.hit[i], want,
                "case {case} ({count} spheres, seed {seed}): node {i}"
            );
            leaves_hit += (want && node.is_leaf()) as u32;
            if node.is_leaf() {
                // The leaf's list: exactly the spheres meeting it, ascending
                // (the collision kernel takes the first MAX_TOUCHING by index).
                let want: Vec<u32> = (0..count as u32)
                    .filter(|&k| meets(&spheres[k as usize], &node.bounds))
                    .collect();
                let r = &overlaps.lists[i];
                assert_eq!(
                    &overlaps.ids[r.start as usize..r.end as usize],
                    &want[..],
                    "case {case} (seed {seed}): leaf {i}'s colliders"
                );
            }
        }
        // The update's grid lookup lists the same colliders per leaf as the
        // descent, for every leaf, and classifies the same leaves.
        let mut coarse = CoarsePhase::new(&octree);
        let result = coarse.update(&spheres, 0.0, 1.0, None);
        for (k, &leaf) in coarse.leaves().iter().enumerate() {
            let r = &overlaps.lists[leaf as usize];
            assert_eq!(
                coarse.leaf_colliders(k),
                &overlaps.ids[r.start as usize..r.end as usize],
                "case {case} (seed {seed}): leaf {leaf}'s colliders from the grid"
            );
        }
        let tested: u32 = result.colliding.iter().map(|r| r.len() as u32).sum();
        let want: u32 = octree
            .nodes
            .iter()
            .enumerate()
            .filter(|(i, n)| n.is_leaf() && overlaps.hit[*i])
            .map(|(_, n)| n.clumps.len() as u32)
            .sum();
        assert_eq!(tested, want, "case {case}: the colliding leaves' clumps");
        if count >= 256 {
            assert!(
                leaves_hit > 0,
                "case {case}: {count} spheres meet no leaf, the test is vacuous"
            );
        }
    }
}

/// A leaf recovers in every step that starts within the recover window
/// after its last contact, so its last recover step always takes the
/// clumps past the recover time, however long the steps; a step of any
/// length after that finds it non-colliding.
#[test]
fn a_leaf_recovers_through_the_step_that_crosses_its_window() {
    use sward::field::octree::{Aabb, Octree};
    use sward::sim::coarse::{BoundingSphere, CoarsePhase, NodeState};
    let tiles: Vec<Aabb> = (0..4)
        .map(|t| {
            let min = Vec3::new(t as f32 * 4.0, 0.0, 0.0);
            Aabb {
                min,
                max: min + Vec3::new(4.0, 1.0, 4.0),
            }
        })
        .collect();
    let mut octree = Octree::build(&tiles, 1);
    octree.assign_clumps(&[10, 10, 10, 10]);
    let leaf_of = |coarse: &CoarsePhase, tile_box: &Aabb| {
        coarse
            .leaves()
            .iter()
            .position(|&n| octree.nodes[n as usize].bounds == *tile_box)
            .unwrap()
    };
    let ball = [BoundingSphere {
        center: Vec3::new(2.0, 0.5, 2.0),
        radius: 0.5,
    }];
    for (step, window) in [(4.0, 10.6), (0.5, 10.6), (11.0, 10.6), (3.0, 1.0)] {
        let mut coarse = CoarsePhase::new(&octree);
        let k = leaf_of(&coarse, &tiles[0]);
        coarse.update(&ball, 0.0, window, None);
        assert_eq!(coarse.states[k], NodeState::PossiblyColliding);
        let mut t = 0.0;
        let mut recovered = 0.0;
        loop {
            t += step;
            let result = coarse.update(&[], t, window, None);
            if coarse.states[k] == NodeState::NonColliding {
                break;
            }
            assert_eq!(coarse.states[k], NodeState::Recovering);
            assert!(!result.recovering.is_empty());
            recovered += step;
        }
        // The recover steps add up past the window, and the step before the
        // leaf went idle started within it.
        assert!(
            recovered >= window,
            "steps of {step} s, window {window} s: {recovered} s recovered"
        );
        assert!(recovered - step <= window, "steps of {step} s: one step too many");
    }
}
