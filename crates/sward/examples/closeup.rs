//! Renders a ball resting in a flat meadow from close by, with and without
//! the collision system, to look at the deformation.
use glam::{Vec2, Vec3};
use sward::base::collider::{ColliderMesh, RigidTransform};
use sward::render::GrassImages;
use sward::*;

fn layer(ctx: &GpuContext, scene: &Scene, r: &Renderer, sim: Option<SimConfig>) -> Result<GrassLayer> {
    let textures = GrassImages::procedural(128, sward::render::textures::DEFAULT_LAYERS, 1)?.upload(ctx);
    let field = Field::generate(ctx, scene, &FieldConfig::default(), textures.layers)?;
    let config = LayerConfig {
        sim,
        ..Default::default()
    };
    GrassLayer::from_parts(ctx, scene, field, textures, r.layer_targets(), config)
}

fn main() -> Result<()> {
    let ctx = GpuContext::new_headless()?;
    let mut scene = Scene::default_scene(1);
    scene.terrain = Terrain::flat(Vec2::splat(16.0))?;
    scene.maps = LayoutMaps::uniform((16, 16), 1.0, Vec3::Y, 0.5);
    let rc = RendererConfig {
        width: 640,
        height: 360,
        ..Default::default()
    };
    let mut r = Renderer::new(&ctx, &scene, rc)?;
    let mut grass = layer(&ctx, &scene, &r, Some(SimConfig::default()))?;
    let ball = grass.add_collider(ColliderMesh::sphere(0.5, 16)?)?;
    let cam = Camera::look_at(Vec3::new(0.0, 3.2, 2.6), Vec3::new(0.0, 0.0, 0.0));
    let dt = 1.0 / 30.0;
    std::fs::create_dir_all("out").map_err(|source| Error::Write {
        path: "out".into(),
        reason: source,
    })?;
    for f in 0..60 {
        let t = f as f32 * dt;
        let x = -1.5 + 3.0 * (f.min(45) as f32 / 45.0);
        grass.set_rigid_transform(ball, RigidTransform::at(Vec3::new(x, 0.45, 0.0)))?;
        r.render_frame(&ctx, &scene, &mut grass, &cam, t, dt, FrameOptions::default())?;
        if f % 15 == 14 {
            let (_, s) = grass.wait_for_stats()?;
            let s = s.sim.unwrap_or_default();
            println!("frame {f}: {} deformed, {} contacts", s.deformed, s.contacts);
            r.save_png(&ctx, format!("out/closeup_{f}.png").as_ref())?;
        }
    }
    let pool = grass.simulation().expect("made with a simulation").read_pool(&ctx)?;
    let clumps = grass.field().read_clumps(&ctx)?;
    let (mut top, mut rest, mut n, mut flat) = (0.0, 0.0, 0, 0);
    for c in clumps.iter().filter(|c| c.slot != u32::MAX) {
        let v = pool.vertices[c.slot as usize * 15 + 13];
        top += v[1] - c.position[1];
        if v[1] - c.position[1] < 0.15 {
            flat += 1;
        }
        rest += c.size().y;
        n += 1;
    }
    println!(
        "{n} deformed ({flat} flat): mean top height {:.3} m vs rest {:.3} m",
        top / n as f32,
        rest / n as f32
    );
    let mut plain = layer(&ctx, &scene, &r, None)?;
    r.render_frame(&ctx, &scene, &mut plain, &cam, 59.0 * dt, dt, FrameOptions::default())?;
    r.save_png(&ctx, "out/closeup_nosim.png".as_ref())?;
    Ok(())
}
