//! Prints the AO and sun visibility just above the ground around a point of
//! the default scene (debugging aid for the lighting bake).
use glam::Vec2;
fn main() -> sward::Result<()> {
    let ctx = sward::GpuContext::new_headless()?;
    let scene = sward::Scene::default_scene(1);
    let lc = sward::lighting::LightingConfig::default();
    let p = sward::lighting::bake_params(&scene, &lc)?;
    let env = sward::lighting::env::EnvMap::sky(&scene.lighting);
    let planes = sward::lighting::bake_gpu(&ctx, &p, &scene, &env, &sward::lighting::occluders(&scene))?;
    let centre = Vec2::new(-15.0, 4.5);
    for dz in -6..=6 {
        let mut line = String::new();
        for dx in -10..=10 {
            let w = centre + Vec2::new(dx as f32, dz as f32);
            let x = ((w.x - p.volume_min[0]) / p.volume_size[0] * p.res[0] as f32) as u32;
            let z = ((w.y - p.volume_min[2]) / p.volume_size[2] * p.res[2] as f32) as u32;
            let h = scene.terrain.height(w);
            let y = ((h + 0.3 - p.volume_min[1]) / p.volume_size[1] * p.res[1] as f32) as u32;
            let sun = sward::lighting::decode_sun(&p, &planes, [x, y, z]);
            let (ao, _) = sward::lighting::decode_voxel(&p, &planes, [x, y, z]);
            line.push_str(&format!("{}{} ", (sun * 9.0).round() as u32, (ao * 9.0).round() as u32));
        }
        println!("{line}");
    }
    Ok(())
}
