//! The meadow example's app, shared with the tests: the scene, the ball
//! and the walker, and the headless frame capture.

use bevy::camera::{Hdr, RenderTarget};
use bevy::prelude::*;
use bevy::render::render_resource::{PipelineCache, TextureFormat, TextureUsages};
use bevy::render::view::screenshot::{Screenshot, ScreenshotCaptured};
use bevy::render::{Render, RenderApp, RenderSystems};
use bevy::time::TimeUpdateStrategy;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;
use sward_bevy::{GrassCollider, GrassField, GrassScene, SwardPlugin};

/// Command line of the example.
#[derive(clap::Parser, Clone, Debug)]
pub struct Options {
    /// Render offscreen, write frame N (--frames) to --out and exit.
    #[arg(long)]
    pub headless: bool,
    /// The frame to write in headless mode (counted once Bevy's pipelines are ready).
    #[arg(long, default_value_t = 30)]
    pub frames: u32,
    /// The PNG headless mode writes.
    #[arg(long, default_value = "meadow.png")]
    pub out: PathBuf,
    /// Image or window size, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Leave the grass out (the same Bevy scene, for comparison).
    #[arg(long)]
    pub no_grass: bool,
    /// MSAA samples (1 or 4).
    #[arg(long, default_value_t = 4)]
    pub msaa: u32,
    /// Leave the ball and the walker out.
    #[arg(long)]
    pub no_colliders: bool,
    /// Headless benchmark: after the pipelines are ready and 60 frames of
    /// warm-up, time this many frames and print the medians.
    #[arg(long, value_name = "FRAMES")]
    pub bench: Option<u32>,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            headless: true,
            frames: 10,
            out: PathBuf::from("meadow.png"),
            size: (160, 90),
            no_grass: false,
            msaa: 4,
            no_colliders: false,
            bench: None,
        }
    }
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s.split_once('x').ok_or("expected WIDTHxHEIGHT, e.g. 1280x720")?;
    let n = |v: &str| v.parse::<u32>().map_err(|e| format!("{v:?}: {e}"));
    match (n(w)?, n(h)?) {
        (w, h) if (1..=8192).contains(&w) && (1..=8192).contains(&h) => Ok((w, h)),
        _ => Err(format!("{s}: each side must be 1..=8192")),
    }
}

/// The ball the arrow keys roll (headless: it rolls on its own).
#[derive(Component)]
pub struct Ball {
    radius: f32,
}

/// The capsule walking a loop.
#[derive(Component)]
pub struct Walker {
    center: Vec2,
    radius: f32,
    half_height: f32,
}

/// The camera of the scene.
#[derive(Component)]
pub struct MainCamera;

/// Whether Bevy's render pipelines have all compiled (set by the render world).
#[derive(Resource, Clone, Default)]
pub struct PipelinesReady(pub Arc<AtomicBool>);

/// Frames captured from image targets, as they arrive.
#[derive(Resource, Default)]
pub struct Capture {
    /// Captured frames by target.
    pub images: std::collections::HashMap<AssetId<Image>, Image>,
}

/// The offscreen target of headless mode.
#[derive(Resource, Clone)]
pub struct Target(pub Handle<Image>);

/// The app: Bevy's default plugins (windowless in headless mode), sward's
/// plugin and the default meadow.
pub fn app(o: &Options) -> App {
    let mut app = App::new();
    let window = WindowPlugin {
        primary_window: (!o.headless).then(|| Window {
            title: "sward meadow — arrow keys roll the ball".into(),
            resolution: (o.size.0, o.size.1).into(),
            ..default()
        }),
        exit_condition: if o.headless {
            bevy::window::ExitCondition::DontExit
        } else {
            bevy::window::ExitCondition::OnAllClosed
        },
        ..default()
    };
    let render = bevy::render::RenderPlugin {
        synchronous_pipeline_compilation: o.headless,
        ..default()
    };
    let plugins = DefaultPlugins.set(window).set(render);
    if o.headless {
        app.add_plugins(
            plugins
                .disable::<bevy::winit::WinitPlugin>()
                .disable::<bevy::render::pipelined_rendering::PipelinedRenderingPlugin>(),
        );
        // A fixed step makes frame N the same every run.
        app.insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f64(1.0 / 60.0)));
    } else {
        app.add_plugins(plugins);
    }
    app.add_plugins(SwardPlugin)
        .insert_resource(GrassField::default_meadow())
        .insert_resource(o.clone().into_resource())
        .init_resource::<Capture>()
        .insert_resource(ClearColor(Color::srgb(0.50, 0.66, 0.84)))
        .add_systems(Startup, spawn_light_and_camera)
        .add_systems(Update, (spawn_ground, roll_ball, walk));
    let ready = PipelinesReady::default();
    app.insert_resource(ready.clone());
    if let Some(render_app) = app.get_sub_app_mut(RenderApp) {
        render_app
            .insert_resource(ready)
            .add_systems(Render, pipelines_ready.in_set(RenderSystems::Cleanup));
    }
    app
}

/// The options as a resource.
#[derive(Resource, Clone)]
pub struct OptionsRes(pub Options);

impl Options {
    fn into_resource(self) -> OptionsRes {
        OptionsRes(self)
    }
}

fn pipelines_ready(cache: Res<PipelineCache>, ready: Res<PipelinesReady>) {
    ready
        .0
        .store(cache.waiting_pipelines().next().is_none(), Ordering::Relaxed);
}

fn spawn_light_and_camera(mut commands: Commands, mut images: ResMut<Assets<Image>>, options: Res<OptionsRes>) {
    let o = &options.0;
    commands.spawn((
        DirectionalLight {
            illuminance: 8000.0,
            shadow_maps_enabled: false,
            ..default()
        },
        Transform::from_xyz(-4.5, 5.5, 3.5).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    let msaa = if o.msaa >= 4 { Msaa::Sample4 } else { Msaa::Off };
    let mut camera = commands.spawn((
        Camera3d::default(),
        Hdr,
        msaa,
        MainCamera,
        Transform::from_xyz(-20.0, 3.2, 14.0).looking_at(Vec3::new(4.0, 0.0, -2.0), Vec3::Y),
    ));
    if o.no_grass {
        camera.insert(sward_bevy::NoGrass);
    }
    if o.headless {
        let handle = images.add(image_target(o.size));
        camera.insert(RenderTarget::Image(handle.clone().into()));
        commands.insert_resource(Target(handle));
    }
}

/// An offscreen sRGB camera target of `size` that screenshots can copy.
pub fn image_target(size: (u32, u32)) -> Image {
    let mut image = Image::new_target_texture(size.0, size.1, TextureFormat::Rgba8UnormSrgb, None);
    image.texture_descriptor.usage |= TextureUsages::COPY_SRC;
    image
}

/// Once the field has loaded: its terrain as a Bevy mesh, its static
/// meshes as rocks, the ball and the walker standing on the ground.
fn spawn_ground(
    mut commands: Commands,
    scene: Option<Res<GrassScene>>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
    options: Res<OptionsRes>,
    mut done: Local<bool>,
) {
    let Some(scene) = scene else { return };
    if *done {
        return;
    }
    *done = true;
    let terrain = &scene.scene.terrain;
    commands.spawn((
        Mesh3d(meshes.add(sward_bevy::ground_mesh(&scene.scene, 256))),
        MeshMaterial3d(materials.add(StandardMaterial {
            // The vertex colours carry the ground's albedo (grass floor, soil).
            base_color: Color::WHITE,
            perceptual_roughness: 0.95,
            ..default()
        })),
    ));
    let rock = materials.add(StandardMaterial {
        base_color: Color::srgb(0.45, 0.44, 0.42),
        perceptual_roughness: 0.9,
        ..default()
    });
    for s in &scene.scene.statics {
        let t = s.transform;
        commands.spawn((
            Mesh3d(meshes.add(mesh_of(&s.mesh))),
            MeshMaterial3d(rock.clone()),
            Transform {
                translation: t.translation,
                rotation: t.rotation,
                scale: Vec3::splat(t.scale),
            },
            Name::new(s.name.clone()),
        ));
    }
    if options.0.no_colliders {
        return;
    }
    let ground = |p: Vec2| Vec3::new(p.x, terrain.height(p), p.y);
    let radius = 0.5;
    commands.spawn((
        Mesh3d(meshes.add(Sphere::new(radius))),
        MeshMaterial3d(materials.add(Color::srgb(0.8, 0.15, 0.1))),
        Transform::from_translation(ground(Vec2::new(-12.0, 8.0)) + Vec3::Y * radius),
        Ball { radius },
        GrassCollider,
        Name::new("ball"),
    ));
    let (capsule_r, half) = (0.35, 0.6);
    commands.spawn((
        Mesh3d(meshes.add(Capsule3d::new(capsule_r, half * 2.0))),
        MeshMaterial3d(materials.add(Color::srgb(0.2, 0.3, 0.8))),
        Transform::from_translation(ground(Vec2::new(-6.0, 4.0))),
        Walker {
            center: Vec2::new(-10.0, 4.0),
            radius: 4.0,
            half_height: half + capsule_r,
        },
        GrassCollider,
        Name::new("walker"),
    ));
}

/// A sward collider mesh as a Bevy mesh (flat normals are not needed:
/// sward's are per vertex).
fn mesh_of(m: &sward::base::collider::ColliderMesh) -> Mesh {
    use bevy::asset::RenderAssetUsages;
    use bevy::mesh::{Indices, PrimitiveTopology};
    let positions: Vec<[f32; 3]> = m.positions.iter().map(|p| p.to_array()).collect();
    let normals: Vec<[f32; 3]> = m.normals.iter().map(|n| n.to_array()).collect();
    Mesh::new(PrimitiveTopology::TriangleList, RenderAssetUsages::default())
        .with_inserted_attribute(Mesh::ATTRIBUTE_POSITION, positions)
        .with_inserted_attribute(Mesh::ATTRIBUTE_NORMAL, normals)
        .with_inserted_indices(Indices::U32(m.indices.clone()))
}

/// Arrow keys roll the ball over the terrain, up away from the camera
/// (headless: it rolls east).
fn roll_ball(
    keys: Option<Res<ButtonInput<KeyCode>>>,
    time: Res<Time>,
    options: Res<OptionsRes>,
    scene: Option<Res<GrassScene>>,
    camera: Query<&Transform, (With<MainCamera>, Without<Ball>)>,
    mut balls: Query<(&mut Transform, &Ball)>,
) {
    let Some(scene) = scene else { return };
    let mut dir = Vec2::ZERO;
    if options.0.headless {
        dir.x = 1.0;
    } else if let Some(keys) = keys {
        let axis = |neg, pos| keys.pressed(pos) as i32 as f32 - keys.pressed(neg) as i32 as f32;
        let (right, up) = (
            axis(KeyCode::ArrowLeft, KeyCode::ArrowRight),
            axis(KeyCode::ArrowDown, KeyCode::ArrowUp),
        );
        // The camera's forward and right, flattened onto the ground.
        let (forward, side) = camera.single().map_or((Vec2::NEG_Y, Vec2::X), |c| {
            let f = c.forward().as_vec3();
            let f = Vec2::new(f.x, f.z).normalize_or(Vec2::NEG_Y);
            (f, Vec2::new(-f.y, f.x))
        });
        dir = forward * up + side * right;
    }
    let terrain = &scene.scene.terrain;
    for (mut t, ball) in &mut balls {
        let step = dir.normalize_or_zero() * 3.0 * time.delta_secs();
        let lo = terrain.origin + Vec2::splat(ball.radius);
        let hi = terrain.origin + terrain.size - Vec2::splat(ball.radius);
        let p = (Vec2::new(t.translation.x, t.translation.z) + step).clamp(lo, hi);
        t.translation = Vec3::new(p.x, terrain.height(p) + ball.radius, p.y);
        // Rolls without slipping: about the axis across the motion.
        if step.length() > 0.0 {
            let axis = Vec3::new(step.y, 0.0, -step.x).normalize();
            t.rotate(Quat::from_axis_angle(axis, step.length() / ball.radius));
        }
    }
}

/// The walker goes round its loop at 1.2 m/s, facing where it goes.
fn walk(time: Res<Time>, scene: Option<Res<GrassScene>>, mut walkers: Query<(&mut Transform, &Walker)>) {
    let Some(scene) = scene else { return };
    let terrain = &scene.scene.terrain;
    for (mut t, w) in &mut walkers {
        let a = time.elapsed_secs() * 1.2 / w.radius;
        let p = w.center + Vec2::new(a.cos(), a.sin()) * w.radius;
        t.translation = Vec3::new(p.x, terrain.height(p) + w.half_height, p.y);
        t.rotation = Quat::from_rotation_y(-a);
    }
}

/// Runs the app frame by frame until frame `--frames` after the pipelines
/// were ready has been captured and written to `--out`.
pub fn run_headless(app: &mut App, o: &Options) -> Result<PathBuf, String> {
    app.finish();
    app.cleanup();
    let image = capture(app, o.frames, 600)?;
    let rgba = image
        .clone()
        .try_into_dynamic()
        .map_err(|e| format!("the captured frame cannot be converted: {e}"))?
        .to_rgba8();
    rgba.save(&o.out)
        .map_err(|e| format!("cannot write {}: {e}", o.out.display()))?;
    Ok(o.out.clone())
}

/// Updates the app until `frames` frames have rendered with every
/// pipeline ready, then captures the headless target and returns it (at
/// most `limit` updates).
pub fn capture(app: &mut App, frames: u32, limit: u32) -> Result<Image, String> {
    if app.world().get_resource::<Target>().is_none() {
        app.update(); // Startup makes the target
    }
    let target = app
        .world()
        .get_resource::<Target>()
        .map(|t| t.0.clone())
        .ok_or("headless capture needs the offscreen target")?;
    Ok(capture_all(app, &[target], frames, limit)?.remove(0))
}

/// Times `frames` frames after the pipelines are ready and 60 frames of
/// warm-up: the medians of the whole frame (wall clock of one update), the
/// plugin's CPU time in the render world, and the GPU time of each of the
/// layer's passes (timestamp queries), as lines of text.
pub fn bench(app: &mut App, frames: u32) -> Result<String, String> {
    app.finish();
    app.cleanup();
    let mut warm = 0;
    for _ in 0..2000 {
        app.update();
        if app.world().resource::<PipelinesReady>().0.load(Ordering::Relaxed) {
            warm += 1;
        }
        if warm >= 60 {
            break;
        }
    }
    if warm < 60 {
        return Err("the pipelines were not ready within 2000 frames".into());
    }
    let (mut wall, mut cpu) = (Vec::new(), Vec::new());
    let mut passes: std::collections::BTreeMap<String, Vec<f64>> = Default::default();
    let mut seen = None;
    for _ in 0..frames {
        let t = std::time::Instant::now();
        app.update();
        wall.push(t.elapsed().as_secs_f64() * 1e3);
        let stats = app.world().resource::<sward_bevy::GrassStats>();
        cpu.push(stats.cpu_ms);
        if let (Some(f), Some(s)) = (stats.frame, &stats.stats) {
            if seen != Some(f) {
                seen = Some(f);
                for p in &s.passes {
                    passes.entry(p.pass.to_string()).or_default().push(p.ms);
                }
            }
        }
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
    };
    let mut out = format!(
        "frame {:.3} ms (wall clock of one update, median of {frames})\nplugin CPU {:.3} ms\n",
        median(&mut wall),
        median(&mut cpu)
    );
    let mut gpu = 0.0;
    for (name, v) in &mut passes {
        let m = median(v);
        gpu += m;
        out += &format!("GPU {name} {m:.3} ms\n");
    }
    out += &format!("plugin GPU {gpu:.3} ms (sum of the pass medians)\n");
    Ok(out)
}

/// [`capture`] of several image targets in the same frame.
pub fn capture_all(app: &mut App, targets: &[Handle<Image>], frames: u32, limit: u32) -> Result<Vec<Image>, String> {
    app.world_mut().resource_mut::<Capture>().images.clear();
    let mut ready_frames = 0;
    let mut requested = false;
    for _ in 0..limit {
        app.update();
        let world = app.world_mut();
        let captured = &world.resource::<Capture>().images;
        if requested && targets.iter().all(|t| captured.contains_key(&t.id())) {
            let mut captured = std::mem::take(&mut world.resource_mut::<Capture>().images);
            return Ok(targets.iter().map(|t| captured.remove(&t.id()).unwrap()).collect());
        }
        if world.resource::<PipelinesReady>().0.load(Ordering::Relaxed) {
            ready_frames += 1;
        }
        if ready_frames >= frames && !requested {
            requested = true;
            for t in targets {
                let id = t.id();
                world.spawn(Screenshot::image(t.clone())).observe(
                    move |captured: On<ScreenshotCaptured>, mut capture: ResMut<Capture>| {
                        capture.images.insert(id, captured.image.clone());
                    },
                );
            }
        }
    }
    Err(format!("no frame captured within {limit} updates"))
}
