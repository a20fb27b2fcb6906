//! Input scripts for `sward view --script FILE`: one command per line, `#`
//! starts a comment. Commands run between frames; `wait N` renders N
//! frames. With a script the simulation takes a fixed 1/60 s per frame, so
//! a script gives the same frames on every run.
//!
//! ```text
//! wait N              render N frames (N >= 1)
//! hold KEY            press and keep KEY down (w, a, s, d, q, e, shift, up, down, left, right, ...)
//! release KEY         let KEY go
//! press KEY           press and release KEY once (p, n, [, ], t, f, l, m, c, v, h, 1..9)
//! toggle NAME         tiles, wireframe, lighting, msaa, a2c, vsync, hud or pause (as its key)
//! drag X Z            put the driven ball at terrain position X, Z (metres)
//! look YAW PITCH      turn the camera by degrees (yaw to the right, pitch up)
//! camera PRESET       jump to a camera preset of the scene, by name
//! brush TOOL          mow, paint, erase or off (the grass brush, as B)
//! stroke X0 Z0 X1 Z1  a brush stroke along the ground from X0, Z0 to X1, Z1
//! undo                undo the last brush stroke (as U)
//! save-edits DIR      write the edit maps into DIR (G writes them beside the scene)
//! query X Z           print the grass query at ground X, Z (and show it on the HUD)
//! screenshot FILE.png write the last rendered frame (without the HUD)
//! stats FILE.json     write the last frame's statistics
//! quit                stop here (exit status 0)
//! ```

use super::input::{Key, TOGGLES};
use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};

/// One script command.
#[derive(Clone, Debug, PartialEq)]
pub enum Command {
    /// Render this many frames.
    Wait(u32),
    /// Key down (and kept down).
    Hold(Key),
    /// Key up.
    Release(Key),
    /// Key down and up: one action.
    Press(Key),
    /// Driven ball to a ground position.
    Drag(f32, f32),
    /// Camera turn, degrees.
    Look(f32, f32),
    /// Camera preset by name.
    Camera(String),
    /// Save the last frame as PNG.
    Screenshot(PathBuf),
    /// Save the last frame's statistics as JSON.
    Stats(PathBuf),
    /// End the run.
    Quit,
    /// Pick the brush's tool (by name, checked).
    Brush(String),
    /// A brush stroke from one ground point to another.
    Stroke(glam::Vec2, glam::Vec2),
    /// Undo the last stroke.
    Undo,
    /// Save the edit maps in a folder.
    SaveEdits(PathBuf),
    /// Print the grass query at a ground point.
    Query(f32, f32),
}

/// A parsed script.
#[derive(Clone, Debug)]
pub struct Script {
    /// The file, for messages.
    pub path: PathBuf,
    /// Commands with their 1-based line numbers.
    pub commands: Vec<(usize, Command)>,
    /// The text of each line, comments removed, for messages.
    lines: Vec<String>,
}

/// The commands, for `--help` and the README.
pub const SUMMARY: &str = "  wait N               render N frames (1/60 s of simulation each)
  hold KEY             keep a movement key down (w a s d q e shift up down left right)
  release KEY          let it go
  press KEY            press a key once (p n [ ] t f l m c v h b u g esc 1..9)
  toggle NAME          tiles, wireframe, lighting, msaa, a2c, vsync, hud or pause
  drag X Z             put the driven ball at terrain position X, Z (metres)
  look YAW PITCH       turn the camera by degrees (right, up)
  camera PRESET        jump to a camera preset of the scene
  brush TOOL           grass brush: mow, paint, erase or off
  stroke X0 Z0 X1 Z1   a brush stroke along the ground (metres)
  undo                 undo the last brush stroke
  save-edits DIR       write the edit maps into DIR
  query X Z            print the grass query at ground X, Z
  screenshot FILE.png  write the last rendered frame (without the HUD)
  stats FILE.json      write the last frame's statistics
  quit                 stop (exit status 0; so does the end of the script)";

const COMMANDS: &str =
    "wait, hold, release, press, toggle, drag, look, camera, brush, stroke, undo, save-edits, query, screenshot, stats, quit";

impl Script {
    /// Reads and parses `path`.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).with_context(|| format!("reading script {}", path.display()))?;
        Self::parse(&text, path)
    }

    /// Parses script text; errors name `path` and the line.
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        let mut commands = Vec::new();
        let mut rendered = false;
        let lines: Vec<String> = text
            .lines()
            .map(|raw| raw.split('#').next().unwrap_or("").trim().to_string())
            .collect();
        for (i, line) in lines.iter().enumerate() {
            if line.is_empty() {
                continue;
            }
            let at = || format!("{}:{}", path.display(), i + 1);
            let cmd = parse_line(line).with_context(|| format!("{}: {line:?}", at()))?;
            match &cmd {
                Command::Wait(_) => rendered = true,
                Command::Screenshot(_) | Command::Stats(_) if !rendered => {
                    bail!(
                        "{}: {line:?}: no frame is rendered yet (put a `wait N` before it)",
                        at()
                    )
                }
                _ => {}
            }
            commands.push((i + 1, cmd));
        }
        Ok(Self {
            path: path.to_path_buf(),
            commands,
            lines,
        })
    }
}

/// One command from a line without its comment; errors say what the
/// command takes, the caller adds where.
fn parse_line(line: &str) -> Result<Command> {
    let words: Vec<&str> = line.split_whitespace().collect();
    let (name, args) = words.split_first().context("empty line")?;
    // The arguments, once there are as many as the command takes.
    let want = |n: usize, usage: &str| -> Result<&[&str]> {
        if args.len() != n {
            bail!("`{name}` takes {usage}, got {} argument(s)", args.len());
        }
        Ok(args)
    };
    Ok(match *name {
        "wait" => Command::Wait(frame_count(want(1, "a frame count")?[0])?),
        "hold" | "release" => {
            let k = held_key(want(1, "a key")?[0])?;
            if *name == "hold" {
                Command::Hold(k)
            } else {
                Command::Release(k)
            }
        }
        "press" => Command::Press(key(want(1, "a key")?[0])?),
        "toggle" => Command::Press(toggle_key(want(1, "a name")?[0])?),
        "drag" => {
            let xz = want(2, "X Z")?;
            Command::Drag(number(xz[0])?, number(xz[1])?)
        }
        "look" => {
            let turn = want(2, "YAW PITCH in degrees")?;
            Command::Look(number(turn[0])?, number(turn[1])?)
        }
        "camera" => Command::Camera(want(1, "a preset name")?[0].to_string()),
        "screenshot" => Command::Screenshot(file(want(1, "a file name")?[0], "png")?),
        "stats" => Command::Stats(file(want(1, "a file name")?[0], "json")?),
        "quit" => {
            want(0, "no arguments")?;
            Command::Quit
        }
        "brush" => {
            let t = want(1, "a tool (mow, paint, erase, off)")?[0];
            if super::viewer::Tool::from_name(t).is_none() {
                bail!("unknown brush tool {t:?} (tools: mow, paint, erase, off)");
            }
            Command::Brush(t.to_string())
        }
        "stroke" => {
            let v = want(4, "X0 Z0 X1 Z1")?;
            let n = v.iter().map(|s| number(s)).collect::<Result<Vec<_>>>()?;
            Command::Stroke(glam::Vec2::new(n[0], n[1]), glam::Vec2::new(n[2], n[3]))
        }
        "undo" => {
            want(0, "no arguments")?;
            Command::Undo
        }
        "save-edits" => Command::SaveEdits(PathBuf::from(want(1, "a folder")?[0])),
        "query" => {
            let xz = want(2, "X Z")?;
            Command::Query(number(xz[0])?, number(xz[1])?)
        }
        other => bail!("unknown command {other:?} (commands: {COMMANDS})"),
    })
}

/// `wait`'s count: zero frames would make a `wait` that does nothing.
fn frame_count(s: &str) -> Result<u32> {
    let n: u32 = s.parse().with_context(|| format!("{s:?} is not a frame count"))?;
    if n == 0 {
        bail!("`wait` needs at least 1 frame");
    }
    Ok(n)
}

/// A finite number: NaN or infinity would poison the ball or the camera.
fn number(s: &str) -> Result<f32> {
    let v: f32 = s.parse().with_context(|| format!("{s:?} is not a number"))?;
    if !v.is_finite() {
        bail!("{s:?} is not finite");
    }
    Ok(v)
}

fn key(s: &str) -> Result<Key> {
    Key::from_name(s).with_context(|| format!("unknown key {s:?} (keys: {})", Key::all_names()))
}

/// A key for `hold` and `release`: holding a key that acts once per press
/// would do nothing, so that is an error pointing at `press`.
fn held_key(s: &str) -> Result<Key> {
    let k = key(s)?;
    if !k.is_held() {
        bail!("{s:?} acts once per press: use `press {s}`");
    }
    Ok(k)
}

/// The key of a toggle named as in [`TOGGLES`] (any case).
fn toggle_key(s: &str) -> Result<Key> {
    let names: Vec<&str> = TOGGLES.iter().map(|(n, _)| *n).collect();
    TOGGLES
        .iter()
        .find(|(n, _)| n.eq_ignore_ascii_case(s))
        .map(|(_, k)| *k)
        .with_context(|| format!("unknown toggle {s:?} (toggles: {})", names.join(", ")))
}

/// An output file, whose extension must say its format (`ext`, any case).
fn file(s: &str, ext: &str) -> Result<PathBuf> {
    let p = PathBuf::from(s);
    if !p.extension().is_some_and(|e| e.eq_ignore_ascii_case(ext)) {
        bail!("{s:?} must end in .{ext}");
    }
    Ok(p)
}

/// What the viewer does before the next frame.
#[derive(Debug, PartialEq)]
pub enum Next {
    /// Run these commands (with their lines), then render a frame.
    Frame(Vec<(usize, Command)>),
    /// Run these commands, then stop: the script ended or said `quit`.
    End(Vec<(usize, Command)>),
}

/// Plays a script frame by frame.
#[derive(Debug)]
pub struct Runner {
    script: Script,
    next: usize,
    frames_left: u32,
}

impl Runner {
    /// Starts at the first command.
    pub fn new(script: Script) -> Self {
        Self {
            script,
            next: 0,
            frames_left: 0,
        }
    }

    /// "FILE:LINE: TEXT" of a command's line, for messages.
    pub fn locate(&self, line: usize) -> String {
        let text = self.script.lines.get(line.wrapping_sub(1)).map_or("", |s| s.as_str());
        format!("{}:{line}: {text}", self.script.path.display())
    }

    /// The commands before the next frame, up to the next `wait`.
    pub fn advance(&mut self) -> Next {
        let mut run = Vec::new();
        loop {
            if self.frames_left > 0 {
                self.frames_left -= 1;
                return Next::Frame(run);
            }
            let Some((line, cmd)) = self.script.commands.get(self.next).cloned() else {
                return Next::End(run);
            };
            self.next += 1;
            match cmd {
                Command::Wait(n) => self.frames_left = n,
                Command::Quit => {
                    run.push((line, cmd));
                    return Next::End(run);
                }
                c => run.push((line, c)),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Script> {
        Script::parse(text, Path::new("test.script"))
    }

    #[test]
    fn parses_every_command_and_skips_comments() {
        let s = parse(
            "# a comment\n\nwait 2\nhold shift # faster\nrelease shift\npress m\ntoggle a2c\n\
             drag -3.5 4\nlook 10 -5\ncamera closeup\nscreenshot out/a.png\nstats s.json\nquit\n",
        )
        .unwrap();
        let cmds: Vec<Command> = s.commands.iter().map(|(_, c)| c.clone()).collect();
        assert_eq!(
            cmds,
            vec![
                Command::Wait(2),
                Command::Hold(Key::Shift),
                Command::Release(Key::Shift),
                Command::Press(Key::Msaa),
                Command::Press(Key::Coverage),
                Command::Drag(-3.5, 4.0),
                Command::Look(10.0, -5.0),
                Command::Camera("closeup".into()),
                Command::Screenshot("out/a.png".into()),
                Command::Stats("s.json".into()),
                Command::Quit,
            ]
        );
        assert_eq!(s.commands[0].0, 3, "line numbers count comments and blank lines");
    }

    #[test]
    fn errors_name_the_file_and_line() {
        for (text, line, what) in [
            ("wait 1\njump 3\n", 2, "unknown command"),
            ("wait 0\n", 1, "at least 1"),
            ("wait x\n", 1, "frame count"),
            ("\n\nhold space\n", 3, "unknown key"),
            ("hold m\n", 1, "press m"),
            ("drag 1\n", 1, "X Z"),
            ("drag 1 nan\n", 1, "not finite"),
            ("toggle sky\n", 1, "unknown toggle"),
            ("wait 1\nscreenshot a.jpg\n", 2, ".png"),
            ("screenshot a.png\n", 1, "no frame"),
            ("wait 1\nquit now\n", 2, "no arguments"),
        ] {
            let e = format!("{:#}", parse(text).unwrap_err());
            assert!(e.starts_with(&format!("test.script:{line}:")), "{text:?}: {e}");
            assert!(e.contains(what), "{text:?}: {e}");
        }
    }

    /// The cargo-fuzz corpus of the `script` target (fuzz/corpus/script):
    /// every input parses or fails with an error, never a panic.
    #[test]
    fn fuzz_corpus_never_panics() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/corpus/script");
        let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
            .unwrap_or_else(|e| panic!("reading the corpus {}: {e}", dir.display()))
            .map(|entry| entry.expect("listing the corpus").path())
            .filter(|p| p.is_file())
            .collect();
        files.sort();
        assert!(!files.is_empty(), "the corpus {} is empty", dir.display());
        let panicked: Vec<&PathBuf> = files
            .iter()
            .filter(|path| {
                let bytes = std::fs::read(path).unwrap();
                std::panic::catch_unwind(|| {
                    if let Ok(text) = std::str::from_utf8(&bytes) {
                        let _ = Script::parse(text, Path::new("fuzz.script"));
                    }
                })
                .is_err()
            })
            .collect();
        assert!(panicked.is_empty(), "these script inputs panicked: {panicked:#?}");
    }

    #[test]
    fn runner_locates_lines_for_messages() {
        let r = Runner::new(parse("wait 1\n\ndrag 100 0  # off the terrain\n").unwrap());
        assert_eq!(r.locate(3), "test.script:3: drag 100 0");
    }

    #[test]
    fn runner_renders_wait_frames_between_commands() {
        let s = parse("press t\nwait 2\nstats a.json\nwait 1\nquit\nwait 5\n").unwrap();
        let mut r = Runner::new(s);
        assert_eq!(r.advance(), Next::Frame(vec![(1, Command::Press(Key::Tiles))]));
        assert_eq!(r.advance(), Next::Frame(vec![]));
        assert_eq!(r.advance(), Next::Frame(vec![(3, Command::Stats("a.json".into()))]));
        assert_eq!(r.advance(), Next::End(vec![(5, Command::Quit)]));
        let mut r = Runner::new(parse("wait 1\nscreenshot a.png\n").unwrap());
        assert_eq!(r.advance(), Next::Frame(vec![]));
        assert!(matches!(r.advance(), Next::End(v) if v.len() == 1));
    }
}
