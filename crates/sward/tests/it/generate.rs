//! GPU generation (§4) against its CPU port, on random terrain, maps and seeds.

use crate::common;
use sward::field::generate::cpu;
use sward::{Field, FieldConfig};

#[test]
fn gpu_generation_matches_cpu_reference() {
    let Some(ctx) = common::gpu() else { return };
    for round in 0..3 {
        let seed = common::fresh_seed("gpu_generation_matches_cpu_reference").wrapping_add(round);
        let scene = common::scene_with(
            common::random_terrain(seed),
            common::random_maps(seed ^ 0xabc, 64 + round * 37),
        );
        let config = FieldConfig {
            density: 6.0 + (seed % 7) as f32,
            tile_size: 3.0 + round as f32,
            seed,
            ..Default::default()
        };
        let field = Field::generate(&ctx, &scene, &config, 4).unwrap();
        let gpu = field.read_clumps(&ctx).unwrap();
        let (counts, cpu) = cpu::generate(&field.params, &scene.terrain, &scene.maps, &field.octree.tile_order);
        assert!(gpu.len() > 100, "seed {seed}: only {} clumps", gpu.len());
        common::assert_matches_cpu(&gpu, &cpu, &format!("seed {seed}"));
        assert_eq!(counts.iter().sum::<u32>(), field.clump_count);
    }
}

#[test]
fn generation_is_deterministic_for_a_seed_and_differs_across_seeds() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("generation_is_deterministic");
    let scene = common::scene_with(common::random_terrain(seed), common::random_maps(seed, 64));
    let config = FieldConfig {
        density: 8.0,
        seed,
        ..Default::default()
    };
    let a = Field::generate(&ctx, &scene, &config, 4)
        .unwrap()
        .read_clumps(&ctx)
        .unwrap();
    let b = Field::generate(&ctx, &scene, &config, 4)
        .unwrap()
        .read_clumps(&ctx)
        .unwrap();
    assert_eq!(a, b);
    let other = FieldConfig {
        seed: seed.wrapping_add(1),
        ..config
    };
    let c = Field::generate(&ctx, &scene, &other, 4)
        .unwrap()
        .read_clumps(&ctx)
        .unwrap();
    assert_ne!(a, c);
}

/// One cell grid over the terrain: the same seed gives the same clumps
/// whatever the tile size (only their order in the buffer, tile by tile,
/// changes), every root lies in its tile's bounds, and at full extent the
/// realised density is `density` within 1 %.
#[test]
fn the_field_does_not_depend_on_the_tile_size() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("the_field_does_not_depend_on_the_tile_size");
    let mut scene = common::scene_with(
        common::random_terrain(seed),
        sward::LayoutMaps::uniform((32, 32), 1.0, glam::Vec3::Y, 0.7),
    );
    scene.statics.clear();
    // At least 107 cells per axis on the 24 m terrain: rounding stays under 1 %.
    let density = 20.0 + (seed % 5) as f32 * 3.7;
    let key = |c: &sward::Clump| (c.position[0].to_bits(), c.position[2].to_bits(), c.info, c.size);
    let mut reference: Option<Vec<_>> = None;
    for tile_size in [1.7f32, 3.0, 4.0, 7.3] {
        let config = FieldConfig {
            density,
            tile_size,
            seed,
            ..Default::default()
        };
        let field = Field::generate(&ctx, &scene, &config, 4).unwrap();
        let clumps = field.read_clumps(&ctx).unwrap();
        let area = scene.terrain.size.x * scene.terrain.size.y;
        let realised = clumps.len() as f32 / area;
        assert!(
            (realised / density - 1.0).abs() < 0.01,
            "tile {tile_size} m: {realised} clumps/m² for a density of {density}"
        );
        // Every root inside the bounds of the tile that holds it.
        for node in field.octree.nodes.iter().filter(|n| n.is_leaf()) {
            let b = node.bounds;
            for c in &clumps[node.clumps.start as usize..node.clumps.end as usize] {
                let p = glam::Vec3::from(c.position);
                assert!(
                    p.cmpge(b.min).all() && p.cmple(b.max).all(),
                    "tile {tile_size} m: root {p} outside its leaf's bounds {b:?}"
                );
            }
        }
        let mut keys: Vec<_> = clumps.iter().map(key).collect();
        keys.sort_unstable();
        match &reference {
            None => reference = Some(keys),
            Some(r) => assert!(
                *r == keys,
                "tile {tile_size} m: {} clumps differ from the first tile size's",
                keys.iter().zip(r).filter(|(a, b)| a != b).count() + keys.len().abs_diff(r.len())
            ),
        }
    }
}
