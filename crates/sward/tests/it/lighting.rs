//! Lighting volumes (§6.1): analytic checks, GPU bake against its CPU port,
//! SH evaluation, the cache.

use crate::common;
use glam::{Mat4, UVec3, Vec2, Vec3};
use sward::base::collider::{ColliderMesh, RigidTransform};
use sward::field::generate::{pcg, rand01};
use sward::lighting::env::EnvMap;
use sward::lighting::sh::{fibonacci_dir, ShRgb};
use sward::lighting::{self, cpu, LightingConfig};
use sward::scene::ground_mesh::GroundMesh;
use sward::scene::{Ground, Sky, StaticMesh};
use sward::{LayoutMaps, Scene, Terrain};

fn flat_scene() -> Scene {
    let mut s = common::scene_with(
        Terrain::flat(Vec2::splat(16.0)).unwrap(),
        LayoutMaps::uniform((4, 4), 1.0, Vec3::Y, 0.0),
    );
    s.statics.clear();
    s
}

fn config(res: UVec3, directions: u32, env: EnvMap) -> LightingConfig {
    LightingConfig {
        resolution: Some(res),
        directions,
        environment: Some(env),
        ..Default::default()
    }
}

/// Bakes on the GPU; returns params and planes.
fn bake(ctx: &sward::GpuContext, scene: &Scene, c: &LightingConfig) -> (lighting::BakeParams, Vec<[u32; 2]>) {
    let p = lighting::bake_params(scene, c).unwrap();
    let env = c.environment.clone().unwrap();
    let planes = lighting::bake_gpu(ctx, &p, scene, &env, &lighting::occluders(scene)).unwrap();
    (p, planes)
}

#[test]
fn open_voxel_under_uniform_sky_gets_full_ao_and_pi_l() {
    let Some(ctx) = common::gpu() else { return };
    let l = Vec3::new(0.8, 1.0, 1.3);
    let scene = flat_scene();
    let c = config(UVec3::new(4, 8, 4), 512, EnvMap::uniform(l));
    let (p, planes) = bake(&ctx, &scene, &c);
    // A voxel in the upper half: the ground blocks the lower hemisphere only.
    let (ao, sh) = lighting::decode_voxel(&p, &planes, [1, 6, 2]);
    assert!((ao - 1.0).abs() < 0.02, "AO {ao}");
    let e = sh.irradiance(Vec3::Y);
    let expected = l * std::f32::consts::PI;
    assert!(
        ((e - expected) / expected).abs().max_element() < 0.02,
        "E(up) {e} vs pi L {expected}"
    );
    // The CPU port says the same.
    let (cao, csh) = cpu::bake_voxel(
        &p,
        &scene.terrain,
        &c.environment.clone().unwrap(),
        &lighting::occluders(&scene),
        [1, 6, 2],
    );
    assert!((cao - 1.0).abs() < 0.02);
    assert!(((csh.irradiance(Vec3::Y) - expected) / expected).abs().max_element() < 0.02);
}

#[test]
fn valley_and_overhang_lower_the_ao() {
    let Some(ctx) = common::gpu() else { return };
    // A V-shaped valley along z: 6 m deep, plateaus either side.
    let res = 33;
    let heights: Vec<f32> = (0..res * res)
        .map(|k| {
            let x = (k % res) as f32 / (res - 1) as f32 * 32.0 - 16.0;
            (x.abs() * 1.5).min(6.0)
        })
        .collect();
    let mut scene = flat_scene();
    scene.terrain = Terrain::from_heights(Vec2::splat(-16.0), Vec2::splat(32.0), (res, res), heights).unwrap();
    // A slab 2 m above the plateau at x = 12.
    scene.statics.push(StaticMesh {
        name: "slab".into(),
        mesh: ColliderMesh::cuboid(Vec3::new(2.0, 0.2, 2.0)).unwrap(),
        transform: RigidTransform::at(Vec3::new(12.0, 8.0, 0.0)),
    });
    let c = config(UVec3::new(16, 8, 5), 128, EnvMap::uniform(Vec3::ONE));
    let (p, planes) = bake(&ctx, &scene, &c);
    let x_of = |x: f32| ((x + 16.0) / 32.0 * 16.0) as u32;
    let ao = |x: f32| lighting::decode_voxel(&p, &planes, [x_of(x), 0, 2]).0;
    let (valley, open, covered) = (ao(0.5), ao(-12.0), ao(12.0));
    assert!(
        valley < open - 0.2,
        "valley AO {valley} should be well below the open plateau's {open}"
    );
    assert!(
        covered < open - 0.2,
        "AO under the slab {covered} should be well below the open plateau's {open}"
    );
    assert!(open > 0.9, "open plateau AO {open}");
}

#[test]
fn gpu_bake_matches_cpu_reference() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("gpu_bake_matches_cpu_reference");
    let mut scene = common::scene_with(
        common::random_terrain(seed),
        LayoutMaps::uniform((4, 4), 1.0, Vec3::Y, 0.0),
    );
    scene.statics = vec![StaticMesh {
        name: "box".into(),
        mesh: ColliderMesh::cuboid(Vec3::new(1.5, 1.0, 2.0)).unwrap(),
        transform: RigidTransform::at(Vec3::new(1.0, scene.terrain.height(Vec2::new(1.0, 0.0)) + 0.5, 0.0)),
    }];
    assert_bake_matches_cpu(&ctx, &scene, &random_env(seed), UVec3::new(8, 4, 8), 64);
}

/// An environment of random brightness per direction, brighter above.
fn random_env(seed: u32) -> EnvMap {
    EnvMap::from_fn(64, |d| {
        let h = pcg(seed ^ (d.x.to_bits() ^ d.y.to_bits().rotate_left(11)));
        Vec3::new(0.5 + d.y.max(0.0), 0.6, 0.9 - 0.3 * d.x) * (0.8 + 0.4 * rand01(h))
    })
}

/// Bakes `scene` on the GPU and compares every voxel's AO, SH and sun
/// visibility with the CPU port.
fn assert_bake_matches_cpu(ctx: &sward::GpuContext, scene: &Scene, env: &EnvMap, res: UVec3, directions: u32) {
    let c = config(res, directions, env.clone());
    let (p, planes) = bake(ctx, scene, &c);
    let occ = lighting::occluders(scene);
    let (mut worst_ao, mut bad, mut sun_bad) = (0.0f32, 0, 0);
    for z in 0..res.z {
        for y in 0..res.y {
            for x in 0..res.x {
                let (gao, gsh) = lighting::decode_voxel(&p, &planes, [x, y, z]);
                let (cao, csh) = cpu::bake_voxel(&p, &scene.terrain, env, &occ, [x, y, z]);
                let (gsun, csun) = (
                    lighting::decode_sun(&p, &planes, [x, y, z]),
                    cpu::sun_visibility(&p, &scene.terrain, &occ, [x, y, z]),
                );
                worst_ao = worst_ao.max((gao - cao).abs());
                sun_bad += ((gsun - csun).abs() > 0.13) as u32;
                // f16 storage; a ray grazing an edge may go either way.
                let close = (gao - cao).abs() < 0.03
                    && gsh
                        .coeffs
                        .iter()
                        .zip(&csh.coeffs)
                        .all(|(a, b)| (*a - *b).abs().max_element() < 0.02 + 0.01 * b.abs().max_element());
                bad += !close as u32;
            }
        }
    }
    let voxels = res.x * res.y * res.z;
    // At most one voxel in 64 differs (256 voxels: 4).
    let allowed = voxels / 64;
    assert!(
        bad <= allowed,
        "{bad} of {voxels} voxels differ (worst AO difference {worst_ao})"
    );
    assert!(
        sun_bad <= allowed,
        "{sun_bad} of {voxels} voxels differ in sun visibility by more than one ray"
    );
}

/// A planet (an icosphere ground mesh) floating over the flat heightfield,
/// a box resting on its top, its sky `sky`.
fn planet_scene(centre: Vec3, radius: f32, sky: Sky) -> Scene {
    let mut scene = flat_scene();
    scene.ground = Some(Ground::new(GroundMesh::icosphere("planet", centre, radius, 3)).unwrap());
    scene.statics = vec![StaticMesh {
        name: "box".into(),
        mesh: ColliderMesh::cuboid(Vec3::new(1.0, 0.6, 1.2)).unwrap(),
        transform: RigidTransform::at(centre + Vec3::new(0.0, radius + 0.2, 0.0)),
    }];
    scene.lighting.sky = sky;
    scene
}

#[test]
fn gpu_bake_under_an_around_sky_matches_cpu_reference() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("gpu_bake_under_an_around_sky");
    let mut stream = common::random_stream(seed);
    let mut r = || stream() - 0.5;
    let centre = Vec3::new(r(), 7.0 + r(), r());
    // The sky's centre a little off the planet's: the bake must read it.
    let sky = Sky::Around {
        centre: centre + Vec3::new(r(), r(), r()),
    };
    let scene = planet_scene(centre, 4.0, sky);
    // A random environment that varies smoothly: each ray's direction is
    // turned into the sky's frame before its texel is chosen, and GPU and
    // CPU may round a direction on a texel's edge apart; where neighbouring
    // texels differ by little that costs little.
    let base = Vec3::new(0.4, 0.5, 0.6) + 0.4 * r();
    let (up_slope, x_slope) = (Vec3::new(r(), r(), r()) * 0.6, Vec3::new(r(), r(), r()) * 0.3);
    let env = EnvMap::from_fn(64, |d| base + up_slope * d.y + x_slope * d.x);
    assert_bake_matches_cpu(&ctx, &scene, &env, UVec3::new(6, 8, 6), 48);
}

#[test]
fn an_around_sky_lights_a_planets_underside_as_its_top() {
    let Some(ctx) = common::gpu() else { return };
    let (centre, radius) = (Vec3::new(0.0, 8.0, 0.0), 4.0);
    let env = EnvMap::sky(&Default::default());
    // (AO, irradiance along the voxel's up) just over the top and just
    // under the bottom of the planet, on the column through its centre.
    let top_and_bottom = |sky: Sky| {
        let scene = planet_scene(centre, radius, sky);
        let c = config(UVec3::new(5, 40, 5), 256, env.clone());
        let (p, planes) = bake(&ctx, &scene, &c);
        let size = Vec3::from_slice(&p.volume_size[..3]);
        let min = Vec3::from_slice(&p.volume_min[..3]);
        let voxel_y = |y: u32| min.y + (y as f32 + 0.5) / 40.0 * size.y;
        let column = |pick: &dyn Fn(f32) -> bool, up: Vec3| {
            let y = (0..40).filter(|&y| pick(voxel_y(y))).min_by(|&a, &b| {
                let d = |y: u32| (voxel_y(y) - centre.y).abs();
                d(a).total_cmp(&d(b))
            });
            let (ao, sh) = lighting::decode_voxel(&p, &planes, [2, y.expect("a voxel"), 2]);
            (ao, sh.irradiance(up).element_sum())
        };
        // Over the box on the planet's top, and under the bottom.
        let top = column(&|y| y > centre.y + radius + 1.2, Vec3::Y);
        let bottom = column(&|y| y < centre.y - radius - 0.2, Vec3::NEG_Y);
        (top, bottom)
    };
    let (top, bottom) = top_and_bottom(Sky::Above);
    assert!(
        bottom.0 < 0.4 && top.0 > 0.8,
        "world up: AO {} under the planet should be low, {} over it high",
        bottom.0,
        top.0
    );
    let (top, bottom) = top_and_bottom(Sky::Around { centre });
    assert!(
        bottom.0 > 0.9 && top.0 > 0.8,
        "an around sky: AO {} under the planet and {} over it should both be high",
        bottom.0,
        top.0
    );
    assert!(
        (bottom.1 / top.1 - 1.0).abs() < 0.15,
        "an around sky: irradiance {} toward the sky under the planet should match {} over it",
        bottom.1,
        top.1
    );
}

#[test]
fn sh_projection_and_gpu_evaluation_match_reference() {
    // Projection: a linear radiance L(w) = a + b.w is exact in L1; its
    // irradiance is pi a + (2 pi / 3) b.n.
    let (a, b) = (Vec3::new(0.7, 0.5, 0.2), Vec3::new(0.1, 0.3, -0.2));
    let n = 4096;
    let mut sh = ShRgb::default();
    for i in 0..n {
        let d = fibonacci_dir(i, n);
        sh.add(d, a + Vec3::splat(b.dot(d)), 4.0 * std::f32::consts::PI / n as f32);
    }
    for nrm in [Vec3::Y, Vec3::X, Vec3::new(0.3, -0.8, 0.5).normalize()] {
        let e = sh.irradiance(nrm);
        let expected = a * std::f32::consts::PI + Vec3::splat(2.0 * std::f32::consts::PI / 3.0 * b.dot(nrm));
        assert!(
            (e - expected).abs().max_element() < 1e-2,
            "E({nrm}) = {e}, expected {expected}"
        );
    }
    // Evaluation in WGSL against the Rust mirror on random coefficients.
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("sh_projection_and_gpu_evaluation");
    let mut stream = common::random_stream(seed);
    let mut r = || stream() * 2.0 - 1.0;
    let cases: Vec<(ShRgb, Vec3)> = (0..256)
        .map(|_| {
            let mut s = ShRgb::default();
            for c in &mut s.coeffs {
                *c = Vec3::new(r(), r(), r()) + Vec3::splat(2.0);
            }
            (s, Vec3::new(r(), r(), r()).normalize_or(Vec3::Y))
        })
        .collect();
    let data: Vec<[f32; 4]> = cases
        .iter()
        .flat_map(|(s, n)| {
            let ch = |k: usize| [s.coeffs[0][k], s.coeffs[1][k], s.coeffs[2][k], s.coeffs[3][k]];
            [ch(0), ch(1), ch(2), n.extend(0.0).to_array()]
        })
        .collect();
    let gpu = common::probe_vec4s(
        &ctx,
        &sward::shaders::SH_PROBE,
        None,
        bytemuck::cast_slice(&data),
        cases.len(),
        cases.len(),
    );
    for ((s, n), g) in cases.iter().zip(&gpu) {
        let e = s.irradiance(*n).max(Vec3::ZERO);
        assert!(
            (Vec3::from_slice(&g[..3]) - e).abs().max_element() < 1e-4,
            "gpu {g:?} cpu {e}"
        );
    }
}

#[test]
fn an_around_sky_turns_the_ambient_to_the_local_up() {
    let seed = common::fresh_seed("an_around_sky_turns_the_ambient");
    let mut stream = common::random_stream(seed);
    let mut r = || stream() * 2.0 - 1.0;
    let mut env = ShRgb::default();
    for c in &mut env.coeffs {
        *c = Vec3::new(r(), r(), r()) * 0.5;
    }
    env.coeffs[0] += Vec3::splat(2.0);
    // Looking along its up, every point of a planet sees the environment's
    // zenith, as a point on flat ground looks up (the sky's frame on the CPU).
    for _ in 0..64 {
        let up = Vec3::new(r(), r(), r()).normalize_or(Vec3::NEG_Y);
        let (seen, zenith) = (env.in_sky_frame(up).irradiance(up), env.irradiance(Vec3::Y));
        assert!(
            (seen - zenith).abs().max_element() < 1e-4,
            "up {up}: {seen} against the zenith's {zenith} (seed {seed})"
        );
        let (seen, nadir) = (env.in_sky_frame(up).irradiance(-up), env.irradiance(Vec3::NEG_Y));
        assert!(
            (seen - nadir).abs().max_element() < 1e-4,
            "down from {up}: {seen} against {nadir} (seed {seed})"
        );
    }
    // The lit passes' sky_sample on the GPU against that port, with a sky
    // around a random centre and with world up.
    let Some(ctx) = common::gpu() else { return };
    let centre = Vec3::new(r(), r(), r()) * 10.0;
    let cases: Vec<(Vec3, f32, Vec3)> = (0..256)
        .map(|_| {
            let p = centre + Vec3::new(r(), r(), r()) * 8.0;
            (p, 0.5 + 0.5 * r().abs(), Vec3::new(r(), r(), r()).normalize_or(Vec3::Y))
        })
        .collect();
    // The flat ambient (no volumes) turns alike: 0.6 + 0.4 n . up.
    for around in [true, false] {
        let lighting = sward::scene::Lighting {
            ambient: Vec3::new(0.3, 0.5, 0.7),
            sky: if around { Sky::Around { centre } } else { Sky::Above },
            ..Default::default()
        };
        let wind = Default::default();
        let mut frame =
            sward::render::FrameUniform::from_view_proj(Mat4::IDENTITY, Vec3::ZERO, &lighting, wind, false, 1);
        frame.ambient_model = 1;
        frame.environment_sh = std::array::from_fn(|ch| env.coeffs.map(|c| c[ch]));
        let gpu = sky_probe(&ctx, &frame, &cases);
        for ((p, ao, n), g) in cases.iter().zip(gpu.chunks(2)) {
            let up = if around { (*p - centre).normalize() } else { Vec3::Y };
            let e = (env.in_sky_frame(up).irradiance(*n) * *ao).max(Vec3::ZERO);
            assert!(
                (Vec3::from_slice(&g[0][..3]) - e).abs().max_element() < 1e-4,
                "around {around}, at {p} normal {n}: gpu {:?} cpu {e} (seed {seed})",
                g[0]
            );
            let flat = lighting.ambient * (0.6 + 0.4 * n.dot(up));
            assert!(
                (Vec3::from_slice(&g[1][..3]) - flat).abs().max_element() < 1e-5,
                "flat, around {around}, at {p} normal {n}: gpu {:?} cpu {flat} (seed {seed})",
                g[1]
            );
        }
    }
}

/// `sky_probe.wgsl` over `cases` (point, AO, normal) under `frame`: per
/// case the sky light and the flat ambient.
fn sky_probe(
    ctx: &sward::GpuContext,
    frame: &sward::render::FrameUniform,
    cases: &[(Vec3, f32, Vec3)],
) -> Vec<[f32; 4]> {
    let data: Vec<[f32; 4]> = cases
        .iter()
        .flat_map(|(p, ao, n)| [p.extend(*ao).to_array(), n.extend(0.0).to_array()])
        .collect();
    common::probe_vec4s(
        ctx,
        &sward::shaders::SKY_PROBE,
        Some(bytemuck::bytes_of(frame)),
        bytemuck::cast_slice(&data),
        cases.len(),
        2 * cases.len(),
    )
}

#[test]
fn cache_is_reused_and_a_bad_one_is_rebaked() {
    let Some(ctx) = common::gpu() else { return };
    let dir = std::env::temp_dir().join("sward-tests");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("lighting-{}.cache", std::process::id()));
    let _ = std::fs::remove_file(&path);
    let scene = flat_scene();
    let mut c = config(UVec3::new(4, 4, 4), 16, EnvMap::uniform(Vec3::ONE));
    c.cache = Some(path.clone());
    assert!(!lighting::bake(&ctx, &scene, &c).unwrap().from_cache, "first bake");
    assert!(
        lighting::bake(&ctx, &scene, &c).unwrap().from_cache,
        "second run uses the cache"
    );
    // Other inputs: rebaked, not trusted.
    let mut other = c.clone();
    other.directions = 17;
    assert!(!lighting::bake(&ctx, &scene, &other).unwrap().from_cache);
    // Corrupt data: rebaked.
    let mut bytes = std::fs::read(&path).unwrap();
    let last = bytes.len() - 1;
    bytes[last] ^= 0xff;
    std::fs::write(&path, &bytes).unwrap();
    let e = lighting::cache::load(&path, 0, &lighting::bake_params(&scene, &other).unwrap()).unwrap_err();
    assert!(e.to_string().contains("lighting cache"), "{e}");
    std::fs::write(&path, b"garbage").unwrap();
    assert!(
        !lighting::bake(&ctx, &scene, &c).unwrap().from_cache,
        "garbage is rebaked"
    );
    let _ = std::fs::remove_file(&path);
}

#[test]
fn hdr_environment_loads_and_bad_one_is_a_clear_error() {
    let dir = std::env::temp_dir().join("sward-tests");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("sky.hdr");
    let (w, h) = (16u32, 8u32);
    let mut f = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n".to_vec();
    f.extend_from_slice(format!("-Y {h} +X {w}\n").as_bytes());
    for y in 0..h {
        for _ in 0..w {
            // Upper half 1.0 (mantissa 128, exponent 129), lower half 0.
            f.extend_from_slice(if y < h / 2 {
                &[128, 128, 128, 129]
            } else {
                &[0, 0, 0, 0]
            });
        }
    }
    std::fs::write(&path, &f).unwrap();
    let env = EnvMap::load(&path).unwrap();
    assert!((env.radiance(Vec3::Y) - Vec3::ONE).abs().max_element() < 1e-6);
    assert_eq!(env.radiance(-Vec3::Y), Vec3::ZERO);
    std::fs::write(&path, b"#?RADIANCE\nFORMAT=bogus\n\n").unwrap();
    let e = EnvMap::load(&path).unwrap_err();
    assert!(e.to_string().contains("sky.hdr"), "{e}");
}

/// The unoccluded environment's SH (for the paper's AO x irradiance): a
/// uniform sky of radiance L gives E = pi L on any normal; a sky bright
/// only above gives more light facing up than facing down.
#[test]
fn environment_sh_gives_the_sky_irradiance() {
    use sward::lighting::{env::EnvMap, environment_sh};
    let l = glam::Vec3::new(0.3, 0.5, 0.9);
    let sh = environment_sh(&EnvMap::uniform(l), 2048);
    for n in [
        glam::Vec3::Y,
        glam::Vec3::X,
        -glam::Vec3::Z,
        glam::Vec3::new(0.6, -0.8, 0.0),
    ] {
        let e = sh.irradiance(n);
        assert!((e - l * std::f32::consts::PI).abs().max_element() < 0.01, "{n}: {e}");
    }
    let above = EnvMap::from_fn(64, |d| glam::Vec3::splat(d.y.max(0.0)));
    let sh = environment_sh(&above, 2048);
    assert!(sh.irradiance(glam::Vec3::Y).x > 4.0 * sh.irradiance(-glam::Vec3::Y).x.max(1e-3));
}
