//! The plugin in the meadow example's app, headless (lavapipe in CI): the
//! frame holds grass, a collider deforms clumps and they recover after it
//! is despawned, a Bevy cube hides the grass behind it, bad colliders and
//! bad fields are reported and the app keeps running.
//!
//! Run one at a time (`--test-threads=1`): each test starts a Bevy app
//! with its own GPU device.

#[allow(dead_code)]
#[path = "../examples/meadow/scene.rs"]
mod scene;

use bevy::prelude::*;
use scene::{MainCamera, Options};
use sward_bevy::{Edit, EditShape, GrassCollider, GrassEdits, GrassField, GrassProbe, GrassScene, GrassStats};

/// A headless app of the example, finished and ready to update; `None`
/// (skipped) when no adapter exists, unless `SWARD_REQUIRE_GPU=1`.
fn headless(options: Options) -> Option<App> {
    if let Err(e) = sward::GpuContext::new_headless() {
        if std::env::var("SWARD_REQUIRE_GPU").as_deref() == Ok("1") {
            panic!("SWARD_REQUIRE_GPU=1 but no adapter");
        }
        eprintln!("skipping: {e}");
        return None;
    }
    let mut app = scene::app(&options);
    app.finish();
    app.cleanup();
    Some(app)
}

fn update_until(app: &mut App, limit: u32, what: &str, done: impl Fn(&World) -> bool) -> u32 {
    for n in 1..=limit {
        app.update();
        if done(app.world()) {
            return n;
        }
    }
    panic!("{what}: not within {limit} frames");
}

/// Fraction of the lower half's pixels that are grass green.
fn green_fraction(image: &Image) -> f32 {
    let rgba = image.clone().try_into_dynamic().unwrap().to_rgba8();
    let (w, h) = rgba.dimensions();
    let mut n = 0;
    for y in h / 2..h {
        for x in 0..w {
            let p = rgba.get_pixel(x, y).0;
            n += (p[1] as i32 > p[0] as i32 + 8 && p[1] as i32 > p[2] as i32 + 8) as u32;
        }
    }
    n as f32 / (w * (h - h / 2)) as f32
}

fn stats(world: &World) -> &GrassStats {
    world.resource::<GrassStats>()
}

/// The densest grass near the middle of the meadow (a metre grid).
fn densest_near_the_middle(terrain: &sward::Terrain, maps: &sward::LayoutMaps) -> Vec2 {
    (-8..=8)
        .flat_map(|x| (-8..=8).map(move |z| Vec2::new(x as f32, z as f32)))
        .max_by(|a, b| {
            let e = |p: &Vec2| maps.extent_at((*p - terrain.origin) / terrain.size);
            e(a).total_cmp(&e(b))
        })
        .unwrap()
}

fn deformed(world: &World) -> u32 {
    stats(world)
        .stats
        .as_ref()
        .and_then(|s| s.sim.as_ref())
        .map_or(0, |s| s.deformed)
}

#[test]
fn the_headless_frame_holds_grass_and_bevys_ground_without_it_does_not() {
    let Some(mut app) = headless(Options::default()) else {
        return;
    };
    let with = scene::capture(&mut app, 10, 400).unwrap();
    let grass = green_fraction(&with);
    assert!(grass > 0.3, "grass covers {grass} of the lower half");
    let s = stats(app.world()).clone();
    assert!(s.error.is_none(), "{:?}", s.error);
    let drawn = s.stats.as_ref().map_or(0, |s| s.drawn_clumps);
    assert!(drawn > 0, "{s:?}");

    let Some(mut bare) = headless(Options {
        no_grass: true,
        ..Options::default()
    }) else {
        return;
    };
    let without = scene::capture(&mut bare, 10, 400).unwrap();
    // The ground is the grass floor's dark green now: what tells the grass
    // is how much of the picture it changes.
    let changed = changed_fraction(&with, &without);
    assert!(changed > 0.3, "the grass changes only {changed} of the lower half");
}

/// Share of the lower half whose colour differs between the two frames by
/// more than 24 levels in some channel.
fn changed_fraction(a: &Image, b: &Image) -> f32 {
    let a = a.clone().try_into_dynamic().unwrap().to_rgba8();
    let b = b.clone().try_into_dynamic().unwrap().to_rgba8();
    let (w, h) = a.dimensions();
    let mut n = 0;
    for y in h / 2..h {
        for x in 0..w {
            let (p, q) = (a.get_pixel(x, y).0, b.get_pixel(x, y).0);
            n += (0..3).any(|c| (p[c] as i32 - q[c] as i32).abs() > 24) as u32;
        }
    }
    n as f32 / (w * (h - h / 2)) as f32
}

#[test]
fn a_collider_deforms_clumps_and_they_recover_after_it_is_despawned() {
    let Some(mut app) = headless(Options {
        no_colliders: true,
        ..Options::default()
    }) else {
        return;
    };
    update_until(&mut app, 400, "the field loads and the first statistics arrive", |w| {
        stats(w).stats.is_some()
    });
    let (terrain, maps, recover) = {
        let s = app.world().resource::<GrassScene>();
        let recover = s.config.sim.map_or(2.0, |c| c.recover_duration);
        (s.scene.terrain.clone(), s.scene.maps.clone(), recover)
    };
    let p = densest_near_the_middle(&terrain, &maps);
    let ground = Vec3::new(p.x, terrain.height(p), p.y);
    let cube = {
        let mut meshes = app.world_mut().resource_mut::<Assets<Mesh>>();
        meshes.add(Cuboid::new(1.2, 1.2, 1.2))
    };
    assert_eq!(deformed(app.world()), 0, "no collider, no deformed clump");
    let id = app
        .world_mut()
        .spawn((
            Mesh3d(cube),
            Transform::from_translation(ground + Vec3::Y * 0.4),
            GrassCollider,
            Name::new("test cube"),
        ))
        .id();
    let frames = update_until(&mut app, 10, "deformed clumps under the cube", |w| deformed(w) > 0);
    eprintln!("deformed clumps after {frames} frames: {}", deformed(app.world()));
    assert_eq!(stats(app.world()).colliders, 1);

    app.world_mut().despawn(id);
    // Within the recover time (at 60 Hz) and the statistics' lag, every clump stands again.
    let frames = (recover * 60.0) as u32 + 10;
    update_until(&mut app, frames, "every clump recovered", |w| deformed(w) == 0);
    assert_eq!(stats(app.world()).colliders, 0, "the cube is gone from the simulation");
}

#[test]
fn a_bevy_cube_hides_the_grass_behind_it() {
    let Some(mut app) = headless(Options::default()) else {
        return;
    };
    app.update(); // Startup spawns the camera
                  // A red wall filling the middle of the view, between the camera and the meadow.
    let (mesh, material) = {
        let w = app.world_mut();
        let m = w.resource_mut::<Assets<Mesh>>().add(Cuboid::new(4.0, 4.0, 0.2));
        let c = w.resource_mut::<Assets<StandardMaterial>>().add(StandardMaterial {
            base_color: Color::srgb(0.9, 0.05, 0.05),
            unlit: true,
            ..default()
        });
        (m, c)
    };
    let camera = {
        let w = app.world_mut();
        let mut q = w.query_filtered::<&Transform, With<MainCamera>>();
        *q.single(w).unwrap()
    };
    let at = camera.translation + camera.forward() * 3.0 + camera.down() * 0.8;
    app.world_mut().spawn((
        Mesh3d(mesh),
        MeshMaterial3d(material),
        Transform::from_translation(at).looking_to(camera.forward(), Vec3::Y),
    ));
    let image = scene::capture(&mut app, 10, 400).unwrap();
    let rgba = image.try_into_dynamic().unwrap().to_rgba8();
    let (w, h) = rgba.dimensions();
    let p = rgba.get_pixel(w / 2, h * 3 / 4).0;
    assert!(
        p[0] > 150 && p[1] < 80,
        "the wall's pixel is {p:?}: grass was drawn over the cube in front of it"
    );
}

#[test]
fn an_open_mesh_collider_and_a_bad_field_are_reported_and_the_app_keeps_running() {
    let Some(mut app) = headless(Options::default()) else {
        return;
    };
    update_until(&mut app, 400, "the first statistics", |w| stats(w).stats.is_some());
    let plane = app
        .world_mut()
        .resource_mut::<Assets<Mesh>>()
        .add(Plane3d::default().mesh().size(2.0, 2.0));
    app.world_mut()
        .spawn((Mesh3d(plane), Transform::default(), GrassCollider));
    for _ in 0..5 {
        app.update();
    }
    assert_eq!(stats(app.world()).colliders, 2, "the open plane is skipped");

    let mut field = GrassField::default_meadow();
    field.density = Some(-3.0);
    app.world_mut().insert_resource(field);
    for _ in 0..5 {
        app.update();
    }
    let error = stats(app.world()).error.clone().unwrap_or_default();
    assert!(error.contains("density"), "{error:?}");
}

#[test]
fn each_camera_is_culled_on_its_own() {
    let Some(mut app) = headless(Options {
        no_colliders: true,
        ..Options::default()
    }) else {
        return;
    };
    app.update(); // Startup spawns the main camera
                  // A second camera beside the main one, looking the other way: what it
                  // sees lies outside the main camera's frustum, so with the main
                  // camera's culling it would see no grass. It is LDR (an sRGB target)
                  // without MSAA where the main camera is HDR with 4x: its own pipelines.
    let second = app
        .world_mut()
        .resource_mut::<Assets<Image>>()
        .add(scene::image_target((160, 90)));
    app.world_mut().spawn((
        Camera3d::default(),
        Camera { order: 1, ..default() },
        Msaa::Off,
        bevy::camera::RenderTarget::Image(second.clone().into()),
        Transform::from_xyz(-18.0, 3.0, 12.0).looking_at(Vec3::new(-28.0, 0.0, 22.0), Vec3::Y),
    ));
    let main = app.world().resource::<scene::Target>().0.clone();
    let images = scene::capture_all(&mut app, &[main, second], 10, 400).unwrap();
    if let Ok(dir) = std::env::var("SWARD_BEVY_TEST_OUT") {
        for (name, image) in ["main", "second"].iter().zip(&images) {
            let rgba = image.clone().try_into_dynamic().unwrap().to_rgba8();
            rgba.save(format!("{dir}/camera-{name}.png")).unwrap();
        }
    }
    for (name, image) in ["main", "second"].iter().zip(&images) {
        let grass = green_fraction(image);
        assert!(grass > 0.3, "the {name} camera's lower half is {grass} grass");
    }
}

/// Issue 18 in Bevy: a probe entity reads the grass under it, a mow queued
/// on `GrassEdits` caps it, and an edit of a field that is not editable is
/// refused with a reason (the app keeps running).
#[test]
fn a_probe_reads_the_grass_and_a_queued_mow_caps_it() {
    let Some(mut app) = headless(Options {
        no_colliders: true,
        ..Options::default()
    }) else {
        return;
    };
    app.insert_resource(GrassField::default_meadow().editable());
    update_until(&mut app, 400, "the field loads and the first statistics arrive", |w| {
        stats(w).stats.is_some()
    });
    let (terrain, maps) = {
        let s = app.world().resource::<GrassScene>();
        assert!(s.config.field.editable, "GrassField::editable reaches the field");
        (s.scene.terrain.clone(), s.scene.maps.clone())
    };
    let p = densest_near_the_middle(&terrain, &maps);
    let probe = app
        .world_mut()
        .spawn((Transform::from_xyz(p.x, terrain.height(p), p.y), GrassProbe::new(0.5)))
        .id();
    let answer = |w: &World| w.get::<GrassProbe>(probe).and_then(|p| p.grass);
    update_until(&mut app, 10, "the probe's first answer", |w| answer(w).is_some());
    let before = answer(app.world()).unwrap();
    assert!(before.density > 10.0 && before.standing_height > 0.2, "{before:?}");

    let edits = app.world().resource::<GrassEdits>().clone();
    edits.edit(Edit::Mow {
        shape: EditShape::Circle { center: p, radius: 2.0 },
        height: 0.1,
    });
    update_until(&mut app, 10, "the mow is applied and the probe sees it", |w| {
        answer(w).is_some_and(|q| q.standing_height <= 0.1 + 1e-3)
    });
    assert_eq!(edits.applied(), 1);
    assert!(edits.last_error().is_none(), "{:?}", edits.last_error());
    edits.edit(Edit::Paint {
        center: p,
        radius: -1.0,
        strength: 0.5,
    });
    update_until(&mut app, 10, "the bad brush is refused", |_| {
        edits.last_error().is_some()
    });
    let e = edits.last_error().unwrap();
    assert!(e.contains("radius -1"), "{e}");
    assert!(stats(app.world()).error.is_none(), "the app keeps its grass");
}
