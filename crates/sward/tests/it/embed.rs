//! The embedding example's host (`examples/embed.rs`), run headless: its
//! own device, targets and red box, the grass layer drawn in its pass.
//! Each depth convention and colour format: grass is drawn, the box hides
//! the grass behind it, grass in front of the box covers part of it, and
//! statistics arrive late without the host ever waiting.

#[allow(dead_code)]
#[path = "../../examples/embed.rs"]
mod example;

use example::Host;
use sward::DepthConvention;
use wgpu::TextureFormat;

/// The host, or `None` (skipped) without an adapter unless `SWARD_REQUIRE_GPU=1`.
fn host(format: TextureFormat, convention: DepthConvention, samples: u32) -> Option<Host> {
    host_with(sward::Targets {
        color: format,
        depth: TextureFormat::Depth32Float,
        samples,
        depth_convention: convention,
    })
}

fn host_with(targets: sward::Targets) -> Option<Host> {
    match Host::new((160, 90), targets) {
        Ok(h) => Some(h),
        Err(e) if std::env::var("SWARD_REQUIRE_GPU").as_deref() != Ok("1") => {
            eprintln!("skipping GPU test: {e}");
            None
        }
        Err(e) => panic!("SWARD_REQUIRE_GPU=1 but the embed host failed: {e}"),
    }
}

fn is_red(p: &[u8]) -> bool {
    p[0] > 120 && p[1] < 70 && p[2] < 70
}

fn is_grass(p: &[u8]) -> bool {
    p[1] as i32 > p[0] as i32 + 8 && p[1] as i32 > p[2] as i32 + 8
}

fn check_host(format: TextureFormat, convention: DepthConvention) {
    check_targets(sward::Targets {
        color: format,
        depth: TextureFormat::Depth32Float,
        samples: 4,
        depth_convention: convention,
    })
}

fn check_targets(targets: sward::Targets) {
    let (format, convention) = (targets.color, targets.depth_convention);
    let Some(mut h) = host_with(targets) else {
        return;
    };
    h.draw_grass = false;
    h.frame(0).unwrap();
    let alone = h.read_srgb8().unwrap();
    h.draw_grass = true;
    // Ten frames recorded and submitted back to back: the host never waits.
    for n in 1..=10 {
        h.frame(n).unwrap();
    }
    h.device.poll(wgpu::PollType::wait_indefinitely()).unwrap();
    let (frame, stats) = h
        .layer
        .latest_stats()
        .expect("statistics arrived after the GPU finished");
    // Told of each submit, the layer reads the last ended frame back as
    // soon as the GPU has run it.
    assert_eq!(frame, 10, "the newest statistics are of frame {frame}, not the last");
    assert!(
        stats.drawn_clumps > 0 && stats.drawn_clumps <= stats.clumps,
        "{stats:?}"
    );
    assert!(
        stats.sim.as_ref().is_some_and(|s| s.contacts > 0 || s.deformed > 0),
        "the ball touches no grass: {stats:?}"
    );
    let img = h.read_srgb8().unwrap();
    // Kept for a look when an assertion below fails.
    let out = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/embed-tests");
    let _ = std::fs::create_dir_all(&out);
    let name = format!("{format:?}-{convention:?}-{:?}-actual.png", targets.depth);
    let _ = sward::scene::image_io::write_png_rgba(&out.join(name), h.size.0, h.size.1, &img);
    let px = |v: &[u8], i: usize| v[4 * i..4 * i + 4].to_vec();
    let n = alone.len() / 4;
    let box_px: Vec<usize> = (0..n).filter(|&i| is_red(&px(&alone, i))).collect();
    let grass = (0..n).filter(|&i| is_grass(&px(&img, i))).count();
    assert_eq!(
        (0..n).filter(|&i| is_grass(&px(&alone, i))).count(),
        0,
        "grass without the layer"
    );
    assert!(grass > n / 10, "only {grass} of {n} pixels are grass");
    assert!(box_px.len() > n / 50, "the box covers {} pixels", box_px.len());
    let still_red = box_px.iter().filter(|&&i| is_red(&px(&img, i))).count();
    // Whatever the grass's colour (dry patches are straw), what hides the red is grass.
    let covered = box_px.len() - still_red;
    eprintln!(
        "{format:?} {convention:?}: {grass} grass pixels; box {} px, {still_red} still red, {covered} covered by grass",
        box_px.len()
    );
    // Grass behind the box projects into its silhouette: the depth test hides it.
    assert!(
        still_red * 10 >= box_px.len() * 6,
        "grass drawn over the box: {still_red} of {} box pixels red",
        box_px.len()
    );
    // Grass in front of its base covers part of it.
    assert!(
        covered * 100 >= box_px.len(),
        "no grass in front of the box: {covered} pixels"
    );
}

#[test]
fn reverse_z_hdr_host_draws_grass_around_its_box() {
    check_host(TextureFormat::Rgba16Float, DepthConvention::ReverseZ);
}

#[test]
fn standard_depth_srgb_host_draws_grass_around_its_box() {
    check_host(TextureFormat::Rgba8UnormSrgb, DepthConvention::Standard);
}

#[test]
fn reverse_z_srgb_and_standard_hdr_hosts_work_too() {
    check_host(TextureFormat::Rgba8UnormSrgb, DepthConvention::ReverseZ);
    check_host(TextureFormat::Rgba16Float, DepthConvention::Standard);
}

#[test]
fn depth24_stencil_and_bgra_targets_work() {
    // A combined depth-stencil buffer: the layer samples its depth aspect.
    check_targets(sward::Targets {
        color: TextureFormat::Bgra8UnormSrgb,
        depth: TextureFormat::Depth24PlusStencil8,
        samples: 4,
        depth_convention: DepthConvention::ReverseZ,
    });
    check_targets(sward::Targets {
        color: TextureFormat::Rgba8UnormSrgb,
        depth: TextureFormat::Depth24Plus,
        samples: 1,
        depth_convention: DepthConvention::Standard,
    });
}

#[test]
fn unorm_target_gets_srgb_encoded_grass() {
    // Rgba8Unorm stores what the shader writes: the grass shader encodes
    // sRGB itself, so its grass looks as on an sRGB target. One sample per
    // pixel (alpha test): no partial coverage mixes grass with the ground,
    // whose colour the host writes as it is on both.
    let (Some(mut a), Some(mut b)) = (
        host(TextureFormat::Rgba8UnormSrgb, DepthConvention::Standard, 1),
        host(TextureFormat::Rgba8Unorm, DepthConvention::Standard, 1),
    ) else {
        return;
    };
    a.frame(0).unwrap();
    b.frame(0).unwrap();
    let (x, y) = (a.read_srgb8().unwrap(), b.read_srgb8().unwrap());
    let (mut sum, mut count) = (0.0, 0);
    for (p, q) in x.chunks_exact(4).zip(y.chunks_exact(4)) {
        if is_grass(p) && is_grass(q) {
            sum += (0..3).map(|c| (p[c] as f64 - q[c] as f64).abs()).sum::<f64>() / 3.0;
            count += 1;
        }
    }
    assert!(count > 500, "{count} grass pixels in both");
    let mean = sum / count as f64;
    // 8-bit rounding before (unorm) or after (sRGB) the encoding: about a level.
    assert!(
        mean < 2.0,
        "grass differs by {mean:.2} levels between Rgba8Unorm and Rgba8UnormSrgb"
    );
}

#[test]
fn bad_targets_and_inputs_are_errors_naming_them() {
    let Some(mut h) = host(TextureFormat::Rgba8UnormSrgb, DepthConvention::Standard, 4) else {
        return;
    };
    let ctx = h.layer.context().clone();
    let scene = sward::Scene::default_scene(1);
    let make = |t: sward::Targets| {
        sward::GrassLayer::new(
            &ctx.device,
            &ctx.queue,
            ctx.adapter.as_ref(),
            &scene,
            t,
            sward::LayerConfig::default(),
        )
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default()
    };
    let base = *h.layer.targets();
    let e = make(sward::Targets { samples: 3, ..base });
    assert!(e.contains("3 samples"), "{e}");
    let e = make(sward::Targets {
        color: TextureFormat::Depth32Float,
        ..base
    });
    assert!(e.contains("Depth32Float") && e.contains("colour"), "{e}");
    let e = make(sward::Targets {
        depth: TextureFormat::Rgba8Unorm,
        ..base
    });
    assert!(e.contains("Rgba8Unorm") && e.contains("depth"), "{e}");
    let e = make(sward::Targets {
        color: TextureFormat::Rgba32Uint,
        ..base
    });
    assert!(e.contains("Rgba32Uint"), "{e}");
    // A NaN matrix, time or step: an error from the per-frame call, nothing recorded.
    let (view, proj, eye) = h.camera();
    let frames = h.layer.frames();
    for input in [
        sward::FrameInput {
            view: view * f32::NAN,
            proj,
            eye,
            time: 0.0,
            dt: 0.016,
            ..Default::default()
        },
        sward::FrameInput {
            view,
            proj: glam::Mat4::ZERO,
            eye,
            time: 0.0,
            dt: 0.016,
            ..Default::default()
        },
        sward::FrameInput {
            view,
            proj,
            eye,
            time: f32::INFINITY,
            dt: 0.016,
            ..Default::default()
        },
        sward::FrameInput {
            view,
            proj,
            eye,
            time: 0.0,
            dt: f32::NAN,
            ..Default::default()
        },
        // A step of 0 is a frame without simulation; a negative one is wrong.
        sward::FrameInput {
            view,
            proj,
            eye,
            time: 0.0,
            dt: -0.016,
            ..Default::default()
        },
    ] {
        let e = h.layer.prepare(&input).unwrap_err().to_string();
        assert!(
            ["view matrix", "view-projection", "time", "time step"]
                .iter()
                .any(|w| e.contains(w)),
            "{e}"
        );
    }
    assert_eq!(h.layer.frames(), frames, "a rejected frame is not counted");
    // A depth view of another sample count than the layer's.
    let one = h.device.create_texture(&wgpu::TextureDescriptor {
        label: None,
        size: wgpu::Extent3d {
            width: 8,
            height: 8,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: TextureFormat::Depth32Float,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
        view_formats: &[],
    });
    let good = sward::FrameInput {
        view,
        proj,
        eye,
        time: 0.0,
        dt: 0.016,
        ..Default::default()
    };
    h.layer.prepare(&good).unwrap();
    let mut enc = h.device.create_command_encoder(&Default::default());
    h.layer.record_compute(&mut enc).unwrap();
    let e = h
        .layer
        .record_culling(&mut enc, Some(&one.create_view(&Default::default())))
        .unwrap_err()
        .to_string();
    assert!(e.contains("1 samples") && e.contains("Depth32Float"), "{e}");
    // A shear is not a rigid collider transform.
    let ball = sward::sim::ColliderId(0);
    let shear = glam::Mat4::from_cols_array(&[
        1.0, 0.0, 0.0, 0.0, 0.5, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
    ]);
    let e = h.layer.set_transform(ball, shear).unwrap_err().to_string();
    assert!(e.contains("collider transform"), "{e}");
}

#[test]
fn readback_ring_keeps_the_newest_frames_without_waiting() {
    use sward::gpu::ring::ReadbackRing;
    use wgpu::util::DeviceExt;
    let Some(ctx) = crate::common::gpu() else { return };
    let src = ctx.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("ring test counter"),
        contents: &[0; 4],
        usage: wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
    });
    let mut ring = ReadbackRing::<u32>::new(&ctx.device, "ring test", 4, 2);
    let frames = 7u32;
    for frame in 0..frames {
        // Each frame's counter is its number; the previous frame was submitted.
        ring.map_submitted();
        ctx.queue.write_buffer(&src, 0, &frame.to_le_bytes());
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        ring.record(&mut enc, [(&src, 0, 0, 4)], frame);
        ctx.queue.submit([enc.finish()]);
        assert!(ring.in_flight() <= 2);
    }
    ring.map_submitted();
    ctx.wait_idle().unwrap();
    let got = ring.harvest();
    let payloads: Vec<u32> = got.iter().map(|(p, _)| *p).collect();
    eprintln!("harvested frames {payloads:?}, {} given up", ring.dropped());
    assert!(
        payloads.contains(&(frames - 1)),
        "the newest frame came back: {payloads:?}"
    );
    for (p, bytes) in &got {
        // A reused slot holds its own frame's bytes, never an older frame's.
        assert_eq!(u32::from_le_bytes(bytes[..4].try_into().unwrap()), *p);
    }
    assert_eq!(
        got.len() as u64 + ring.dropped(),
        frames as u64,
        "every frame harvested or counted as given up"
    );
    assert_eq!(ring.in_flight(), 0);
}

/// Each frame is prepare, record_compute, record_culling, draw, end_frame:
/// a call out of that order records nothing and is an error naming the
/// order; a frame whose grass no pass drew reports no clumps drawn.
#[test]
fn calls_out_of_order_are_errors_naming_the_order() {
    let Some(mut h) = host(TextureFormat::Rgba8UnormSrgb, DepthConvention::Standard, 1) else {
        return;
    };
    let (view, proj, eye) = h.camera();
    let input = sward::FrameInput {
        view,
        proj,
        eye,
        time: 0.0,
        dt: 1.0 / 60.0,
        ..Default::default()
    };
    let says = |r: sward::Result<()>, call: &str, order: &str| {
        let e = r.expect_err(call).to_string();
        assert!(e.contains(call) && e.contains(order), "{call}: {e}");
    };
    let mut enc = h.device.create_command_encoder(&Default::default());
    says(
        h.layer.record_compute(&mut enc),
        "record_compute",
        "after a successful prepare",
    );
    says(h.layer.end_frame(&mut enc), "end_frame", "after prepare");
    h.layer.prepare(&input).unwrap();
    says(
        h.layer.record_culling(&mut enc, None),
        "record_culling",
        "after record_compute",
    );
    {
        let mut pass = h.grass_pass(&mut enc);
        says(h.layer.draw(&mut pass), "draw_quads", "after record_culling");
    }
    h.layer.record_compute(&mut enc).unwrap();
    says(h.layer.record_compute(&mut enc), "record_compute", "once a frame");
    h.layer.record_culling(&mut enc, None).unwrap();
    says(h.layer.record_culling(&mut enc, None), "record_culling", "once a frame");
    // Ended without a draw: its statistics say nothing was drawn.
    h.layer.end_frame(&mut enc).unwrap();
    {
        let mut pass = h.grass_pass(&mut enc);
        says(h.layer.draw_refined(&mut pass), "draw_refined", "after prepare");
    }
    h.queue.submit([enc.finish()]);
    h.layer.submitted();
    let (frame, stats) = h.layer.wait_for_stats().unwrap();
    assert_eq!(frame, 0);
    assert_eq!((stats.drawn_clumps, stats.grass_draws), (0, 0), "{stats:?}");
    // The same frame drawn counts its clumps.
    h.frame(1).unwrap();
    let (frame, stats) = h.layer.wait_for_stats().unwrap();
    assert_eq!(frame, 1);
    assert!(stats.drawn_clumps > 0, "{stats:?}");
}
