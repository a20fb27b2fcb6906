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
