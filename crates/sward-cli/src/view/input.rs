//! The viewer's keys: one name per key, shared by the keyboard, the input
//! script (`hold w`, `press m`, `toggle tiles`) and the key list in
//! `--help` and the HUD, so the three cannot drift apart.

use std::collections::HashSet;
use winit::keyboard::KeyCode;

/// A key the viewer reacts to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Key {
    /// Fly forward.
    W,
    /// Fly left.
    A,
    /// Fly back.
    S,
    /// Fly right.
    D,
    /// Fly down.
    Q,
    /// Fly up.
    E,
    /// Faster flying and rolling.
    Shift,
    /// Roll the ball away from the camera.
    Up,
    /// Roll the ball toward the camera.
    Down,
    /// Roll the ball to the left.
    Left,
    /// Roll the ball to the right.
    Right,
    /// Pause / resume the simulation.
    Pause,
    /// One step while paused.
    Step,
    /// Halve the time scale.
    Slower,
    /// Double the time scale.
    Faster,
    /// Tile-state overlay.
    Tiles,
    /// Refined meshes as wireframe.
    Wireframe,
    /// Cycle the lighting view.
    Lighting,
    /// Cycle the MSAA sample count.
    Msaa,
    /// Alpha-to-coverage on / off.
    Coverage,
    /// Vsync on / off.
    Vsync,
    /// Hide / show the HUD.
    Hud,
    /// Quit.
    Quit,
    /// Camera preset 1..=9 of the scene (index 0..=8).
    Camera(u8),
    /// Cycle the grass brush: off, mow, paint, erase.
    Brush,
    /// Undo the last brush stroke.
    Undo,
    /// Save the edits next to the scene file.
    SaveEdits,
}

/// Script names of the keys, in key-list order (camera digits are "1".."9").
const NAMES: &[(&str, Key)] = &[
    ("w", Key::W),
    ("a", Key::A),
    ("s", Key::S),
    ("d", Key::D),
    ("q", Key::Q),
    ("e", Key::E),
    ("shift", Key::Shift),
    ("up", Key::Up),
    ("down", Key::Down),
    ("left", Key::Left),
    ("right", Key::Right),
    ("p", Key::Pause),
    ("n", Key::Step),
    ("[", Key::Slower),
    ("]", Key::Faster),
    ("t", Key::Tiles),
    ("f", Key::Wireframe),
    ("l", Key::Lighting),
    ("m", Key::Msaa),
    ("c", Key::Coverage),
    ("v", Key::Vsync),
    ("h", Key::Hud),
    ("b", Key::Brush),
    ("u", Key::Undo),
    ("g", Key::SaveEdits),
    ("esc", Key::Quit),
];

/// Names `toggle NAME` accepts in a script, and the key each presses.
pub const TOGGLES: &[(&str, Key)] = &[
    ("tiles", Key::Tiles),
    ("wireframe", Key::Wireframe),
    ("lighting", Key::Lighting),
    ("msaa", Key::Msaa),
    ("a2c", Key::Coverage),
    ("vsync", Key::Vsync),
    ("hud", Key::Hud),
    ("pause", Key::Pause),
];

/// The key list of `sward view --help` and the HUD.
pub const KEY_LIST: &str = "  W A S D      fly forward / left / back / right
  Q E          fly down / up
  Shift        fly (and roll) 4x faster
  right mouse  hold and move the mouse: look around
  scroll       flying speed
  arrows       roll the ball over the terrain (up = away from the camera)
  left mouse   drag: put the ball where the mouse points on the terrain (with a brush: apply it)
  P            pause / resume the simulation
  N            one simulation step while paused
  [ ]          time scale / 2, x 2 (1/8 .. 8)
  T            tile states overlay (red colliding, green recovering)
  F            refined meshes of deformed clumps as wireframe
  L            lighting view: shaded, light only, ambient occlusion only
  M            cycle MSAA 1/2/4/8 (those the adapter supports)
  C            alpha-to-coverage on / off (A is taken by flying)
  V            vsync on / off
  H            hide / show the HUD
  1 .. 9       camera preset of the scene
  B            grass brush: off, mow, paint, erase (the HUD shows the grass under the cursor)
  U            undo the last brush stroke
  G            save the edits next to the scene file (read back with it)
  Esc          quit";

impl Key {
    /// The key a script names (`w`, `shift`, `up`, `[`, `esc`, `1`, ...).
    pub fn from_name(name: &str) -> Option<Key> {
        let lower = name.to_ascii_lowercase();
        if let Some(&(_, k)) = NAMES.iter().find(|(n, _)| *n == lower) {
            return Some(k);
        }
        match lower.as_bytes() {
            [d @ b'1'..=b'9'] => Some(Key::Camera(d - b'1')),
            _ => None,
        }
    }

    /// Every key name, for error messages.
    pub fn all_names() -> String {
        let mut names: Vec<&str> = NAMES.iter().map(|(n, _)| *n).collect();
        names.push("1..9");
        names.join(", ")
    }

    /// The viewer key of a physical key, if any.
    pub fn from_code(code: KeyCode) -> Option<Key> {
        Some(match code {
            KeyCode::KeyW => Key::W,
            KeyCode::KeyA => Key::A,
            KeyCode::KeyS => Key::S,
            KeyCode::KeyD => Key::D,
            KeyCode::KeyQ => Key::Q,
            KeyCode::KeyE => Key::E,
            KeyCode::ShiftLeft | KeyCode::ShiftRight => Key::Shift,
            KeyCode::ArrowUp => Key::Up,
            KeyCode::ArrowDown => Key::Down,
            KeyCode::ArrowLeft => Key::Left,
            KeyCode::ArrowRight => Key::Right,
            KeyCode::KeyP => Key::Pause,
            KeyCode::KeyN => Key::Step,
            KeyCode::BracketLeft => Key::Slower,
            KeyCode::BracketRight => Key::Faster,
            KeyCode::KeyT => Key::Tiles,
            KeyCode::KeyF => Key::Wireframe,
            KeyCode::KeyL => Key::Lighting,
            KeyCode::KeyM => Key::Msaa,
            KeyCode::KeyC => Key::Coverage,
            KeyCode::KeyV => Key::Vsync,
            KeyCode::KeyH => Key::Hud,
            KeyCode::Escape => Key::Quit,
            KeyCode::KeyB => Key::Brush,
            KeyCode::KeyU => Key::Undo,
            KeyCode::KeyG => Key::SaveEdits,
            KeyCode::Digit1 => Key::Camera(0),
            KeyCode::Digit2 => Key::Camera(1),
            KeyCode::Digit3 => Key::Camera(2),
            KeyCode::Digit4 => Key::Camera(3),
            KeyCode::Digit5 => Key::Camera(4),
            KeyCode::Digit6 => Key::Camera(5),
            KeyCode::Digit7 => Key::Camera(6),
            KeyCode::Digit8 => Key::Camera(7),
            KeyCode::Digit9 => Key::Camera(8),
            _ => return None,
        })
    }

    /// Whether the key acts while held (movement) rather than once per press.
    pub fn is_held(self) -> bool {
        matches!(
            self,
            Key::W
                | Key::A
                | Key::S
                | Key::D
                | Key::Q
                | Key::E
                | Key::Shift
                | Key::Up
                | Key::Down
                | Key::Left
                | Key::Right
        )
    }
}

/// Keys held down, from the keyboard and the script alike.
#[derive(Default, Debug)]
pub struct Held(HashSet<Key>);

impl Held {
    /// Marks `key` as held or released.
    pub fn set(&mut self, key: Key, down: bool) {
        if down {
            self.0.insert(key);
        } else {
            self.0.remove(&key);
        }
    }

    /// 1 when `key` is held, else 0.
    pub fn axis(&self, key: Key) -> f32 {
        self.0.contains(&key) as u32 as f32
    }

    /// Whether `key` is held.
    pub fn has(&self, key: Key) -> bool {
        self.0.contains(&key)
    }

    /// Releases everything (the window lost focus).
    pub fn clear(&mut self) {
        self.0.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_toggles_name_keys() {
        for (name, key) in NAMES {
            assert_eq!(Key::from_name(name), Some(*key), "{name}");
            assert_eq!(Key::from_name(&name.to_uppercase()), Some(*key), "{name}");
        }
        assert_eq!(Key::from_name("3"), Some(Key::Camera(2)));
        assert_eq!(Key::from_name("0"), None);
        assert_eq!(Key::from_name("space"), None);
        assert!(TOGGLES.iter().all(|(_, k)| !k.is_held()));
    }

    #[test]
    fn readme_has_the_key_list_and_script_commands() {
        let readme = include_str!("../../../../README.md");
        assert!(
            readme.contains(KEY_LIST),
            "README's key list differs from input::KEY_LIST"
        );
        assert!(
            readme.contains(crate::view::script::SUMMARY),
            "README's script commands differ from script::SUMMARY"
        );
    }

    #[test]
    fn key_list_mentions_every_action_key() {
        for (name, key) in NAMES.iter().filter(|(_, k)| !k.is_held()) {
            let label = if *name == "esc" {
                "Esc".to_string()
            } else {
                name.to_uppercase()
            };
            assert!(KEY_LIST.contains(&label), "{key:?} ({label}) missing from the key list");
        }
    }
}
