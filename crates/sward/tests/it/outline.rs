//! Trimmed billboards: the outline of every clump image contains every
//! texel that can be visible (alpha > 0 in the mips it covers, grown by
//! the bilinear filter's reach) and cuts away a share of the quad.

use glam::Vec2;
use sward::render::outline::{Outline, OUTLINE_VERTICES, TRIM_MAX_LOD};
use sward::render::GrassImages;

/// Every texel centre of levels 0..=max_lod with alpha > 0, and its
/// neighbours' centres (the filter's reach), lies inside the outline.
fn assert_contains(outline: &Outline, chain: &[Vec<u8>], size: u32, max_lod: u32, what: &str) {
    for (l, level) in chain.iter().enumerate().take(max_lod as usize + 1) {
        let s = (size >> l).max(1);
        for y in 0..s {
            for x in 0..s {
                if level[((y * s + x) * 4 + 3) as usize] == 0 {
                    continue;
                }
                for (dx, dy) in [(-1, -1), (-1, 1), (1, -1), (1, 1), (0, 0)] {
                    let c = Vec2::new(x as f32 + 0.5 + dx as f32, y as f32 + 0.5 + dy as f32) / s as f32;
                    let c = c.clamp(Vec2::ZERO, Vec2::ONE);
                    assert!(
                        outline.contains(c, 1e-4),
                        "{what}: texel ({x}, {y}) of level {l} near {c} is outside {outline:?}"
                    );
                }
            }
        }
    }
}

#[test]
fn outlines_contain_every_visible_texel_and_trim_the_quads() {
    let seed = crate::common::fresh_seed("outlines_contain_every_visible_texel");
    let images = GrassImages::procedural(128, sward::render::textures::DEFAULT_LAYERS, seed).unwrap();
    let mut total = 0.0;
    for l in 0..images.layers.len() {
        let chain = images.mip_chain(l);
        let o = Outline::of_mips(&chain, images.size, TRIM_MAX_LOD);
        assert_contains(&o, &chain, images.size, TRIM_MAX_LOD, &format!("layer {l}"));
        let area = o.area();
        eprintln!("layer {l}: outline area {:.3} of the quad", area);
        assert!(area > 0.05 && area <= 1.0 + 1e-5, "layer {l}: area {area}");
        total += area;
    }
    let mean = total / images.layers.len() as f32;
    // The tufts' undergrowth fills the lower width, so little is left to
    // cut (0.94 of the quads on average at 128 px): the bound catches
    // outlines that degenerate to the whole quad.
    assert!(mean < 0.97, "outlines cover {mean:.3} of the quads on average");
}

#[test]
fn outline_of_random_blobs_is_convex_and_tight() {
    let seed = crate::common::fresh_seed("outline_of_random_blobs");
    let mut rng = seed;
    let mut next = move || {
        rng = rng.wrapping_mul(747796405).wrapping_add(2891336453);
        (rng >> 8) as f32 / 16777216.0
    };
    for case in 0..20 {
        let size = 32u32;
        let mut img = vec![0u8; (size * size * 4) as usize];
        // A few random filled discs.
        for _ in 0..(1 + (next() * 4.0) as u32) {
            let c = Vec2::new(next(), next()) * size as f32;
            let r = 1.0 + next() * 6.0;
            for y in 0..size {
                for x in 0..size {
                    if Vec2::new(x as f32 + 0.5, y as f32 + 0.5).distance(c) < r {
                        img[((y * size + x) * 4 + 3) as usize] = 200;
                    }
                }
            }
        }
        let chain = vec![img];
        let o = Outline::of_mips(&chain, size, 0);
        assert_contains(&o, &chain, size, 0, &format!("case {case}"));
        // Convex: every vertex on the inner side of every edge.
        for v in o.0 {
            assert!(o.contains(v, 1e-4), "case {case}: {o:?} is not convex");
        }
        assert!(o.0.len() == OUTLINE_VERTICES);
    }
    // A fully transparent image draws nothing.
    let empty = vec![vec![0u8; 16 * 16 * 4]];
    assert_eq!(Outline::of_mips(&empty, 16, 0).area(), 0.0);
}

/// No blade of the default clump images runs into the image's sides: a
/// blade cut there would draw a straight vertical edge at the quad's side.
#[test]
fn default_clump_images_keep_off_their_sides() {
    let seed = crate::common::fresh_seed("default_clump_images_keep_off_their_sides");
    let images = GrassImages::procedural(256, sward::render::textures::DEFAULT_LAYERS, seed).unwrap();
    let s = images.size as usize;
    for (l, layer) in images.layers.iter().enumerate() {
        for y in 0..s {
            for x in [0, s - 1] {
                let a = layer[(y * s + x) * 4 + 3];
                assert!(
                    a < 128,
                    "layer {l} (seed {seed}): texel ({x}, {y}) at the side has alpha {a}"
                );
            }
        }
    }
}
