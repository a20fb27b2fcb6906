//! Grass on a ground mesh (issue 17 item 1): GPU generation against its CPU
//! port, clumps along the normal of a sphere planet, a roof with grass on
//! top and none under it.

use crate::common;
use glam::{Vec2, Vec3};
use sward::field::generate::{pcg, rand01};
use sward::field::mesh::cpu;
use sward::scene::ground_mesh::{GroundMesh, LayoutMapping};
use sward::scene::{Ground, Sky};
use sward::{Clump, Field, FieldConfig, GpuContext, LayoutMaps, Scene, Terrain};

/// A scene whose grass grows on `mesh` (flat heightfield beneath it).
fn scene_on(mesh: GroundMesh, mapping: LayoutMapping, maps: LayoutMaps) -> Scene {
    let mut s = common::scene_with(Terrain::flat(Vec2::splat(16.0)).unwrap(), maps);
    s.statics.clear();
    s.ground = Some(Ground {
        mapping,
        ..Ground::new(mesh).unwrap()
    });
    s
}

/// A bumpy grid: every vertex raised by a random height (uvs kept).
fn bumpy_grid(seed: u32) -> GroundMesh {
    let mut g = GroundMesh::grid("bumpy grid", Vec2::splat(-10.0), Vec2::new(20.0, 16.0), 0.0, 12);
    let mut h = seed;
    for p in &mut g.positions {
        h = pcg(h);
        p.y += rand01(h) * 1.5;
    }
    GroundMesh::new("bumpy grid", g.positions, g.uvs, g.indices).unwrap()
}

fn gpu_and_cpu(ctx: &GpuContext, scene: &Scene, config: &FieldConfig) -> (Field, Vec<Clump>, Vec<Clump>) {
    let field = Field::generate(ctx, scene, config, 4).unwrap();
    let gpu = field.read_clumps(ctx).unwrap();
    let plan = field.mesh_plan().expect("a ground mesh field has a plan");
    let (counts, cpu) = cpu::generate(&field.params, plan, &scene.maps.packed(), &field.octree.tile_order);
    assert_eq!(counts.iter().sum::<u32>(), field.clump_count);
    (field, gpu, cpu)
}

#[test]
fn gpu_generation_on_a_mesh_matches_the_cpu_port() {
    let Some(ctx) = common::gpu() else { return };
    let mappings = [LayoutMapping::Uv, LayoutMapping::WorldXz, LayoutMapping::UvRepeat];
    for (round, mapping) in mappings.into_iter().enumerate() {
        let seed = common::fresh_seed("gpu_generation_on_a_mesh").wrapping_add(round as u32);
        let mut mesh = bumpy_grid(seed);
        // A sphere beside it: every direction of normal.
        let ball = GroundMesh::icosphere("ball", Vec3::new(4.0, 3.0, 2.0), 2.5, 2);
        let base = mesh.positions.len() as u32;
        mesh.positions.extend(&ball.positions);
        mesh.uvs.as_mut().unwrap().extend(ball.uvs.as_ref().unwrap());
        mesh.indices.extend(ball.indices.iter().map(|i| i + base));
        if mapping == LayoutMapping::UvRepeat {
            // Uvs over several repeats, negative ones among them.
            for uv in mesh.uvs.as_mut().unwrap() {
                *uv = *uv * Vec2::new(4.3, 3.1) - Vec2::new(1.6, 0.7);
            }
        }
        let mesh = GroundMesh::new("grid and ball", mesh.positions, mesh.uvs, mesh.indices).unwrap();
        let scene = scene_on(
            mesh,
            mapping,
            common::random_maps(seed ^ 0x5a, 48 + 17 * (round as u32 % 2)),
        );
        let config = FieldConfig {
            density: 5.0 + (seed % 5) as f32,
            tile_size: 2.5 + round as f32,
            seed,
            ..Default::default()
        };
        let (field, gpu, cpu) = gpu_and_cpu(&ctx, &scene, &config);
        assert!(gpu.len() > 200, "seed {seed}: only {} clumps", gpu.len());
        common::assert_matches_cpu(&gpu, &cpu, &format!("seed {seed}, {mapping:?}"));
        // Every clump's quad lies in its tile's bounds, whatever its normal.
        let wind = scene.wind.uniform(1.7);
        for leaf in field.octree.leaves() {
            let b = leaf.bounds;
            for c in &gpu[leaf.clumps.start as usize..leaf.clumps.end as usize] {
                for p in c.rest_corners().into_iter().chain(c.wind_corners(&wind)) {
                    assert!(b.contains_point(p), "seed {seed}: corner {p} outside its leaf {b:?}");
                }
            }
        }
    }
}

#[test]
fn clumps_on_a_sphere_planet_stand_along_its_normal() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("clumps_on_a_sphere_planet");
    let (centre, radius) = (Vec3::new(1.0, 30.0, -2.0), 12.0);
    let planet = GroundMesh::icosphere("planet", centre, radius, 4);
    let maps = LayoutMaps::uniform((8, 8), 1.0, Vec3::Y, 0.3);
    let scene = scene_on(planet, LayoutMapping::Uv, maps);
    let config = FieldConfig {
        density: 3.0,
        seed,
        ..Default::default()
    };
    let field = Field::generate(&ctx, &scene, &config, 4).unwrap();
    let clumps = field.read_clumps(&ctx).unwrap();
    // 4 pi r^2 * density candidates, all accepted at full extent.
    let expected = 4.0 * std::f32::consts::PI * radius * radius * config.density;
    assert!(
        (clumps.len() as f32 / expected - 1.0).abs() < 0.03,
        "{} clumps for {expected}",
        clumps.len()
    );
    let mut below = 0;
    for (i, c) in clumps.iter().enumerate() {
        let radial = (c.root() - centre).normalize();
        // Facets of a 4-times split icosahedron are within 3 degrees of the sphere.
        assert!(c.up().dot(radial) > 0.998, "clump {i}: up {} radial {radial}", c.up());
        assert!(
            (c.root().distance(centre) - radius).abs() < 0.05,
            "clump {i} off the surface"
        );
        let q = c.rest_corners();
        let height = (0.5 * (q[2] + q[3]) - c.root()).dot(radial);
        assert!(height > 0.5 * c.size().y, "clump {i} does not stand out of the planet");
        below += (c.root().y < centre.y) as usize;
    }
    // Grass all round, the underside too.
    let share = below as f32 / clumps.len() as f32;
    assert!((share - 0.5).abs() < 0.05, "{share} of the clumps below the equator");
}

#[test]
fn clumps_on_a_coarse_planet_stand_along_the_sphere_and_on_flat_facets_do_not() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("clumps_on_a_coarse_planet");
    // Twice split: 320 facets, up to about 10 degrees off the sphere.
    let (centre, radius) = (Vec3::new(-3.0, 20.0, 1.0), 8.0);
    let planet = GroundMesh::icosphere("coarse planet", centre, radius, 2);
    let config = FieldConfig {
        density: 4.0,
        seed,
        ..Default::default()
    };
    let worst = |smooth_angle: f32| {
        let mut scene = scene_on(
            planet.clone(),
            LayoutMapping::Uv,
            LayoutMaps::uniform((8, 8), 1.0, Vec3::Y, 0.3),
        );
        scene.ground.as_mut().unwrap().smooth_angle = smooth_angle;
        let (_, gpu, cpu) = gpu_and_cpu(&ctx, &scene, &config);
        assert!(gpu.len() > 2000, "seed {seed}: {} clumps", gpu.len());
        common::assert_matches_cpu(&gpu, &cpu, &format!("seed {seed}, smooth angle {smooth_angle}"));
        gpu.iter()
            .map(|c| {
                c.up()
                    .dot((c.root() - centre).normalize())
                    .clamp(-1.0, 1.0)
                    .acos()
                    .to_degrees()
            })
            .fold(0.0f32, f32::max)
    };
    // The corner normals are the sphere's, so the interpolated one is the
    // radial direction up to the split midpoints' normalization and the
    // orientation word's precision.
    let smooth = worst(sward::scene::DEFAULT_SMOOTH_ANGLE);
    assert!(
        smooth < 1.0,
        "seed {seed}: a clump stands {smooth} degrees off the sphere"
    );
    let flat = worst(0.0);
    assert!(
        flat > 6.0,
        "seed {seed}: flat facets, yet every clump within {flat} degrees of the sphere"
    );
}

/// Clumps whose root lies over the house's footprint (inside its walls).
fn over_footprint(c: &Clump, half: f32) -> bool {
    c.position[0].abs() < half - 0.01 && c.position[2].abs() < half - 0.01
}

#[test]
fn grass_grows_on_a_roof_and_not_under_it() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("grass_grows_on_a_roof");
    // A 6 m house, 3 m high, standing on a 20 m grid; its floor faces down.
    let (half, wall) = (3.0, 3.0);
    let mut mesh = GroundMesh::grid("ground", Vec2::splat(-10.0), Vec2::splat(20.0), 0.0, 20);
    mesh.uvs = None;
    let house = GroundMesh::house("house", Vec2::ZERO, 0.0, 2.0 * half, wall);
    let base = mesh.positions.len() as u32;
    mesh.positions.extend(&house.positions);
    mesh.indices.extend(house.indices.iter().map(|i| i + base));
    let mesh = GroundMesh::new("ground and house", mesh.positions, None, mesh.indices).unwrap();
    let maps = LayoutMaps::uniform((8, 8), 1.0, Vec3::Y, 0.2);
    let config = FieldConfig {
        density: 6.0,
        seed,
        ..Default::default()
    };
    for max_slope in [90.0, 45.0] {
        let mut scene = scene_on(mesh.clone(), LayoutMapping::WorldXz, maps.clone());
        scene.ground.as_mut().unwrap().max_slope = max_slope;
        let field = Field::generate(&ctx, &scene, &config, 4).unwrap();
        let clumps = field.read_clumps(&ctx).unwrap();
        let roof_clump = |c: &&Clump| (c.position[1] - wall).abs() < 1e-3 && over_footprint(c, half);
        let on_roof = clumps.iter().filter(roof_clump).count();
        let roof = 4.0 * half * half * config.density;
        assert!(
            (on_roof as f32 / roof - 1.0).abs() < 0.15,
            "max slope {max_slope}: {on_roof} clumps on the roof for {roof}"
        );
        // Over the footprint only: a wall clump may root within a millimetre
        // of the wall's top edge (seed 1678712400 has one) and stands sideways.
        assert!(clumps.iter().filter(roof_clump).all(|c| c.up().y > 0.9999));
        let under: Vec<_> = clumps
            .iter()
            .filter(|c| over_footprint(c, half) && c.position[1] < wall - 1e-3)
            .collect();
        assert!(
            under.is_empty(),
            "max slope {max_slope}: {} clumps under the roof: {:?}",
            under.len(),
            under[0]
        );
        let on_walls = clumps.iter().filter(|c| c.up().y.abs() < 0.01).count();
        if max_slope == 90.0 {
            assert!(on_walls > 100, "{on_walls} clumps on the walls");
        } else {
            assert_eq!(on_walls, 0, "clumps on walls steeper than {max_slope} degrees");
        }
        assert!(
            clumps.iter().all(|c| c.up().y > -1e-3),
            "no clump hangs from an overhang"
        );
        // Outside the house the ground is grown as usual.
        let outside = clumps
            .iter()
            .filter(|c| c.position[1].abs() < 1e-3 && !over_footprint(c, half + 0.02))
            .count();
        let expected = (400.0 - 36.0) * config.density;
        assert!(
            (outside as f32 / expected - 1.0).abs() < 0.1,
            "{outside} clumps around the house for {expected}"
        );
    }
}

/// The error of a scene file in `dir` (its meshes beside it).
fn scene_error(dir: &std::path::Path, text: &str) -> String {
    use sward::scene::file::{parse, Overrides};
    match parse(text, "test.toml", dir, &Overrides::default()) {
        Ok(_) => panic!("{text:?} should not load"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_ground_meshes_are_errors_naming_the_file_and_what_is_wrong() {
    let dir = std::env::temp_dir().join(format!("sward-ground-mesh-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let write = |name: &str, text: &str| std::fs::write(dir.join(name), text).unwrap();
    write("empty.obj", "# nothing here\nv 0 0 0\n");
    write("line.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 0 1\nf 1 2 4\nf 1 2 3\n");
    write("nan.obj", "v 0 0 0\nv 1 nan 0\nv 0 0 1\nf 1 3 2\n");
    write("plain.obj", "v 0 0 0\nv 1 0 0\nv 0 0 1\nf 1 3 2\n");
    let scene = |mesh: &str, extra: &str| format!("[terrain]\nsize = 16.0\nmesh = \"{mesh}\"\n{extra}");
    let cases = [
        (scene("missing.obj", ""), &["terrain.mesh", "missing.obj"][..]),
        (scene("empty.obj", ""), &["terrain.mesh", "empty.obj", "no triangles"]),
        (
            scene("line.obj", ""),
            &["terrain.mesh", "line.obj", "triangle 1", "degenerate"],
        ),
        (
            scene("nan.obj", ""),
            &["terrain.mesh", "nan.obj", "line 2", "vertex 2", "not finite"],
        ),
        (
            scene("plain.obj", "mapping = \"uv\"\n"),
            &["terrain.mapping", "plain.obj", "texture coordinates"],
        ),
        (
            scene("plain.obj", "stream = true\n"),
            &["terrain.stream", "heightfields"],
        ),
        (scene("plain.obj", "max_slope = 200.0\n"), &["terrain.max_slope", "200"]),
        (scene("plain.obj", "mapping = \"sideways\"\n"), &["mapping", "sideways"]),
        (
            scene("plain.obj", "[lighting]\nsky_centre = [0.0, 1.0, 0.0]\n"),
            &["lighting.sky_centre", "around"],
        ),
        (
            scene(
                "plain.obj",
                "[lighting]\nsky = \"around\"\nsky_centre = [0.0, inf, 0.0]\n",
            ),
            &["lighting.sky_centre", "finite"],
        ),
        (
            "[terrain]\nsize = 16.0\n[lighting]\nsky = \"around\"\n".to_string(),
            &["lighting.sky", "ground mesh"],
        ),
        (scene("plain.obj", "[lighting]\nsky = \"inside\"\n"), &["sky", "inside"]),
    ];
    for (text, words) in cases {
        let e = scene_error(&dir, &text);
        for w in words {
            assert!(e.contains(w), "{text:?}: {e:?} should name {w:?}");
        }
    }
    // A good one loads, the heightfield flat at its lowest point.
    let ok = sward::scene::file::parse(
        &scene("plain.obj", "mesh_scale = 2.0\n"),
        "ok.toml",
        &dir,
        &Default::default(),
    )
    .unwrap();
    let g = ok.scene.ground.as_ref().expect("a ground mesh");
    assert_eq!((g.mesh.triangle_count(), g.mapping), (1, LayoutMapping::WorldXz));
    assert_eq!(g.mesh.bounds().max, Vec3::new(2.0, 0.0, 2.0));
    assert_eq!(ok.scene.lighting.sky, Sky::Above);
    // An around sky surrounds the mesh's centre unless told otherwise.
    let around = |extra: &str| {
        let text = scene(
            "plain.obj",
            &format!("mesh_scale = 2.0\n[lighting]\nsky = \"around\"\n{extra}"),
        );
        sward::scene::file::parse(&text, "around.toml", &dir, &Default::default())
            .unwrap()
            .scene
            .lighting
            .sky
    };
    assert_eq!(
        around(""),
        Sky::Around {
            centre: Vec3::new(1.0, 0.0, 1.0)
        }
    );
    assert_eq!(
        around("sky_centre = [0.0, -5.0, 2.0]\n"),
        Sky::Around {
            centre: Vec3::new(0.0, -5.0, 2.0)
        }
    );
    std::fs::remove_dir_all(&dir).ok();
    // A mesh that would split into too many triangles is refused before splitting.
    let huge = GroundMesh::grid("huge", Vec2::splat(-5000.0), Vec2::splat(10000.0), 0.0, 1);
    let small_tiles = FieldConfig {
        tile_size: 0.5,
        ..Default::default()
    };
    // Uvs repeating so often that a triangle's map coordinates would overflow.
    let mut dense = GroundMesh::grid("dense uvs", Vec2::splat(-1.0), Vec2::splat(2.0), 0.0, 1);
    for uv in dense.uvs.as_mut().unwrap() {
        *uv *= 500.0;
    }
    let g = Ground {
        mapping: LayoutMapping::UvRepeat,
        ..Ground::new(dense).unwrap()
    };
    let e = sward::field::mesh::MeshPlan::new(&g, &[], (256, 256), &FieldConfig::default()).unwrap_err();
    assert!(
        e.to_string().contains("dense uvs") && e.to_string().contains("repeats of the 256x256 layout maps"),
        "{e}"
    );
    let e = sward::field::mesh::MeshPlan::new(&Ground::new(huge).unwrap(), &[], (8, 8), &small_tiles).unwrap_err();
    assert!(
        e.to_string().contains("huge") && e.to_string().contains("larger tiles"),
        "{e}"
    );
}

#[test]
fn repeating_uvs_tile_the_maps_and_clamped_uvs_do_not() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("repeating_uvs");
    // A 16 m strip whose u runs 0..4; the maps grow grass on their left half.
    // Its 3.2 m quads (not split with 8 m tiles) span the seams at u = 1, 2, 3.
    let mut strip = GroundMesh::grid("strip", Vec2::new(-8.0, -2.0), Vec2::new(16.0, 4.0), 0.0, 5);
    for uv in strip.uvs.as_mut().unwrap() {
        uv.x *= 4.0;
    }
    let maps = LayoutMaps::from_fn((16, 16), |uv| (if uv.x < 0.5 { 1.0 } else { 0.0 }, Vec3::Y, 0.2));
    let config = FieldConfig {
        density: 8.0,
        tile_size: 8.0,
        seed,
        ..Default::default()
    };
    // Each clump's distance along the strip (0..16 m); u = d / 4.
    let along = |mapping| {
        let scene = scene_on(strip.clone(), mapping, maps.clone());
        let (_, gpu, cpu) = gpu_and_cpu(&ctx, &scene, &config);
        common::assert_matches_cpu(&gpu, &cpu, &format!("seed {seed}, {mapping:?}"));
        gpu.iter().map(|c| c.position[0] + 8.0).collect::<Vec<f32>>()
    };
    // Grass where frac(u) < 0.5: d mod 4 in 0..2; 5 cm of margin at the
    // stripes' edges, where a root and the texel under it may straddle one.
    let repeat = along(LayoutMapping::UvRepeat);
    for stripe in 0..4 {
        let lo = stripe as f32 * 4.0;
        let n = repeat.iter().filter(|&&d| d > lo + 0.05 && d < lo + 1.95).count();
        assert!(
            n > 30,
            "seed {seed}: repeat: {n} clumps on stripe {stripe} (about 60 expected)"
        );
        let bare = repeat.iter().filter(|&&d| d > lo + 2.05 && d < lo + 3.95).count();
        assert_eq!(
            bare,
            0,
            "seed {seed}: repeat: clumps between stripes {stripe} and {}",
            stripe + 1
        );
    }
    // Clamped, u > 1 reads the maps' right edge (bare): grass only at d < 2.
    let clamp = along(LayoutMapping::Uv);
    assert!(clamp.iter().filter(|&&d| d < 1.95).count() > 30, "seed {seed}: clamp");
    assert!(
        clamp.iter().all(|&d| d < 2.05),
        "seed {seed}: clamped uvs grow past u = 0.5"
    );
}

#[test]
fn the_shipped_planet_loads_with_its_ground_mesh() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/planet.toml");
    let s = sward::scene::file::load(&path).unwrap();
    let g = s.scene.ground.as_ref().expect("planet.toml grows on a mesh");
    assert_eq!(g.mesh.triangle_count(), 5120);
    let low = g.mesh.bounds().min.y;
    assert!((s.scene.terrain.height(Vec2::ZERO) - low).abs() < 1e-5);
    assert!(s.field.stream.is_none());
    // The ball rolls on the planet's top, pressing into the grass: its
    // lowest point stays within 0.3 m of the surface all along its path
    // (on the flat heightfield under the planet it flew 3 m over its side).
    let ball = &s.scene.colliders[0];
    for k in 0..=40 {
        let t = ball.keys.last().unwrap().0 * k as f32 / 40.0;
        let c = ball.transform(s.scene.rest_terrain(), t).translation;
        let surface = g.top.height(Vec2::new(c.x, c.z));
        let gap = c.y - 1.2 - surface;
        assert!(gap.abs() < 0.3, "at {t} s the ball's bottom is {gap} m off the planet");
    }
}

#[test]
fn collisions_on_a_slope_match_the_cpu_port_and_keep_blades_above_the_surface() {
    use crate::collision::{cpu_colliders, meshes_by_clump, replay_and_compare, sim_with};
    use glam::Quat;
    use sward::base::collider::{ColliderMesh, RigidTransform};
    use sward::SimConfig;
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("collisions_on_a_slope");
    // A 12 m plane tilted 35 degrees about z: every clump stands off the vertical.
    let tilt = Quat::from_rotation_z(35f32.to_radians());
    let mut plane = GroundMesh::grid("slope", Vec2::splat(-6.0), Vec2::splat(12.0), 0.0, 6);
    for p in &mut plane.positions {
        *p = tilt * *p;
    }
    let up = tilt * Vec3::Y;
    let scene = scene_on(
        plane,
        LayoutMapping::Uv,
        LayoutMaps::uniform((16, 16), 1.0, Vec3::Y, 0.5),
    );
    let config = FieldConfig {
        density: 20.0,
        tile_size: 2.0,
        seed,
        ..Default::default()
    };
    let field = Field::generate(&ctx, &scene, &config, 4).unwrap();
    let sim_config = SimConfig {
        recover_duration: 0.3,
        ..Default::default()
    };
    // A ball rolling down the slope, sunk 0.3 m into it, and a box lying on it.
    let shapes = vec![
        (ColliderMesh::sphere(0.6, 12).unwrap(), RigidTransform::default()),
        (
            ColliderMesh::cuboid(Vec3::new(0.7, 0.3, 0.5)).unwrap(),
            RigidTransform::default(),
        ),
    ];
    let (mut sim, ids) = sim_with(&ctx, &field, sim_config, shapes);
    let verts = (sim_config.rows * sim_config.cols) as usize;
    let (mut compared, mut mismatched, mut contacts) = (0, 0, 0);
    let dt = 1.0 / 30.0;
    for frame in 0..20 {
        let t = frame as f32 * dt;
        let along = tilt * Vec3::new(-3.0 + 4.0 * t, 0.0, -1.0);
        let ball = RigidTransform {
            translation: along + up * 0.3,
            ..Default::default()
        };
        let lying = RigidTransform {
            rotation: tilt,
            translation: tilt * Vec3::new(1.5, 0.0, 2.0 - 2.0 * t) + up * 0.1,
            ..Default::default()
        };
        sim.set_transform(ids[0], ball).unwrap();
        sim.set_transform(ids[1], lying).unwrap();
        let before = field.read_clumps(&ctx).unwrap();
        let trails = field.read_trails(&ctx).unwrap();
        let cpu_meshes = meshes_by_clump(&before, &sim.read_pool(&ctx).unwrap(), verts);
        contacts += sim.step(&ctx, &field, &scene.wind, t, dt).unwrap().contacts;
        let colliders = cpu_colliders(&ctx, &sim, &ids);
        let (c, m) = replay_and_compare(
            &ctx,
            &field,
            &sim,
            (&before, &trails),
            cpu_meshes,
            (&colliders, None),
            verts,
        );
        compared += c;
        mismatched += m;
    }
    assert!(
        contacts > 100 && compared > 100,
        "{contacts} contacts, {compared} meshes compared"
    );
    assert!(
        mismatched as f32 <= 0.005 * compared as f32,
        "{mismatched} of {compared} refined meshes differ from the CPU port"
    );
    // Blades stay above the slope along its normal, not above the root's
    // height: every free refined vertex lies at least the ground clearance
    // over it (the springs once dragged unpushed ones under it).
    let clumps = field.read_clumps(&ctx).unwrap();
    let meshes = meshes_by_clump(&clumps, &sim.read_pool(&ctx).unwrap(), verts);
    assert!(meshes.len() > 20, "{} deformed clumps", meshes.len());
    for (i, m) in &meshes {
        let c = &clumps[*i as usize];
        assert!(c.up().dot(up) > 0.9999, "clump {i} stands along the slope's normal");
        let clearance = sward::shaders::constants::GROUND_CLEARANCE;
        for (k, v) in m.vertices.iter().enumerate().skip(sim_config.cols as usize) {
            let h = (*v - c.root()).dot(c.up());
            assert!(h > clearance - 1e-3, "clump {i} vertex {k}: {h} m over the slope");
        }
    }
}

/// A unit quad facing +y (positions, uvs, u16 indices) as one glTF buffer.
fn quad_buffer() -> Vec<u8> {
    let p: [[f32; 3]; 4] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 1.0], [0.0, 0.0, 1.0]];
    let uv: [[f32; 2]; 4] = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    let idx: [u16; 6] = [0, 3, 1, 1, 3, 2];
    let mut b: Vec<u8> = bytemuck::cast_slice(&p).to_vec();
    b.extend_from_slice(bytemuck::cast_slice(&uv));
    b.extend_from_slice(bytemuck::cast_slice(&idx));
    // Normals leaning toward +x, so the mirrored node's lean toward -x.
    b.extend_from_slice(bytemuck::cast_slice(&[[0.6f32, 0.8, 0.0]; 4]));
    b
}

/// The quad's glTF JSON: drawn by a node moved 10 m along x and stretched
/// twice along it (its normals lean less), and by a node mirrored in x (its
/// faces must stay facing up, its normals mirrored); `uri` for the buffer.
fn quad_json(uri: Option<String>) -> String {
    let uri = uri.map_or(String::new(), |u| format!("\"uri\": \"{u}\", "));
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0,
  "scenes": [{{"nodes": [0, 1]}}],
  "nodes": [{{"mesh": 0, "translation": [10, 0, 0], "scale": [2, 1, 1]}}, {{"mesh": 0, "scale": [-1, 1, 1]}}],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0, "TEXCOORD_0": 1, "NORMAL": 3}}, "indices": 2}}]}}],
  "buffers": [{{{uri}"byteLength": 140}}],
  "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": 48}},
    {{"buffer": 0, "byteOffset": 48, "byteLength": 32}},
    {{"buffer": 0, "byteOffset": 80, "byteLength": 12}},
    {{"buffer": 0, "byteOffset": 92, "byteLength": 48}}],
  "accessors": [
    {{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [1, 0, 1]}},
    {{"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"}},
    {{"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}},
    {{"bufferView": 3, "componentType": 5126, "count": 4, "type": "VEC3"}}]}}"#
    )
}

/// A binary glTF: the JSON chunk and the BIN chunk, each padded to 4 bytes.
fn glb(json: &str, bin: &[u8]) -> Vec<u8> {
    let mut j = json.as_bytes().to_vec();
    j.resize(j.len().div_ceil(4) * 4, b' ');
    let mut b = bin.to_vec();
    b.resize(b.len().div_ceil(4) * 4, 0);
    let total = 12 + 8 + j.len() + 8 + b.len();
    let mut out = Vec::new();
    for w in [0x4654_6c67u32, 2, total as u32, j.len() as u32, 0x4E4F_534A] {
        out.extend_from_slice(&w.to_le_bytes());
    }
    out.extend_from_slice(&j);
    out.extend_from_slice(&(b.len() as u32).to_le_bytes());
    out.extend_from_slice(&0x004E_4942u32.to_le_bytes());
    out.extend_from_slice(&b);
    out
}

#[test]
fn gltf_ground_meshes_load_placed_by_their_nodes() {
    use base64::Engine;
    let dir = std::env::temp_dir().join(format!("sward-gltf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bin = quad_buffer();
    let data = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&bin)
    );
    std::fs::write(dir.join("embedded.gltf"), quad_json(Some(data))).unwrap();
    std::fs::write(dir.join("quad.bin"), &bin).unwrap();
    std::fs::write(dir.join("external.gltf"), quad_json(Some("quad.bin".into()))).unwrap();
    std::fs::write(dir.join("binary.glb"), glb(&quad_json(None), &bin)).unwrap();
    for name in ["embedded.gltf", "external.gltf", "binary.glb"] {
        let m = GroundMesh::from_file(&dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(m.triangle_count(), 4, "{name}");
        assert!(
            (0..4).all(|t| m.normal(t).y > 0.9999),
            "{name}: every face up, the mirrored ones too"
        );
        let b = m.bounds();
        assert_eq!(
            (b.min, b.max),
            (Vec3::new(-1.0, 0.0, 0.0), Vec3::new(12.0, 0.0, 1.0)),
            "{name}"
        );
        assert!((m.total_area() - 3.0).abs() < 1e-6, "{name}");
        let uvs = m.uvs.as_ref().expect("TEXCOORD_0 kept");
        assert_eq!(uvs[2], Vec2::new(1.0, 1.0), "{name}: glTF uvs as they are");
        // NORMAL kept, placed by the node through the inverse transpose:
        // the stretched node's lean half as far, the mirrored node's the
        // other way.
        let normals = m.normals.as_ref().expect("NORMAL kept");
        for (p, n) in m.positions.iter().zip(normals) {
            let want = if p.x <= 0.0 {
                Vec3::new(-0.6, 0.8, 0.0)
            } else {
                Vec3::new(0.3, 0.8, 0.0).normalize()
            };
            assert!(n.abs_diff_eq(want, 1e-6), "{name}: normal {n} at {p}");
        }
    }
    // Bad files name themselves and the fault.
    std::fs::write(dir.join("broken.gltf"), "{\"asset\": ").unwrap();
    std::fs::write(dir.join("nobin.gltf"), quad_json(Some("missing.bin".into()))).unwrap();
    std::fs::write(dir.join("mesh.stl"), "solid").unwrap();
    for (name, words) in [
        ("broken.gltf", &["broken.gltf", "not valid glTF"][..]),
        ("nobin.gltf", &["nobin.gltf", "missing.bin"]),
        ("mesh.stl", &["mesh.stl", ".obj, .gltf or .glb"]),
    ] {
        let e = GroundMesh::from_file(&dir.join(name)).unwrap_err().to_string();
        assert!(words.iter().all(|w| e.contains(w)), "{name}: {e}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn no_grass_grows_under_a_static_mesh_on_a_ground_mesh() {
    use sward::base::collider::{ColliderMesh, RigidTransform};
    use sward::scene::StaticMesh;
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("no_grass_under_a_static_on_a_mesh");
    let ground = GroundMesh::grid("ground", Vec2::splat(-8.0), Vec2::splat(16.0), 0.0, 4);
    let mut scene = scene_on(
        ground,
        LayoutMapping::WorldXz,
        LayoutMaps::uniform((8, 8), 1.0, Vec3::Y, 0.3),
    );
    // A 3 m x 2 m slab 0.5 m thick lying on the ground, off the triangles' edges.
    let (centre, half) = (Vec3::new(1.3, 0.25, -0.7), Vec3::new(1.5, 0.25, 1.0));
    scene.statics.push(StaticMesh {
        name: "slab".into(),
        mesh: ColliderMesh::cuboid(half).unwrap(),
        transform: RigidTransform {
            translation: centre,
            ..Default::default()
        },
    });
    let config = FieldConfig {
        density: 12.0,
        seed,
        ..Default::default()
    };
    let field = Field::generate(&ctx, &scene, &config, 4).unwrap();
    let clumps = field.read_clumps(&ctx).unwrap();
    let offset = |c: &Clump| (Vec2::new(c.position[0] - centre.x, c.position[2] - centre.z)).abs();
    // Sub-triangles of the 2 m triangles are 0.5 m across: within half a
    // metre of the slab's border either may happen.
    let inside = clumps
        .iter()
        .filter(|c| offset(c).cmplt(Vec2::new(half.x, half.z) - 0.55).all())
        .count();
    assert_eq!(inside, 0, "clumps under the slab");
    let border = clumps
        .iter()
        .filter(|c| {
            let o = offset(c);
            o.cmplt(Vec2::new(half.x, half.z) + 0.6).all() && !o.cmplt(Vec2::new(half.x, half.z) + 0.05).all()
        })
        .count();
    assert!(border > 30, "{border} clumps just outside the slab");
    let expected = (256.0 - 4.0 * half.x * half.z) * config.density;
    assert!(
        (clumps.len() as f32 / expected - 1.0).abs() < 0.1,
        "{} clumps for {expected}",
        clumps.len()
    );
}
