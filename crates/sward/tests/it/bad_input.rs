//! Bad input gives an error naming the input, never a panic.

use glam::Vec2;
use std::path::Path;
use sward::{Error, FieldConfig, LayoutMaps, Terrain};

fn tmp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join("sward-tests");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn missing_png_names_the_file() {
    let p = Path::new("/nonexistent/heights.png");
    let e = Terrain::from_png(p, Vec2::splat(10.0), 1.0).unwrap_err();
    assert!(matches!(e, Error::Io { .. }), "{e:?}");
    assert!(e.to_string().contains("/nonexistent/heights.png"), "{e}");
}

#[test]
fn corrupt_png_names_the_file() {
    let p = tmp("corrupt.png");
    std::fs::write(&p, b"\x89PNG\r\n\x1a\nthis is not a png").unwrap();
    let e = LayoutMaps::from_pngs(
        Some(&p),
        None,
        None,
        &LayoutMaps::uniform((4, 4), 1.0, glam::Vec3::Y, 0.0),
    )
    .unwrap_err();
    assert!(matches!(e, Error::Image { .. }), "{e:?}");
    assert!(e.to_string().contains("corrupt.png"), "{e}");
}

#[test]
fn sixteen_bit_heightfield_loads() {
    let p = tmp("ramp16.png");
    let (w, h) = (8u32, 4u32);
    let file = std::fs::File::create(&p).unwrap();
    let mut enc = png::Encoder::new(file, w, h);
    enc.set_color(png::ColorType::Grayscale);
    enc.set_depth(png::BitDepth::Sixteen);
    let data: Vec<u8> = (0..w * h)
        .flat_map(|i| (((i % w) * 65535 / (w - 1)) as u16).to_be_bytes())
        .collect();
    enc.write_header().unwrap().write_image_data(&data).unwrap();
    let t = Terrain::from_png(&p, Vec2::new(7.0, 3.0), 10.0).unwrap();
    assert_eq!(t.resolution, (8, 4));
    assert!((t.height(Vec2::new(3.5, 0.0)) - 10.0).abs() < 1e-3);
    assert!((t.height(Vec2::new(-3.5, 0.0))).abs() < 1e-3);
    assert!((t.height(Vec2::new(0.0, 0.0)) - 5.0).abs() < 1e-3);
}

#[test]
fn nan_and_degenerate_parameters_are_rejected() {
    assert!(Terrain::from_heights(Vec2::ZERO, Vec2::ONE, (2, 2), vec![0.0, f32::NAN, 0.0, 0.0]).is_err());
    assert!(Terrain::from_heights(Vec2::ZERO, Vec2::new(0.0, 1.0), (2, 2), vec![0.0; 4]).is_err());
    assert!(Terrain::from_heights(Vec2::ZERO, Vec2::ONE, (1, 2), vec![0.0; 2]).is_err());
    for density in [f32::NAN, -1.0, 0.0, f32::INFINITY] {
        let c = FieldConfig {
            density,
            ..Default::default()
        };
        let e = c.validate().unwrap_err();
        assert!(e.to_string().contains("density"), "{e}");
    }
    let cam = sward::Camera::look_at(glam::Vec3::splat(f32::NAN), glam::Vec3::ZERO);
    assert!(cam.validate().is_err());
}

#[test]
fn bad_msaa_is_a_clear_error() {
    let Some(ctx) = crate::common::gpu() else { return };
    let e = sward::render::targets::check_sample_count(&ctx, 3).unwrap_err();
    assert!(e.to_string().contains("msaa"), "{e}");
    let e = sward::render::targets::FrameTargets::new(&ctx, 1 << 20, 16, 1)
        .err()
        .unwrap();
    assert!(matches!(e, Error::TooLarge { .. }), "{e:?}");
}
