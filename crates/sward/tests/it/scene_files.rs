//! Scene files: the shipped scenes load; bad files are errors naming the
//! file, the line and the field.

use std::path::PathBuf;
use sward::scene::file::{self, Overrides};

fn scenes_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes")
}

#[test]
fn shipped_scenes_load() {
    let mut names = Vec::new();
    for entry in std::fs::read_dir(scenes_dir()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let s = file::load(&path).unwrap_or_else(|e| panic!("{e}"));
            assert!(
                !s.scene.cameras.is_empty() && !s.scene.colliders.is_empty(),
                "{}",
                path.display()
            );
            names.push(path.file_name().unwrap().to_string_lossy().into_owned());
        }
    }
    names.sort();
    assert!(
        names.len() >= 3 && names.contains(&"default.toml".to_string()),
        "{names:?}"
    );
    // The embedded default is the shipped default.toml.
    assert_eq!(
        file::DEFAULT_SCENE,
        std::fs::read_to_string(scenes_dir().join("default.toml")).unwrap()
    );
}

fn error_of(text: &str) -> String {
    match file::parse(text, "test.toml", std::path::Path::new("."), &Overrides::default()) {
        Ok(_) => panic!("{text:?} should not load"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn unknown_field_names_file_line_and_field() {
    let e = error_of("[terrain]\nsize = 32.0\n\n[grass]\ndensty = 3.0\n");
    assert!(
        e.contains("test.toml") && e.contains("line 5") && e.contains("densty"),
        "{e}"
    );
}

#[test]
fn bad_values_name_the_field() {
    let e = error_of("[terrain]\nsize = 32.0\n[grass]\ndensity = -2.0\n");
    assert!(e.contains("test.toml") && e.contains("density"), "{e}");
    let e = error_of("[terrain]\nsize = 32.0\n[[collider]]\nshape = \"cone\"\npath = [[0.0, 0.0, 0.0]]\n");
    assert!(e.contains("collider[0].shape") && e.contains("cone"), "{e}");
    let e = error_of("[terrain]\nsize = 32.0\n[[collider]]\nshape = \"sphere\"\nradius = 0.5\nmotion = \"bounce\"\npath = [[0.0, 0.0, 0.0]]\n");
    assert!(
        e.contains("collider[0].motion") && e.contains("bounce") && e.contains("slide"),
        "{e}"
    );
    let e = error_of("[terrain]\nsize = 32.0\n[[static]]\nshape = \"cube\"\nposition = [1.0, 1.0]\n");
    assert!(e.contains("static[0].shape") && e.contains("rock"), "{e}");
    let e = error_of("[terrain]\nsize = 32.0\n[[collider]]\nshape = \"sphere\"\nradius = 0.5\npath = [[1.0, 0.0, 0.0], [0.5, 1.0, 1.0]]\n");
    assert!(e.contains("collider[0].path") && e.contains("increase"), "{e}");
    let e = error_of("[terrain]\nsize = \"big\"\n");
    assert!(e.contains("test.toml") && e.contains("line 2"), "{e}");
    let e = error_of("[terrain]\nsize = 1.0e9\n");
    assert!(e.contains("terrain"), "{e}");
}

#[test]
fn look_section_loads_and_its_bad_values_name_the_field() {
    let text = "[terrain]\nsize = 32.0\n[look]\nground = false\npatch_size = 0.0\nhue_jitter = 0.5\nsoil_color = [0.2, 0.1, 0.05]\n";
    let loaded = file::parse(text, "test.toml", std::path::Path::new("."), &Overrides::default()).unwrap();
    let look = loaded.scene.look;
    assert!(
        !look.ground && look.patch_size == 0.0 && look.hue_jitter == 0.5,
        "{look:?}"
    );
    assert_eq!(look.soil_color, glam::Vec3::new(0.2, 0.1, 0.05));
    assert_eq!(
        look.dryness,
        sward::scene::Look::default().dryness,
        "unset fields keep the default"
    );
    let e = error_of("[terrain]\nsize = 32.0\n[look]\ndryness = 1.5\n");
    assert!(e.contains("look.dryness") && e.contains("0..=1"), "{e}");
    let e = error_of("[terrain]\nsize = 32.0\n[look]\nfloor_color = [0.1, -0.2, 0.0]\n");
    assert!(e.contains("look.floor_color"), "{e}");
    let e = error_of("[terrain]\nsize = 32.0\n[look]\nshine = 1.0\n");
    assert!(e.contains("shine"), "{e}");
}

/// The error of `text` as (line, field, message).
fn located(text: &str) -> (Option<usize>, Option<String>, String) {
    match file::parse(text, "test.toml", std::path::Path::new("."), &Overrides::default()) {
        Ok(_) => panic!("{text:?} should not load"),
        Err(sward::Error::SceneFile {
            line, field, message, ..
        }) => (line, field, message),
        Err(e) => panic!("{text:?}: not a scene-file error: {e:?}"),
    }
}

const HEAD: &str = "[terrain]\nsize = 32.0\n";

#[test]
fn value_errors_name_line_entry_and_field() {
    let statics = format!(
        "{HEAD}[[static]]\nshape = \"box\"\nhalf = [1.0, 1.0, 1.0]\nposition = [1.0, 2.0]\n\n[[static]]\nshape = \"rock\"\nradius = 1.0\nposition = [3.0, 4.0]\nyaw = inf\n"
    );
    let (line, field, message) = located(&statics);
    assert_eq!(line, Some(12), "{message}");
    assert_eq!(field.as_deref(), Some("static[1].yaw"), "{message}");
    assert!(message.contains("inf") && message.contains("3600"), "{message}");

    let nan = format!("{HEAD}[[static]]\nshape = \"sphere\"\nradius = 1.0\nposition = [nan, 15.0]\n");
    let (line, field, _) = located(&nan);
    assert_eq!((line, field.as_deref()), (Some(6), Some("static[0].position")));

    let colliders = format!(
        "{HEAD}[[collider]]\nname = \"torus\"\nshape = \"torus\"\nradius = 1.0\nlength = 0.3\npath = [[0.0, 0.0, 0.0]]\n\n\
         [[collider]]\nname = \"ball\"\nshape = \"sphere\"\npath = [[0.0, 0.0, 0.0]]\nradius = 1e30\n"
    );
    let (line, field, message) = located(&colliders);
    assert_eq!(line, Some(14), "{message}");
    assert_eq!(field.as_deref(), Some("collider[1] \"ball\".radius"), "{message}");
    assert!(message.contains("0.01..=100"), "{message}");

    // A value the file leaves out is named by its entry's line.
    let missing = format!("{HEAD}\n[[collider]]\nshape = \"sphere\"\npath = [[0.0, 0.0, 0.0]]\n");
    let (line, field, message) = located(&missing);
    assert_eq!(field.as_deref(), Some("collider[0].radius"), "{message}");
    assert!(line.is_some_and(|l| (4..=6).contains(&l)), "{line:?}: {message}");
    assert!(message.contains("missing"), "{message}");

    // The Display form: file:line: field: reason.
    let e = file::parse(&nan, "test.toml", std::path::Path::new("."), &Overrides::default()).unwrap_err();
    assert!(
        e.to_string().starts_with("scene file test.toml:6: static[0].position"),
        "{e}"
    );
}

#[test]
fn every_number_is_bounded_and_the_bound_is_said() {
    let cases: &[(&str, &str, &str)] = &[
        ("[maps]\nuniform = [-0.5, 0.5]\n", "maps.uniform", "0..=1"),
        ("[terrain]\nsize = 32.0\nhills = 1e30\n", "terrain.hills", "0..=1000"),
        ("[grass]\nclump_size = [1e6, 1e6]\n", "grass.clump_size", "0.01..=100"),
        ("[grass]\ntile_size = 0.001\n", "grass.tile_size", "0.5..=512"),
        ("[grass]\ndensity = 1e9\n", "grass.density", "10000"),
        (
            "[terrain]\nsize = 32.0\nheightfield = \"h.png\"\nheight_scale = -3.0\n",
            "terrain.height_scale",
            "0..=2000",
        ),
        (
            "[lighting]\nsun_color = [1.0, -1.0, 1.0]\n",
            "lighting.sun_color",
            "0..=1000",
        ),
        (
            "[lighting]\nsun_direction = [0.0, 0.0, 0.0]\n",
            "lighting.sun_direction",
            "zero",
        ),
        ("[wind]\nstrength = 1e20\n", "wind.strength", "0..=100"),
        ("[simulation]\nrecover_time = 0.0\n", "simulation.recover_time", "86400"),
        (
            "[[static]]\nshape = \"rock\"\nradius = 1.0\nsquash = [1.0, -1.0, 1.0]\nposition = [0.0, 0.0]\n",
            "static[0].squash",
            "0.05..=20",
        ),
        (
            "[[static]]\nshape = \"box\"\nhalf = [1.0, 1.0, 1.0]\nposition = [1e7, 0.0]\n",
            "static[0].position",
            "within",
        ),
        (
            "[[collider]]\nshape = \"sphere\"\nradius = 1.0\nlift = 1e9\npath = [[0.0, 0.0, 0.0]]\n",
            "collider[0].lift",
            "-100..=100",
        ),
        (
            "[[collider]]\nshape = \"torus\"\nradius = 0.5\nlength = 0.8\npath = [[0.0, 0.0, 0.0]]\n",
            "collider[0].length",
            "less than",
        ),
        (
            "[[collider]]\nshape = \"sphere\"\nradius = 1.0\npath = [[0.0, 1e9, 0.0]]\n",
            "collider[0].path",
            "keyframe 0",
        ),
        (
            "[[camera]]\nname = \"a\"\neye = [0.0, 2.0, 0.0]\ntarget = [1.0, 2.0, 0.0]\nfov = 0.0\n",
            "camera[0] \"a\".fov",
            "1..=179",
        ),
    ];
    for (body, field, bound) in cases {
        let text = if body.starts_with("[terrain]") {
            body.to_string()
        } else {
            format!("{HEAD}{body}")
        };
        let (line, f, message) = located(&text);
        assert_eq!(f.as_deref(), Some(*field), "{text}: {message}");
        assert!(message.contains(bound), "{text}: {message} should state {bound:?}");
        assert!(line.is_some(), "{text}: {message} names no line");
    }
}

#[test]
fn too_many_colliders_and_tiles_are_errors_before_any_work() {
    let mut text = HEAD.to_string();
    for i in 0..4100 {
        text.push_str(&format!(
            "[[collider]]\nshape = \"sphere\"\nradius = 0.5\npath = [[0.0, {}.0, 0.0]]\n",
            i % 30
        ));
    }
    let (_, field, message) = located(&text);
    assert_eq!(field.as_deref(), Some("collider"), "{message}");
    assert!(message.contains("4100") && message.contains("4096"), "{message}");
    // Herd members count with the colliders.
    let text = format!("{HEAD}[[collider]]\nshape = \"sphere\"\nradius = 0.5\npath = [[0.0, 1.0, 0.0]]\n[[herd]]\ncount = 4096\nshape = \"sphere\"\nradius = 0.3\n");
    let (_, field, message) = located(&text);
    assert_eq!(field.as_deref(), Some("herd"), "{message}");
    assert!(message.contains("4097") && message.contains("4096"), "{message}");

    // 8 km at 0.5 m tiles: 268M tiles, refused before the terrain is built.
    let t0 = std::time::Instant::now();
    let (_, field, message) = located("[terrain]\nsize = 8192.0\n[grass]\ntile_size = 0.5\n");
    assert_eq!(field.as_deref(), Some("grass.tile_size"), "{message}");
    assert!(message.contains("tiles") && message.contains("at least"), "{message}");
    // And a clump buffer the device cannot hold, with the device's limit given.
    let o = Overrides {
        max_clump_buffer_bytes: Some(1 << 30),
        ..Default::default()
    };
    let e = file::parse("[terrain]\nsize = 8192.0\n", "test.toml", std::path::Path::new("."), &o).unwrap_err();
    let s = e.to_string();
    assert!(
        s.contains("grass.density") && s.contains("clump buffer") && s.contains("1073741824"),
        "{s}"
    );
    assert!(
        t0.elapsed().as_secs() < 5,
        "the checks come before the terrain is built"
    );
}

/// A heightfield given as an override replaces the terrain before anything
/// is placed: rocks, the wall and the cameras keep their height above the
/// ground in use, not the old hills' heights.
#[test]
fn objects_stand_on_an_overriding_heightfield() {
    let dir = std::env::temp_dir().join("sward-tests");
    std::fs::create_dir_all(&dir).unwrap();
    let png = dir.join("ramp_heights.png");
    // A ramp: 0 at one edge, 8 m at the other.
    let (w, h) = (33u32, 33u32);
    let gray: Vec<u8> = (0..w * h).map(|i| ((i % w) * 255 / (w - 1)) as u8).collect();
    sward::scene::image_io::write_png_gray(&png, w, h, &gray).unwrap();
    let base = std::path::Path::new(".");
    let hills = file::parse(file::DEFAULT_SCENE, "default", base, &Overrides::default()).unwrap();
    let o = Overrides {
        heightfield: Some((&png, 8.0)),
        ..Default::default()
    };
    let ramp = file::parse(file::DEFAULT_SCENE, "default", base, &o).unwrap();
    let above = |l: &file::LoadedScene, p: glam::Vec3| p.y - l.scene.terrain.height(glam::Vec2::new(p.x, p.z));
    assert!(!hills.scene.statics.is_empty());
    let mut moved = 0.0f32;
    for (a, b) in hills.scene.statics.iter().zip(&ramp.scene.statics) {
        let (pa, pb) = (a.transform.translation, b.transform.translation);
        assert!(
            (above(&hills, pa) - above(&ramp, pb)).abs() < 1e-4,
            "{}: {} m above the hills but {} m above the heightfield",
            a.name,
            above(&hills, pa),
            above(&ramp, pb)
        );
        moved = moved.max((pa.y - pb.y).abs());
    }
    assert!(moved > 0.5, "the heightfield differs from the hills under the statics");
    for (a, b) in hills.scene.cameras.iter().zip(&ramp.scene.cameras) {
        assert!(
            (above(&hills, a.camera.eye) - above(&ramp, b.camera.eye)).abs() < 1e-3,
            "camera {}",
            a.name
        );
    }
}

/// A `[[herd]]` expands to its members: deterministic for the seed, each
/// walk inside its area, one shape at several scales (so the simulation
/// holds one cube map); bad herds name the field.
#[test]
fn herds_expand_to_seeded_walks_inside_their_area() {
    let text = format!(
        "{HEAD}[[herd]]\nname = \"sheep\"\ncount = 300\nshape = \"capsule\"\nradius = 0.3\nlength = 0.4\nscale = [0.8, 1.2]\nspeed = [0.5, 1.5]\narea = [[-10.0, -6.0], [8.0, 9.0]]\nduration = 40.0\nseed = 9\n"
    );
    let load = || file::parse(&text, "herd.toml", std::path::Path::new("."), &Overrides::default()).unwrap();
    let (a, b) = (load().scene, load().scene);
    assert_eq!(a.colliders, b.colliders, "the same seed walks the same paths");
    assert_eq!(a.colliders.len(), 300);
    assert_eq!(a.distinct_collider_shapes(), 1);
    let other = file::parse(
        &text.replace("seed = 9", "seed = 10"),
        "herd.toml",
        std::path::Path::new("."),
        &Overrides::default(),
    )
    .unwrap()
    .scene;
    assert_ne!(
        a.colliders[0].keys, other.colliders[0].keys,
        "another seed, other walks"
    );
    let mut scales = Vec::new();
    for c in &a.colliders {
        assert!(c.name.starts_with("sheep "), "{}", c.name);
        assert!((0.8..=1.2).contains(&c.scale), "{}", c.scale);
        scales.push(c.scale);
        assert!(c.keys.last().unwrap().0 >= 40.0, "{}: walks the whole duration", c.name);
        for w in c.keys.windows(2) {
            assert!(w[1].0 > w[0].0, "{}: times increase", c.name);
            let speed = w[0].1.distance(w[1].1) / (w[1].0 - w[0].0);
            assert!(speed <= 1.5 + 1e-3, "{}: {speed} m/s", c.name);
        }
        for (_, p) in &c.keys {
            assert!(
                (-10.0..=8.0).contains(&p.x) && (-6.0..=9.0).contains(&p.y),
                "{}: {p} outside the area",
                c.name
            );
        }
    }
    scales.sort_by(f32::total_cmp);
    assert!(scales[299] - scales[0] > 0.3, "scales spread over the range");

    for (bad, field, says) in [
        ("count = 0", "herd[0].count", "at least one"),
        ("scale = [1.2, 0.8]", "herd[0].scale", "lower bound"),
        ("speed = [-1.0, 1.0]", "herd[0].speed", "m/s"),
        ("area = [[5.0, 5.0], [-5.0, 9.0]]", "herd[0].area", "below the second"),
        ("duration = -3.0", "herd[0].duration", "s"),
    ] {
        let count = if bad.starts_with("count") { "" } else { "count = 10\n" };
        let text = format!("{HEAD}[[herd]]\n{count}shape = \"sphere\"\nradius = 0.4\n{bad}\n");
        let (_, f, message) = located(&text);
        assert_eq!(f.as_deref(), Some(field), "{bad}: {message}");
        assert!(message.contains(says), "{bad}: {message}");
    }
    let (_, f, message) = located(&format!(
        "{HEAD}[[herd]]\ncount = 10\nshape = \"capsule\"\nradius = 0.4\n"
    ));
    assert_eq!(f.as_deref(), Some("herd[0].length"), "{message}");
    // The shipped herd: at least 500 moving capsules of one mesh.
    let herd = file::load(&scenes_dir().join("herd.toml")).unwrap().scene;
    assert!(herd.colliders.len() >= 500, "{}", herd.colliders.len());
    assert_eq!(herd.distinct_collider_shapes(), 1);
    assert!(herd
        .colliders
        .iter()
        .all(|c| matches!(c.shape, sward::scene::motion::Shape::Capsule { .. }) && c.keys.len() > 2));
}

#[test]
fn streamed_worlds_load_large_and_their_bad_values_name_the_field() {
    let s = file::load(&scenes_dir().join("open-world.toml")).unwrap();
    let stream = s.field.stream.expect("open-world.toml streams");
    assert_eq!(stream.radius, 96.0);
    assert_eq!(s.scene.terrain.size.x, 4096.0);
    // A whole field of that size would be an error before any work; streamed it is not.
    let big = "[terrain]\nsize = 20000.0\nstream = true\n";
    let loaded = file::parse(big, "big.toml", std::path::Path::new("."), &Overrides::default()).unwrap();
    assert!(loaded.field.stream.is_some());
    let e = error_of("[terrain]\nsize = 20000.0\n");
    assert!(e.contains("terrain.size") && e.contains("8192"), "{e}");
    let e = error_of("[terrain]\nsize = 70000.0\nstream = true\n");
    assert!(e.contains("terrain.size") && e.contains("65536"), "{e}");
    let e = error_of("[terrain]\nsize = 512.0\nstream = true\nstream_radius = -3.0\n");
    assert!(e.contains("terrain.stream_radius") && e.contains("test.toml:4"), "{e}");
    let e = error_of("[terrain]\nsize = 512.0\nstream = true\nstream_slots = 100000\n");
    assert!(e.contains("terrain.stream_slots") && e.contains("65535"), "{e}");
    // --world: the override turns streaming on and takes the larger sizes.
    let o = Overrides {
        terrain_size: Some(16384.0),
        stream: true,
        ..Default::default()
    };
    let w = file::parse(file::DEFAULT_SCENE, "default", std::path::Path::new("."), &o).unwrap();
    assert_eq!((w.scene.terrain.size.x, w.field.stream.is_some()), (16384.0, true));
}

#[test]
fn keep_out_volumes_and_edit_folders_load_and_bad_ones_name_the_field() {
    let text = "[terrain]\nsize = 32.0\n[maps]\nuniform = [1.0, 0.5]\n\
                [[keep_out]]\nshape = \"box\"\nhalf = [3.0, 2.0, 1.0]\nposition = [4.0, -2.0]\nyaw = 30.0\n\
                [[keep_out]]\nshape = \"capsule\"\nradius = 0.8\nlength = 2.5\naxis = [1.0, 0.0, 0.0]\nposition = [-6.0, 5.0]\n";
    let s = file::parse(text, "test.toml", std::path::Path::new("."), &Overrides::default())
        .unwrap()
        .scene;
    assert_eq!(s.keep_out.len(), 2);
    // The extent map is cleared inside both, not beside them.
    let at = |x: f32, z: f32| s.extent_at(glam::Vec2::new(x, z));
    assert_eq!(at(4.0, -2.0), 0.0, "inside the box");
    assert_eq!(at(-6.0, 5.0), 0.0, "inside the capsule");
    assert_eq!(at(-7.5, 5.0), 0.0, "along the capsule's axis");
    assert_eq!(at(10.0, 10.0), 1.0, "outside both");
    assert_eq!(at(-6.0, 7.0), 1.0, "beside the capsule");

    let e =
        error_of("[terrain]\nsize = 32.0\n[[keep_out]]\nshape = \"capsule\"\nlength = 1.0\nposition = [0.0, 0.0]\n");
    assert!(
        e.contains("keep_out[0].radius") && e.contains("missing for a capsule"),
        "{e}"
    );
    let e = error_of("[terrain]\nsize = 32.0\n[[keep_out]]\nshape = \"cone\"\nposition = [0.0, 0.0]\n");
    assert!(e.contains("keep_out[0].shape") && e.contains("cone"), "{e}");
    let e = error_of(
        "[terrain]\nsize = 32.0\n[[keep_out]]\nshape = \"box\"\nhalf = [1.0, -1.0, 1.0]\nposition = [0.0, 0.0]\n",
    );
    assert!(e.contains("keep_out[0].half"), "{e}");
    let e = error_of("[terrain]\nsize = 32.0\n[maps]\nedits = \"no-such.edits\"\n");
    assert!(e.contains("maps.edits") && e.contains("no-such.edits"), "{e}");
}

#[test]
fn one_call_opens_a_scene_file_with_its_layer_settings() {
    let dir = std::env::temp_dir().join(format!("sward-open-scene-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("small.toml");
    let text = "[terrain]\nsize = 12.0\n[grass]\ndensity = 7.5\nseed = 3\n[simulation]\nrecover_time = 33.0\n";
    std::fs::write(&path, text).unwrap();
    let (scene, config) = sward::open_scene(Some(&path)).unwrap();
    assert_eq!(scene.terrain.size, glam::Vec2::splat(12.0));
    assert_eq!(config.field.density, 7.5, "the file's [grass]");
    assert_eq!(config.field.seed, 3);
    assert_eq!(
        config.sim.map(|s| s.recover_duration),
        Some(33.0),
        "the file's [simulation]"
    );
    // The embedded default: its file's settings, not the library's defaults.
    let (_, default) = sward::open_scene(None).unwrap();
    let loaded = sward::scene::file::default_scene().unwrap();
    assert_eq!(default.field, loaded.field);
    assert_eq!(default.sim, Some(loaded.sim));
    let e = sward::open_scene(Some(&dir.join("missing.toml")))
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing.toml"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}
