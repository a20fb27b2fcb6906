//! Several cameras on one layer: each extra view is culled and drawn on
//! its own, over the one field and simulation.

use super::common;
use glam::{Vec2, Vec3};
use sward::{Camera, DepthConvention, FrameInput, GpuContext, GrassLayer, LayerConfig, LayoutMaps, Targets, Terrain};
use wgpu::TextureFormat;

const SIZE: (u32, u32) = (64, 36);

fn target(ctx: &GpuContext, format: TextureFormat, label: &str) -> wgpu::Texture {
    ctx.device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width: SIZE.0,
            height: SIZE.1,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::COPY_SRC
            | wgpu::TextureUsages::TEXTURE_BINDING,
        view_formats: &[],
    })
}

fn input(camera: &Camera, time: f32) -> FrameInput {
    FrameInput {
        view: camera.view(),
        proj: camera.proj(SIZE.0 as f32 / SIZE.1 as f32),
        eye: camera.eye,
        time,
        dt: 1.0 / 30.0,
        ..Default::default()
    }
}

/// Fraction of grass-green pixels.
/// Share of the target the grass drew on (it is cleared to black and the
/// grass is all that is drawn; dry patches make some of it straw, not green).
fn green(ctx: &GpuContext, t: &wgpu::Texture) -> f32 {
    let px = sward::gpu::readback::read_rgba8(ctx, t).unwrap();
    let n = px.chunks(4).filter(|p| p[..3].iter().any(|&c| c > 8)).count();
    n as f32 / (SIZE.0 * SIZE.1) as f32
}

fn pass<'e>(enc: &'e mut wgpu::CommandEncoder, color: &wgpu::Texture, depth: &wgpu::Texture) -> wgpu::RenderPass<'e> {
    let (cv, dv) = (
        color.create_view(&Default::default()),
        depth.create_view(&Default::default()),
    );
    enc.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("views test pass"),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: &cv,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                store: wgpu::StoreOp::Store,
            },
        })],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: &dv,
            depth_ops: Some(wgpu::Operations {
                load: wgpu::LoadOp::Clear(1.0),
                store: wgpu::StoreOp::Store,
            }),
            stencil_ops: None,
        }),
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}

#[test]
fn each_view_is_culled_and_drawn_with_its_own_camera() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("each_view_is_culled_and_drawn_with_its_own_camera");
    let scene = common::scene_with(
        Terrain::flat(Vec2::splat(16.0)).unwrap(),
        LayoutMaps::uniform((16, 16), 1.0, Vec3::Y, 0.5),
    );
    let targets = Targets {
        color: TextureFormat::Rgba8UnormSrgb,
        depth: TextureFormat::Depth32Float,
        samples: 1,
        depth_convention: DepthConvention::Standard,
    };
    let mut config = LayerConfig::default();
    config.field.seed = seed;
    config.field.density = 6.0;
    let mut layer = GrassLayer::new(&ctx.device, &ctx.queue, None, &scene, targets, config).unwrap();
    let other = layer.add_view(targets).unwrap();
    let at_grass = Camera::look_at(Vec3::new(0.0, 2.0, -6.0), Vec3::new(0.0, 0.0, 2.0));
    let at_sky = Camera::look_at(Vec3::new(0.0, 2.0, -6.0), Vec3::new(0.0, 30.0, -5.0));
    assert!(
        layer.prepare_view(other, &input(&at_grass, 0.0)).is_err(),
        "an extra view is prepared after the frame"
    );
    let (color, depth) = (
        [
            target(&ctx, targets.color, "main colour"),
            target(&ctx, targets.color, "extra colour"),
        ],
        [
            target(&ctx, targets.depth, "main depth"),
            target(&ctx, targets.depth, "extra depth"),
        ],
    );
    for (frame, (main_cam, other_cam)) in [(&at_grass, &at_sky), (&at_sky, &at_grass)].into_iter().enumerate() {
        let t = frame as f32 / 30.0;
        layer.prepare(&input(main_cam, t)).unwrap();
        layer.prepare_view(other, &input(other_cam, t)).unwrap();
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        layer.record_compute(&mut enc).unwrap();
        layer.record_culling(&mut enc, None).unwrap();
        layer.record_view_culling(other, &mut enc, None).unwrap();
        layer.draw(&mut pass(&mut enc, &color[0], &depth[0])).unwrap();
        layer
            .draw_view(other, &mut pass(&mut enc, &color[1], &depth[1]))
            .unwrap();
        layer.end_frame(&mut enc).unwrap();
        ctx.queue.submit([enc.finish()]);
        let (main_green, other_green) = (green(&ctx, &color[0]), green(&ctx, &color[1]));
        let (grass, sky) = if frame == 0 {
            (main_green, other_green)
        } else {
            (other_green, main_green)
        };
        assert!(
            grass > 0.2,
            "frame {frame}: the view looking at the meadow shows {grass} grass"
        );
        assert!(
            sky < 0.01,
            "frame {frame}: the view looking at the sky shows {sky} grass"
        );
    }
    layer.remove_view(other).unwrap();
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    assert!(layer
        .draw_view(other, &mut pass(&mut enc, &color[1], &depth[1]))
        .is_err());
    assert!(layer.record_view_culling(other, &mut enc, None).is_err());
    // A new view takes the removed one's slot: the old id still names
    // nothing, the new one its own view.
    let again = layer.add_view(targets).unwrap();
    assert_ne!(again, other, "a reused slot gets a new generation");
    let e = layer.view_targets(other).unwrap_err().to_string();
    assert!(e.contains("removed"), "{e}");
    assert!(layer.prepare_view(other, &input(&at_grass, 0.0)).is_err());
    assert!(layer.remove_view(other).is_err());
    assert_eq!(layer.view_targets(again).unwrap(), &targets);
    layer.remove_view(again).unwrap();
}
