//! Image test: a small render of the default scene against a committed
//! reference PNG.
//!
//! Tolerance (set on lavapipe, Mesa 25.0.7 / LLVM 15, the CI adapter; the
//! references were rendered there, Debian 12 with bookworm-backports): mean
//! absolute difference below 1.5 levels of 255 per channel and at most 0.5 %
//! of pixels differing by more than 32 levels in some channel. Other
//! adapters rasterise and resolve alpha-to-coverage differently and may need
//! `SWARD_UPDATE_REFERENCE=1` to make their own reference. On failure the
//! test writes `<name>-actual.png` and `<name>-diff.png` beside the reference.

use crate::common;
use std::path::PathBuf;
use sward::render::GrassImages;
use sward::scene::image_io::{read_png, write_png_rgba};
use sward::{Field, FieldConfig, RendererConfig, Scene};

const MEAN_TOLERANCE: f64 = 1.5;
const OUTLIER_LEVELS: i32 = 32;
const OUTLIER_FRACTION: f64 = 0.005;

pub fn reference_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/reference")
}

fn render_default(ctx: &sward::GpuContext, w: u32, h: u32, lit: bool) -> Vec<u8> {
    render_default_msaa(ctx, w, h, lit, 4)
}

fn render_default_msaa(ctx: &sward::GpuContext, w: u32, h: u32, lit: bool, msaa: u32) -> Vec<u8> {
    render_camera(ctx, (w, h), lit, msaa, "meadow", true)
}

fn render_camera(
    ctx: &sward::GpuContext,
    (w, h): (u32, u32),
    lit: bool,
    msaa: u32,
    camera: &str,
    trimmed: bool,
) -> Vec<u8> {
    let scene = Scene::default_scene(1);
    let images = GrassImages::procedural(64, sward::render::textures::DEFAULT_LAYERS, 1).unwrap();
    let textures = images.upload(ctx);
    let config = FieldConfig {
        density: 6.0,
        ..Default::default()
    };
    let field = Field::generate(ctx, &scene, &config, textures.layers).unwrap();
    let rc = RendererConfig {
        width: w,
        height: h,
        msaa,
    };
    let lc = sward::LayerConfig {
        alpha_to_coverage: msaa > 1,
        trimmed_billboards: trimmed,
        ..common::no_sim()
    };
    let (mut r, mut layer) = common::host(ctx, &scene, field, textures, rc, lc);
    if lit {
        let lc = sward::lighting::LightingConfig {
            resolution: Some(glam::UVec3::new(32, 8, 32)),
            directions: 32,
            ..Default::default()
        };
        let volumes = sward::lighting::bake(ctx, &scene, &lc).unwrap();
        r.set_lighting(ctx, &volumes);
        layer.set_volumes(&volumes);
    }
    let camera = scene.camera(camera).unwrap();
    common::render(ctx, &scene, &mut r, &mut layer, &camera, 1.5, Default::default());
    r.read_rgba(ctx).unwrap()
}

#[test]
fn default_scene_matches_reference() {
    let Some(ctx) = common::gpu() else { return };
    compare_with_reference(
        &render_default(&ctx, 192, 108, false),
        192,
        108,
        "default_meadow_192x108",
    );
}

#[test]
fn lit_default_scene_matches_reference() {
    let Some(ctx) = common::gpu() else { return };
    compare_with_reference(
        &render_default(&ctx, 192, 108, true),
        192,
        108,
        "default_meadow_lit_192x108",
    );
}

/// One-sample frames (alpha test): the frame wgpu's GL backend draws, so
/// one reference serves Vulkan and GL.
#[test]
fn one_sample_default_scene_matches_reference() {
    let Some(ctx) = common::gpu() else { return };
    compare_with_reference(
        &render_default_msaa(&ctx, 192, 108, true, 1),
        192,
        108,
        "default_meadow_1x_192x108",
    );
}

/// The same frame on wgpu's GL backend (llvmpipe in CI: Mesa's GL 4.5
/// through EGL) against the Vulkan-made reference, with the Vulkan
/// tolerance: on llvmpipe of Mesa 25.0.7 the GL frame measured 0.00 levels
/// from the lavapipe one (both share Mesa's rasteriser); a GL driver of
/// another vendor may need its own reference. With `SWARD_REQUIRE_GPU=1` a
/// missing GL adapter fails.
#[test]
fn gl_backend_renders_the_default_scene_like_vulkan() {
    let ctx = match sward::GpuContext::new_headless_on(wgpu::Backends::GL) {
        Ok(ctx) => ctx,
        Err(e) if std::env::var("SWARD_REQUIRE_GPU").as_deref() == Ok("1") => {
            panic!("SWARD_REQUIRE_GPU=1 but no GL adapter: {e} (Debian: libegl-mesa0, libgl1-mesa-dri)")
        }
        Err(e) => return eprintln!("skipping the GL test: {e}"),
    };
    assert_eq!(ctx.adapter_info.backend, wgpu::Backend::Gl);
    let actual = render_default_msaa(&ctx, 192, 108, true, 1);
    compare_with(
        &actual,
        192,
        108,
        "default_meadow_1x_192x108",
        "gl",
        MEAN_TOLERANCE,
        OUTLIER_FRACTION,
    );
}

fn compare_with_reference(actual: &[u8], w: u32, h: u32, name: &str) {
    compare_with(actual, w, h, name, "", MEAN_TOLERANCE, OUTLIER_FRACTION);
}

/// Compares with reference `name`; `suffix` names the -actual/-diff files
/// of another backend than the reference's.
fn compare_with(actual: &[u8], w: u32, h: u32, name: &str, suffix: &str, mean_tolerance: f64, outlier_fraction: f64) {
    let dir = reference_dir();
    let reference = dir.join(format!("{name}.png"));
    if suffix.is_empty() && std::env::var("SWARD_UPDATE_REFERENCE").as_deref() == Ok("1") {
        write_png_rgba(&reference, w, h, actual).unwrap();
        eprintln!("wrote {}", reference.display());
        return;
    }
    let expected =
        read_png(&reference).unwrap_or_else(|e| panic!("{e}; run with SWARD_UPDATE_REFERENCE=1 to create it"));
    assert_eq!((expected.width, expected.height), (w, h));
    let mut rgba = Vec::with_capacity(actual.len());
    for i in 0..w * h {
        for c in 0..4 {
            rgba.push((expected.channel(i % w, i / w, c.min(2)) * 255.0).round() as u8);
        }
    }
    let (mean, frac, diff) = difference(actual, &rgba);
    eprintln!("{name}{suffix}: mean {mean:.2} levels, {:.2}% outliers", frac * 100.0);
    if mean > mean_tolerance || frac > outlier_fraction {
        let out = if suffix.is_empty() {
            name.to_string()
        } else {
            format!("{name}-{suffix}")
        };
        write_png_rgba(&dir.join(format!("{out}-actual.png")), w, h, actual).unwrap();
        write_png_rgba(&dir.join(format!("{out}-diff.png")), w, h, &diff).unwrap();
        panic!(
            "image differs from {}: mean {mean:.2} levels, {:.2}% outliers (see -actual.png, -diff.png)",
            reference.display(),
            frac * 100.0
        );
    }
}

/// Mean difference in levels, the fraction of pixels off by more than
/// OUTLIER_LEVELS in a channel, and a diff image (4x the worst channel).
pub fn difference(actual: &[u8], expected: &[u8]) -> (f64, f64, Vec<u8>) {
    let mut diff = vec![0u8; actual.len()];
    let (mut sum, mut outliers) = (0f64, 0usize);
    for (i, (a, e)) in actual.chunks_exact(4).zip(expected.chunks_exact(4)).enumerate() {
        let worst = (0..3).map(|c| (a[c] as i32 - e[c] as i32).abs()).max().unwrap();
        sum += (0..3).map(|c| (a[c] as i32 - e[c] as i32).abs() as f64).sum::<f64>();
        if worst > OUTLIER_LEVELS {
            outliers += 1;
        }
        let v = (worst * 4).min(255) as u8;
        diff[i * 4..i * 4 + 4].copy_from_slice(&[v, v, v, 255]);
    }
    let pixels = (actual.len() / 4) as f64;
    (sum / (pixels * 3.0), outliers as f64 / pixels, diff)
}

/// Trimmed billboards draw the same picture as full quads: the outline
/// holds every texel the sampled mips can show. Only the per-vertex light,
/// sampled at the outline's vertices instead of the corners, may differ.
/// Tolerance set on lavapipe (Mesa 25.0.7): measured 0.16 levels mean, no
/// outliers; the CPU port of the vertex stage's test says how many clumps
/// were drawn trimmed, so the comparison cannot pass vacuously.
#[test]
fn trimmed_billboards_leave_the_picture_unchanged() {
    let Some(ctx) = common::gpu() else { return };
    let size = (320, 180);
    let trimmed = render_camera(&ctx, size, false, 4, "closeup", true);
    let full = render_camera(&ctx, size, false, 4, "closeup", false);
    let (mean, frac, diff) = difference(&trimmed, &full);
    let scene = Scene::default_scene(1);
    let camera = scene.camera("closeup").unwrap();
    let vp = camera.view_proj(size.0 as f32 / size.1 as f32);
    let field = Field::generate(
        &ctx,
        &scene,
        &FieldConfig {
            density: 6.0,
            ..Default::default()
        },
        8,
    )
    .unwrap();
    let wind = scene.wind.uniform(1.5);
    let viewport = glam::Vec2::new(size.0 as f32, size.1 as f32);
    let held = field
        .read_clumps(&ctx)
        .unwrap()
        .iter()
        .filter(|c| sward::render::outline::outline_holds(&c.wind_corners(&wind), vp, viewport, 64.0))
        .count();
    eprintln!(
        "trimmed vs full quads: mean {mean:.2} levels, {:.2}% outliers; {held} clumps near enough to be trimmed",
        frac * 100.0
    );
    assert!(
        held > 200,
        "only {held} clumps are near enough to be trimmed: the test shows nothing"
    );
    if mean > 0.5 || frac > 0.001 {
        let dir = reference_dir();
        write_png_rgba(&dir.join("trimmed-actual.png"), size.0, size.1, &trimmed).unwrap();
        write_png_rgba(&dir.join("trimmed-diff.png"), size.0, size.1, &diff).unwrap();
        panic!(
            "trimmed billboards change the picture: mean {mean:.2} levels, {:.2}% outliers",
            frac * 100.0
        );
    }
}

#[test]
fn wind_changes_the_picture_over_time() {
    let Some(ctx) = common::gpu() else { return };
    let scene = Scene::default_scene(2);
    let images = GrassImages::procedural(32, 4, 2).unwrap();
    let textures = images.upload(&ctx);
    let field = Field::generate(
        &ctx,
        &scene,
        &FieldConfig {
            density: 4.0,
            ..Default::default()
        },
        4,
    )
    .unwrap();
    let rc = RendererConfig {
        width: 96,
        height: 64,
        msaa: 4,
    };
    let (mut r, mut layer) = common::host(&ctx, &scene, field, textures, rc, common::no_sim());
    let cam = scene.camera("closeup").unwrap();
    let mut frames = Vec::new();
    for t in [0.0, 0.0, 1.0] {
        common::render(&ctx, &scene, &mut r, &mut layer, &cam, t, Default::default());
        frames.push(r.read_rgba(&ctx).unwrap());
    }
    assert_eq!(frames[0], frames[1], "the same time must give the same frame");
    let changed = frames[0].iter().zip(&frames[2]).filter(|(a, b)| a != b).count();
    assert!(
        changed > frames[0].len() / 50,
        "wind should move the grass: {changed} bytes changed"
    );
}
