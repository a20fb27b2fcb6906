//! The shared WGSL wind and clump pose against their Rust mirrors.

use crate::common;
use glam::{Vec2, Vec3};
use sward::field::clump::{pack2x16float, pack_orientation};
use sward::{Clump, GpuContext, Wind};

fn gpu_corners(ctx: &GpuContext, clumps: &[Clump], wind: sward::base::wind::WindUniform) -> Vec<[f32; 4]> {
    let (wind, clump_bytes) = (bytemuck::bytes_of(&wind), bytemuck::cast_slice(clumps));
    common::probe_vec4s(
        ctx,
        &sward::shaders::POSE_PROBE,
        Some(wind),
        clump_bytes,
        clumps.len(),
        clumps.len() * 4,
    )
}

#[test]
fn wind_pose_gpu_matches_cpu() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("wind_pose_gpu_matches_cpu");
    let mut r = common::random_stream(seed);
    let clumps: Vec<Clump> = (0..2000)
        .map(|_| Clump {
            position: [r() * 200.0 - 100.0, r() * 10.0, r() * 200.0 - 100.0],
            // Any up vector: clumps on a mesh stand along its normal.
            orientation: pack_orientation(
                Vec3::new(r() - 0.5, r() - 0.3, r() - 0.5).normalize(),
                r() * std::f32::consts::TAU,
            ),
            size: pack2x16float(Vec2::new(0.2 + r(), 0.2 + r())),
            lean: pack2x16float(Vec2::new(r() - 0.5, r() - 0.5)),
            info: (r() * 4.0) as u32 | (((r() * 256.0) as u32) << 8),
            slot: u32::MAX,
        })
        .collect();
    for _ in 0..4 {
        let wind = Wind {
            direction: Vec2::new(r() - 0.5, r() - 0.5),
            strength: r() * 1.5,
        }
        .uniform(r() * 300.0);
        let gpu = gpu_corners(&ctx, &clumps, wind);
        for (i, c) in clumps.iter().enumerate() {
            let cpu = c.wind_corners(&wind);
            for k in 0..4 {
                let g = glam::Vec3::from_slice(&gpu[4 * i + k][..3]);
                assert!(
                    g.distance(cpu[k]) < 2e-3,
                    "clump {i} corner {k}: gpu {g} cpu {} (wind {wind:?})",
                    cpu[k]
                );
            }
        }
    }
}

#[test]
fn wind_moves_only_the_upper_vertices_and_keeps_length() {
    let seed = common::fresh_seed("wind_moves_only_the_upper_vertices");
    let c = Clump {
        position: [1.0, 0.5, -2.0],
        orientation: pack_orientation(Vec3::Y, 0.3),
        size: pack2x16float(Vec2::new(0.6, 0.5)),
        lean: pack2x16float(Vec2::new(0.1, 0.0)),
        info: (seed & 0xff) << 8,
        slot: u32::MAX,
    };
    let rest = c.rest_corners();
    let mut moved = 0.0f32;
    for t in 0..50 {
        let q = c.wind_corners(&Wind::default().uniform(t as f32 * 0.1));
        assert_eq!(q[0], rest[0]);
        assert_eq!(q[1], rest[1]);
        assert!(((q[2] - q[0]).length() - (rest[2] - rest[0]).length()).abs() < 1e-5);
        moved = moved.max(q[2].distance(rest[2]));
    }
    assert!(
        moved > 0.05,
        "the default wind should visibly move the tops, moved {moved} m"
    );
}
