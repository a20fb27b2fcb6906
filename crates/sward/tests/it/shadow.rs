//! The sun shadow map: the fitted light projection holds the view's slice
//! and every caster toward the sun, and a collider darkens the grass and
//! ground beneath it on the GPU.

use glam::Vec3;
use sward::render::shadow::fit_light;

/// Every point of the first `distance` metres of the view, and casters up
/// to 100 m above it toward the sun, land inside the map's clip volume.
#[test]
fn fitted_light_holds_the_view_slice_and_its_casters() {
    let scene = sward::Scene::default_scene(1);
    let seed = crate::common::fresh_seed("fitted_light_holds_the_view_slice");
    let mut rng = seed;
    let mut next = move || {
        rng = rng.wrapping_mul(747796405).wrapping_add(2891336453);
        (rng >> 8) as f32 / 16777216.0
    };
    for preset in &scene.cameras {
        let camera = scene.camera(&preset.name).unwrap();
        let vp = camera.view_proj(16.0 / 9.0);
        let sun = Vec3::new(next() - 0.5, 0.2 + next(), next() - 0.5).normalize();
        let m = fit_light(vp, camera.eye, sun, 60.0, 1024);
        let inv = vp.inverse();
        for _ in 0..200 {
            // A random point of the view frustum within 60 m of the eye.
            let ndc = Vec3::new(2.0 * next() - 1.0, 2.0 * next() - 1.0, 0.5);
            let dir = (inv.project_point3(ndc) - camera.eye).normalize();
            let p = camera.eye + dir * (60.0 * next());
            for q in [p, p + sun * 50.0 * next()] {
                let c = m * q.extend(1.0);
                let n = c.truncate() / c.w;
                assert!(
                    n.x.abs() <= 1.0 + 1e-4 && n.y.abs() <= 1.0 + 1e-4 && (-1e-4..=1.0 + 1e-4).contains(&n.z),
                    "{}: {q} maps to {n} (sun {sun})",
                    preset.name
                );
            }
        }
    }
}

/// Mean sRGB luminance of the middle quarter of an RGBA8 frame.
fn middle_luminance(rgba: &[u8], w: u32, h: u32) -> f64 {
    let (mut sum, mut n) = (0.0, 0.0);
    for y in h * 3 / 8..h * 5 / 8 {
        for x in w * 3 / 8..w * 5 / 8 {
            let p = &rgba[((y * w + x) * 4) as usize..];
            sum += 0.3 * p[0] as f64 + 0.59 * p[1] as f64 + 0.11 * p[2] as f64;
            n += 1.0;
        }
    }
    sum / n
}

/// A sphere hanging over a flat meadow shades the grass and ground where
/// the shadow map says its shadow falls; without shadows that spot is lit.
/// Mean luminance of the middle of a 48x48 frame of `scene` from `camera`.
fn spot_luminance(
    ctx: &sward::GpuContext,
    scene: &sward::Scene,
    camera: &sward::Camera,
    shadows: Option<sward::render::shadow::ShadowConfig>,
) -> f64 {
    let (w, h) = (48, 48);
    let images = sward::render::GrassImages::procedural(32, 4, 1).unwrap();
    let textures = images.upload(ctx);
    let fc = sward::FieldConfig {
        density: 12.0,
        ..Default::default()
    };
    let field = sward::Field::generate(ctx, scene, &fc, textures.layers).unwrap();
    let rc = sward::RendererConfig {
        width: w,
        height: h,
        msaa: 1,
    };
    let lc = sward::LayerConfig {
        shadows,
        ..crate::common::no_sim()
    };
    let (mut r, mut layer) = crate::common::host(ctx, scene, field, textures, rc, lc);
    crate::common::render(ctx, scene, &mut r, &mut layer, camera, 0.0, Default::default());
    middle_luminance(&r.read_rgba(ctx).unwrap(), w, h)
}

#[test]
fn a_mesh_shadows_the_grass_and_ground_beneath_it() {
    let Some(ctx) = crate::common::gpu() else { return };
    let mut scene = sward::Scene::default_scene(1);
    scene.terrain = sward::Terrain::flat(glam::Vec2::splat(16.0)).unwrap();
    scene.maps = sward::LayoutMaps::uniform((8, 8), 1.0, Vec3::Y, 0.5);
    scene.lighting.sun_direction = Vec3::new(0.6, 0.8, 0.0);
    let centre = Vec3::new(0.0, 3.0, 0.0);
    scene.statics = vec![sward::scene::StaticMesh {
        name: "sphere".into(),
        mesh: sward::base::collider::ColliderMesh::sphere(1.0, 16).unwrap(),
        transform: sward::base::collider::RigidTransform {
            translation: centre,
            ..Default::default()
        },
    }];
    // Where the sphere's centre casts on the ground, looked at from above.
    let spot = centre - scene.lighting.sun_direction * (centre.y / 0.8);
    let camera = sward::Camera::look_at(spot + Vec3::new(0.0, 2.5, 0.01), spot);
    let lit = spot_luminance(&ctx, &scene, &camera, None);
    let shadowed = spot_luminance(&ctx, &scene, &camera, Some(Default::default()));
    eprintln!("spot under the sphere: {shadowed:.1} with shadows, {lit:.1} without");
    assert!(
        shadowed < 0.75 * lit,
        "the shadow darkens the spot only to {shadowed:.1} of {lit:.1}"
    );
}

#[test]
fn a_ground_mesh_shadows_itself() {
    use sward::scene::ground_mesh::GroundMesh;
    let Some(ctx) = crate::common::gpu() else { return };
    let mut scene = sward::Scene::default_scene(1);
    scene.terrain = sward::Terrain::flat(glam::Vec2::splat(16.0)).unwrap();
    scene.maps = sward::LayoutMaps::uniform((8, 8), 1.0, Vec3::Y, 0.5);
    scene.lighting.sun_direction = Vec3::new(0.6, 0.8, 0.0);
    scene.statics.clear();
    // A meadow and, 3 m above it, a 2 m roof (grass on top): part of one ground mesh.
    let mut mesh = GroundMesh::grid("meadow", glam::Vec2::splat(-8.0), glam::Vec2::splat(16.0), 0.0, 8);
    let roof = GroundMesh::grid("roof", glam::Vec2::splat(-1.0), glam::Vec2::splat(2.0), 3.0, 1);
    let base = mesh.positions.len() as u32;
    mesh.positions.extend(&roof.positions);
    mesh.uvs.as_mut().unwrap().extend(roof.uvs.as_ref().unwrap());
    mesh.indices.extend(roof.indices.iter().map(|i| i + base));
    scene.ground = Some(sward::scene::Ground::new(mesh).unwrap());
    // The roof's shadow on the meadow, beside the ground under the roof.
    let spot = Vec3::new(0.0, 3.0, 0.0) - scene.lighting.sun_direction * (3.0 / 0.8);
    let camera = sward::Camera::look_at(spot + Vec3::new(0.0, 1.2, 0.01), spot);
    let lit = spot_luminance(&ctx, &scene, &camera, None);
    let shadowed = spot_luminance(&ctx, &scene, &camera, Some(Default::default()));
    eprintln!("spot in the roof's shadow: {shadowed:.1} with shadows, {lit:.1} without");
    assert!(
        shadowed < 0.75 * lit,
        "the roof's shadow darkens the spot only to {shadowed:.1} of {lit:.1}"
    );
}
