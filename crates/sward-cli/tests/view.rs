//! `sward view --script` end to end: the binary opens a window (under an
//! Xvfb started here when there is no DISPLAY), rolls the driven ball
//! through the grass, saves a screenshot and the stats. The stats must show
//! deformed clumps, and the screenshot must differ from the same script's
//! without the ball, even though the ball itself has left the picture.
//!
//! Without Xvfb and without a display the test is skipped, unless
//! `SWARD_REQUIRE_GPU=1` (CI) or `SWARD_REQUIRE_DISPLAY=1` make that a failure.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

/// An Xvfb server this test started; killed when dropped.
struct Xvfb {
    child: Child,
    display: String,
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn required() -> bool {
    ["SWARD_REQUIRE_GPU", "SWARD_REQUIRE_DISPLAY"]
        .iter()
        .any(|v| std::env::var(v).as_deref() == Ok("1"))
}

/// Starts `Xvfb` on a free display (it picks one and reports it through
/// `-displayfd`), or `None` when it is not installed.
fn start_xvfb() -> Option<Xvfb> {
    let spawned = Command::new("Xvfb")
        .args(["-displayfd", "1", "-screen", "0", "1280x1024x24", "-nolisten", "tcp"])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn();
    let mut child = match spawned {
        Ok(c) => c,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return None,
        Err(e) => panic!("starting Xvfb: {e}"),
    };
    let mut line = String::new();
    let stdout = child.stdout.take().expect("Xvfb's stdout is piped");
    BufReader::new(stdout)
        .read_line(&mut line)
        .expect("reading Xvfb's display number");
    let n: u32 = match line.trim().parse() {
        Ok(n) => n,
        Err(_) => {
            let _ = child.kill();
            panic!("Xvfb reported no display number ({line:?})");
        }
    };
    Some(Xvfb {
        child,
        display: format!(":{n}"),
    })
}

/// The display to run on: the caller's, or a fresh Xvfb (kept alive by the
/// returned guard). `None`: skip.
fn display() -> Option<(String, Option<Xvfb>)> {
    if let Ok(d) = std::env::var("DISPLAY") {
        if !d.is_empty() {
            return Some((d, None));
        }
    }
    match start_xvfb() {
        Some(x) => Some((x.display.clone(), Some(x))),
        None if required() => panic!("no DISPLAY and no Xvfb (apt-get install xvfb); required by SWARD_REQUIRE_*"),
        None => {
            eprintln!("skipping the viewer test: no DISPLAY and no Xvfb (apt-get install xvfb)");
            None
        }
    }
}

fn out_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs `sward view` with `args` and the script `text`; returns its output.
fn run_view(display: &str, dir: &Path, name: &str, text: &str, args: &[&str]) -> std::process::Output {
    let script = dir.join(format!("{name}.script"));
    std::fs::write(&script, text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_sward"))
        .arg("view")
        .arg("--script")
        .arg(&script)
        .args(args)
        .env("DISPLAY", display)
        .env_remove("WAYLAND_DISPLAY")
        .env("WGPU_BACKEND", std::env::var("WGPU_BACKEND").unwrap_or("vulkan".into()))
        .output()
        .expect("running sward view");
    let log = format!(
        "{name}: status {}\nstdout:\n{}\nstderr:\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "{log}");
    println!("{log}");
    out
}

/// The script: the ball rolls through the meadow in front of the `trail`
/// camera, is put behind the camera, out of the picture; one screenshot
/// shaded, one with the refined meshes as wireframe.
fn script(dir: &Path, name: &str) -> String {
    let file = |ext: &str| dir.join(format!("{name}{ext}")).display().to_string();
    format!(
        "# roll the driven ball through the grass, then put it out of view\n\
         drag -13 9.5\n\
         wait 2\n\
         hold right   # rolls to the camera's right\n\
         hold shift   # 4x faster\n\
         wait 10\n\
         release right\n\
         release shift\n\
         drag -30 30  # behind the camera\n\
         wait 2\n\
         screenshot {}\n\
         stats {}\n\
         toggle wireframe\n\
         wait 1\n\
         screenshot {}\n\
         quit\n",
        file(".png"),
        file(".json"),
        file("_wire.png")
    )
}

const ARGS: &[&str] = &[
    "--size",
    "256x144",
    "--msaa",
    "4",
    "--camera",
    "trail",
    "--no-colliders",
    "--lighting",
    "flat",
];

fn read(path: &Path) -> sward::scene::image_io::Image {
    let img = sward::scene::image_io::read_png(path).unwrap();
    assert_eq!((img.width, img.height), (256, 144), "{}", path.display());
    img
}

/// Pixels whose colour differs by more than 0.1 in a channel.
fn changed_pixels(a: &sward::scene::image_io::Image, b: &sward::scene::image_io::Image) -> usize {
    let c = a.channels as usize;
    assert_eq!(b.channels as usize, c);
    a.data
        .chunks(c)
        .zip(b.data.chunks(c))
        .filter(|(p, q)| p.iter().zip(q.iter()).take(3).any(|(x, y)| (x - y).abs() > 0.1))
        .count()
}

/// Pixels of the wireframe's yellow (1, 0.85, 0.1), mostly covered.
fn wire_pixels(img: &sward::scene::image_io::Image) -> usize {
    img.data
        .chunks(img.channels as usize)
        .filter(|p| p[0] > 0.9 && p[1] > 0.8 && p[2] < 0.6)
        .count()
}

fn stats(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap()
}

#[test]
fn driven_ball_deforms_grass_and_changes_the_picture() {
    let t0 = std::time::Instant::now();
    let Some((display, _xvfb)) = display() else {
        return;
    };
    let dir = out_dir("view-test");
    // The paper's recovery in the slots: the trail stays refined meshes,
    // which the wireframe view shows (lasting trails would be bent cards).
    let mut ball_args = ARGS.to_vec();
    ball_args.push("--no-lasting-trails");
    run_view(&display, &dir, "ball", &script(&dir, "ball"), &ball_args);
    let mut no_ball_args = ARGS.to_vec();
    no_ball_args.push("--no-driven-collider");
    run_view(&display, &dir, "no_ball", &script(&dir, "no_ball"), &no_ball_args);

    let with = stats(&dir.join("ball.json"));
    let without = stats(&dir.join("no_ball.json"));
    assert_eq!(with["frame"], 14, "{with}");
    assert!((with["time"].as_f64().unwrap() - 14.0 / 60.0).abs() < 1e-4, "{with}");
    assert_eq!(with["frame_size"], serde_json::json!([256, 144]));
    assert!(with["deformed_clumps"].as_u64().unwrap() > 0, "{with}");
    assert!(with["recovering_tiles"].as_u64().unwrap() > 0, "{with}");
    assert_eq!(with["msaa"], 4);
    assert_eq!(without["deformed_clumps"], 0, "{without}");
    assert_eq!(without["collisions"], false, "{without}");

    let pixels = 256 * 144;
    let changed = changed_pixels(&read(&dir.join("ball.png")), &read(&dir.join("no_ball.png")));
    let wire = wire_pixels(&read(&dir.join("ball_wire.png")));
    let wire_without = wire_pixels(&read(&dir.join("no_ball_wire.png")));
    println!(
        "{changed} of {pixels} pixels differ with the ball's trail; wireframe pixels {wire} vs {wire_without} \
         without the ball; {:.1} s",
        t0.elapsed().as_secs_f64()
    );
    // The trail of pressed grass (the ball is out of the picture).
    assert!(changed > pixels / 400, "only {changed} of {pixels} pixels differ");
    assert!(
        changed < pixels / 4,
        "{changed} of {pixels} pixels differ: more than the trail"
    );
    // Its refined meshes, drawn as wireframe: only where the ball went.
    assert!(wire > 40, "{wire} wireframe pixels");
    assert!(
        wire_without * 10 < wire,
        "{wire_without} yellow pixels without the ball"
    );
}

#[test]
fn script_errors_name_the_file_and_line() {
    let dir = out_dir("view-test-errors");
    let script = dir.join("bad.script");
    std::fs::write(&script, "wait 1\n# fine so far\nhold space\n").unwrap();
    // The script is checked before any window opens: no display needed.
    let out = Command::new(env!("CARGO_BIN_EXE_sward"))
        .args(["view", "--script"])
        .arg(&script)
        .output()
        .expect("running sward view");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(err.contains(&format!("{}:3:", script.display())), "{err}");
    assert!(err.contains("unknown key \"space\""), "{err}");
}

/// The brush (issue 18): with the simulation paused (so the wind stands
/// still), a mowed strip in front of the `trail` camera changes the
/// picture, the query over it reports the mow height, the edits are saved,
/// and undoing the stroke gives the first picture back exactly.
#[test]
fn brush_mows_a_strip_and_undo_restores_the_picture() {
    let Some((display, _xvfb)) = display() else {
        return;
    };
    let dir = out_dir("view-test-brush");
    let file = |name: &str| dir.join(name).display().to_string();
    let edits = dir.join("mowed.edits");
    let _ = std::fs::remove_dir_all(&edits);
    let text = format!(
        "toggle pause\n\
         wait 2\n\
         screenshot {}\n\
         brush mow\n\
         stroke -18 9.5 -6 9.5\n\
         wait 2\n\
         screenshot {}\n\
         query -12 9.5\n\
         save-edits {}\n\
         undo\n\
         wait 2\n\
         screenshot {}\n\
         quit\n",
        file("before.png"),
        file("mowed.png"),
        edits.display(),
        file("undone.png")
    );
    let mut args = ARGS.to_vec();
    args.push("--no-driven-collider");
    let out = run_view(&display, &dir, "brush", &text, &args);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let before = read(&dir.join("before.png"));
    let mowed = read(&dir.join("mowed.png"));
    let undone = read(&dir.join("undone.png"));
    let pixels = 256 * 144;
    let changed = changed_pixels(&before, &mowed);
    assert!(
        changed > pixels / 200,
        "the mowed strip changes {changed} of {pixels} pixels"
    );
    assert_eq!(changed_pixels(&before, &undone), 0, "undo gives the first picture back");
    let query = stdout
        .lines()
        .find(|l| l.starts_with("grass at -12.0, 9.5"))
        .unwrap_or_else(|| panic!("no query line in:\n{stdout}"));
    let tall: f32 = query
        .split(", ")
        .find_map(|p| p.strip_suffix(" m tall"))
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no height in {query:?}"));
    assert!(tall <= 0.08 + 1e-3, "{query}");
    for f in sward::scene::edits::EditMaps::FILES {
        assert!(edits.join(f).is_file(), "{f} saved in {}", edits.display());
    }
}
