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

/// A 69-byte PNG whose header claims 100000 x 100000 pixels is an error
/// naming the file, not a 40 GB allocation that aborts the process.
#[test]
fn png_claiming_a_huge_size_is_an_error_before_decoding() {
    fn chunk(kind: &[u8], data: &[u8]) -> Vec<u8> {
        let mut crc = 0xffff_ffffu32;
        for &b in kind.iter().chain(data) {
            crc ^= b as u32;
            for _ in 0..8 {
                crc = if crc & 1 != 0 {
                    (crc >> 1) ^ 0xedb8_8320
                } else {
                    crc >> 1
                };
            }
        }
        let mut out = (data.len() as u32).to_be_bytes().to_vec();
        out.extend_from_slice(kind);
        out.extend_from_slice(data);
        out.extend_from_slice(&(!crc).to_be_bytes());
        out
    }
    let mut ihdr = 100_000u32.to_be_bytes().to_vec();
    ihdr.extend_from_slice(&100_000u32.to_be_bytes());
    ihdr.extend_from_slice(&[8, 6, 0, 0, 0]);
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    png.extend(chunk(b"IHDR", &ihdr));
    png.extend(chunk(b"IDAT", &[0x78, 0x9c, 0x03, 0x00, 0x00, 0x00, 0x00, 0x01]));
    png.extend(chunk(b"IEND", &[]));
    let p = tmp("huge_header.png");
    std::fs::write(&p, &png).unwrap();
    for e in [
        sward::scene::image_io::read_png(&p).unwrap_err(),
        Terrain::from_png(&p, Vec2::splat(10.0), 1.0).unwrap_err(),
    ] {
        let s = e.to_string();
        assert!(matches!(e, Error::Image { .. }), "{e:?}");
        assert!(s.contains("huge_header.png") && s.contains("100000x100000"), "{s}");
    }
}

/// Outputs are checked before any work: a folder given as a file name is
/// `Error::Write` naming it, and nothing is left behind by the check.
#[test]
fn unwritable_outputs_are_errors_before_the_work() {
    let dir = tmp("an_output_folder");
    std::fs::create_dir_all(&dir).unwrap();
    let e = sward::scene::image_io::check_writable(&dir).unwrap_err();
    assert!(
        matches!(e, Error::Write { .. }) && e.to_string().contains("an_output_folder"),
        "{e}"
    );
    let file = dir.join("frame.png");
    let _ = std::fs::remove_file(&file);
    sward::scene::image_io::check_writable(&file).unwrap();
    assert!(!file.exists(), "the check leaves no file behind");
}

/// Frame targets too large for the device come back as an error with the
/// size asked for, never wgpu's out-of-memory panic.
#[test]
fn frame_targets_beyond_the_device_are_errors_not_panics() {
    let Some(ctx) = crate::common::gpu() else { return };
    let max = ctx.device.limits().max_texture_dimension_2d;
    match sward::render::targets::FrameTargets::new(&ctx, max, max, 4) {
        Err(e @ (Error::OutOfMemory { .. } | Error::Gpu { .. })) => {
            assert!(e.to_string().contains(&format!("{max} x {max}")), "{e}")
        }
        Err(e) => panic!("unexpected error {e:?}"),
        // A device with the memory for it (a large GPU) may hold it.
        Ok(_) => eprintln!("the device holds {max} x {max} at 4x MSAA"),
    }
}
