//! §6.2 alpha-to-coverage, and coverage-preserving mipmaps.

use crate::common;
use glam::{Vec2, Vec3};
use sward::render::textures::{coverage, COVERAGE_THRESHOLD};
use sward::render::GrassImages;
use sward::scene::Lighting;
use sward::{Camera, Field, FieldConfig, LayoutMaps, RendererConfig, Terrain};

/// A single huge clump filling the view, textured with a white image whose
/// alpha ramps from 0 to 1 across it, over a black sky: with no geometric
/// edge in view, any partially covered pixel comes from the alpha.
fn render_ramp(ctx: &sward::GpuContext, alpha_to_coverage: bool, sharpened_coverage: bool) -> (Vec<u8>, u32, u32) {
    let size = 64;
    let ramp: Vec<u8> = (0..size * size)
        .flat_map(|i| [255, 255, 255, ((i % size) * 255 / (size - 1)) as u8])
        .collect();
    let textures = GrassImages {
        size,
        layers: vec![ramp],
    }
    .upload(ctx);
    let mut scene = common::scene_with(
        Terrain::flat(Vec2::splat(2.0)).unwrap(),
        LayoutMaps::uniform((4, 4), 1.0, Vec3::Y, 0.0),
    );
    scene.lighting = Lighting {
        sun_color: Vec3::ZERO,
        ambient: Vec3::ONE,
        sky_zenith: Vec3::ZERO,
        sky_horizon: Vec3::ZERO,
        fog_density: 0.0,
        ..Default::default()
    };
    scene.wind.strength = 0.0;
    let config = FieldConfig {
        density: 0.25,
        tile_size: 2.0,
        clump_size: Vec2::new(60.0, 40.0),
        max_lean: 0.0,
        seed: 3,
        stream: None,
        editable: false,
    };
    let field = Field::generate(ctx, &scene, &config, 1).unwrap();
    let clumps = field.read_clumps(ctx).unwrap();
    assert_eq!(clumps.len(), 1);
    let q = clumps[0].rest_corners();
    let center = (q[0] + q[3]) * 0.5;
    let normal = (q[1] - q[0]).cross(q[2] - q[0]).normalize();
    let camera = Camera::look_at(center + normal * 4.0, center);
    let (w, h) = (64, 48);
    let rc = RendererConfig {
        width: w,
        height: h,
        msaa: 4,
    };
    let lc = sward::LayerConfig {
        alpha_to_coverage,
        sharpened_coverage,
        ..common::no_sim()
    };
    let (mut r, mut layer) = common::host(ctx, &scene, field, textures, rc, lc);
    common::render(ctx, &scene, &mut r, &mut layer, &camera, 0.0, Default::default());
    (r.read_rgba(ctx).unwrap(), w, h)
}

/// Pixels strictly between black and their row's brightest value.
fn partial_pixels(rgba: &[u8], w: u32, h: u32) -> usize {
    let mut n = 0;
    for y in 0..h {
        let row = &rgba[(y * w * 4) as usize..((y + 1) * w * 4) as usize];
        let max = row.chunks_exact(4).map(|p| p[1]).max().unwrap() as f32;
        n += row
            .chunks_exact(4)
            .filter(|p| (p[1] as f32) > 0.1 * max && (p[1] as f32) < 0.9 * max)
            .count();
    }
    n
}

/// Plain alpha-to-coverage covers part of a pixel's samples wherever the
/// alpha is between 0 and 1; sharpened coverage only at the cut-off, about
/// one pixel a row (the blade's edge, antialiased); the alpha test never.
#[test]
fn alpha_to_coverage_gives_partial_pixels_alpha_test_does_not() {
    let Some(ctx) = common::gpu() else { return };
    let (plain, w, h) = render_ramp(&ctx, true, false);
    let (sharp, _, _) = render_ramp(&ctx, true, true);
    let (test, _, _) = render_ramp(&ctx, false, true);
    let lit = |img: &[u8]| img.chunks_exact(4).filter(|p| p[1] > 0).count();
    assert!(
        lit(&test) > (w * h / 4) as usize,
        "the clump must fill a good part of the view"
    );
    let (plain, sharp, test) = (
        partial_pixels(&plain, w, h),
        partial_pixels(&sharp, w, h),
        partial_pixels(&test, w, h),
    );
    eprintln!("partial pixels of {w}x{h}: plain {plain}, sharpened {sharp}, alpha test {test}");
    assert!(
        plain > (w * h / 5) as usize,
        "plain alpha-to-coverage: only {plain} partial pixels"
    );
    assert!(
        sharp >= (h / 2) as usize && sharp <= (h * 3) as usize,
        "sharpened coverage: {sharp} partial pixels, expected about one a row ({h} rows)"
    );
    assert!(
        test <= (h * 2) as usize,
        "alpha test: {test} partial pixels, expected none off the ramp's cut"
    );
}

#[test]
fn mipmaps_keep_coverage() {
    let images = GrassImages::procedural(128, 4, common::fresh_seed("mipmaps_keep_coverage")).unwrap();
    for layer in 0..4 {
        let chain = images.mip_chain(layer);
        let base = coverage(&chain[0], COVERAGE_THRESHOLD);
        assert!(base > 0.05, "layer {layer} has coverage {base}");
        // Down to 8 x 8 texels, where a fraction can still be matched.
        for (level, img) in chain.iter().enumerate().take(5).skip(1) {
            let c = coverage(img, COVERAGE_THRESHOLD);
            assert!(
                (c - base).abs() < 0.03 + base * 0.05,
                "layer {layer} mip {level}: coverage {c} vs {base}"
            );
        }
    }
}
