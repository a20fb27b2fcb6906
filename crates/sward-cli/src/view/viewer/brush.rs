//! The viewer's grass brush (issue 18): B cycles mow, paint and erase, the
//! left mouse applies it where it points on the terrain (a stroke is one
//! press of the button, dabs as the mouse moves), U undoes the last
//! stroke, G saves the edits next to the scene; the HUD shows the grass
//! query under the cursor.

use super::Viewer;
use anyhow::Result;
use glam::Vec2;
use sward::scene::edits::{Edit, EditShape};

/// What the left mouse does.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Tool {
    /// Drags the ball.
    #[default]
    Off,
    /// Caps the grass at [`Brush::mow_height`].
    Mow,
    /// Adds extent (grows grass).
    Paint,
    /// Removes the grass.
    Erase,
}

impl Tool {
    /// The word the HUD and scripts use.
    pub fn name(self) -> &'static str {
        match self {
            Tool::Off => "off",
            Tool::Mow => "mow",
            Tool::Paint => "paint",
            Tool::Erase => "erase",
        }
    }

    /// The tool a script names.
    pub fn from_name(s: &str) -> Option<Tool> {
        [Tool::Off, Tool::Mow, Tool::Paint, Tool::Erase]
            .into_iter()
            .find(|t| t.name().eq_ignore_ascii_case(s))
    }

    fn next(self) -> Tool {
        match self {
            Tool::Off => Tool::Mow,
            Tool::Mow => Tool::Paint,
            Tool::Paint => Tool::Erase,
            Tool::Erase => Tool::Off,
        }
    }
}

/// The brush and its strokes.
#[derive(Clone, Debug)]
pub struct Brush {
    /// The tool.
    pub tool: Tool,
    /// Radius of a dab, metres.
    pub radius: f32,
    /// The mow tool's cap, metres.
    pub mow_height: f32,
    /// The paint tool's extent added at a dab's centre.
    pub strength: f32,
    /// Dabs of each finished stroke (what U undoes).
    strokes: Vec<usize>,
    /// Dabs of the stroke in progress and where the last one landed.
    current: Option<(usize, Vec2)>,
}

impl Default for Brush {
    fn default() -> Self {
        Self {
            tool: Tool::Off,
            radius: 1.0,
            mow_height: 0.08,
            strength: 0.5,
            strokes: Vec::new(),
            current: None,
        }
    }
}

impl Brush {
    /// The edit of one dab at ground point `p` (x, z).
    pub fn dab(&self, p: Vec2) -> Option<Edit> {
        let circle = EditShape::Circle {
            center: p,
            radius: self.radius,
        };
        match self.tool {
            Tool::Off => None,
            Tool::Mow => Some(Edit::Mow {
                shape: circle,
                height: self.mow_height,
            }),
            Tool::Paint => Some(Edit::Paint {
                center: p,
                radius: self.radius,
                strength: self.strength,
            }),
            Tool::Erase => Some(Edit::Erase(circle)),
        }
    }
}

impl Viewer {
    /// B: the next tool.
    pub(super) fn next_tool(&mut self) -> String {
        self.set_tool(self.brush.tool.next())
    }

    /// Picks `tool`; says why it cannot edit when the field is not editable.
    pub fn set_tool(&mut self, tool: Tool) -> String {
        self.end_stroke();
        self.brush.tool = tool;
        if tool != Tool::Off && !self.world.layer.field().is_editable() {
            return format!(
                "brush {}: this field cannot be edited (a ground mesh, or too many tiles for one slot each)",
                tool.name()
            );
        }
        match tool {
            Tool::Off => "brush off: the left mouse drags the ball".into(),
            Tool::Mow => format!(
                "brush: mow to {} m (left mouse), U undoes a stroke",
                self.brush.mow_height
            ),
            Tool::Paint => format!("brush: paint grass, +{} extent (left mouse)", self.brush.strength),
            Tool::Erase => "brush: erase grass (left mouse)".into(),
        }
    }

    /// Whether the left mouse is the brush's.
    pub fn brushing(&self) -> bool {
        self.brush.tool != Tool::Off
    }

    /// A dab of the stroke at ground point `p`, when it lies a third of the
    /// radius or more from the stroke's last one (the first always lands).
    pub fn dab(&mut self, p: Vec2) -> Result<()> {
        if let Some((_, last)) = self.brush.current {
            if last.distance(p) < self.brush.radius / 3.0 {
                return Ok(());
            }
        }
        let Some(edit) = self.brush.dab(p) else { return Ok(()) };
        match self.world.layer.edit(&edit) {
            Ok(tiles) => {
                let n = self.brush.current.map_or(0, |(n, _)| n) + 1;
                self.brush.current = Some((n, p));
                self.message = format!("{} at {:.1}, {:.1}: {tiles} tiles regenerated", edit.tool(), p.x, p.y);
            }
            Err(e) => self.message = format!("{}: {e}", edit.tool()),
        }
        Ok(())
    }

    /// A straight stroke from `a` to `b` (ground x, z), dabs a third of the
    /// radius apart: the script's `stroke`.
    pub fn stroke(&mut self, a: Vec2, b: Vec2) -> Result<()> {
        self.end_stroke();
        let step = self.brush.radius / 3.0;
        let n = (a.distance(b) / step).ceil().max(1.0) as u32;
        for i in 0..=n {
            self.dab(a.lerp(b, i as f32 / n as f32))?;
        }
        self.end_stroke();
        Ok(())
    }

    /// The button went up: the stroke is one undo step.
    pub fn end_stroke(&mut self) {
        if let Some((n, _)) = self.brush.current.take() {
            self.brush.strokes.push(n);
        }
    }

    /// U: undoes the last stroke, dab by dab.
    pub(super) fn undo_stroke(&mut self) -> String {
        self.end_stroke();
        let Some(n) = self.brush.strokes.pop() else {
            return "nothing to undo".into();
        };
        let mut tiles = 0;
        for _ in 0..n {
            match self.world.layer.undo_edit() {
                Ok(Some(t)) => tiles += t,
                Ok(None) => break,
                Err(e) => return format!("undo: {e}"),
            }
        }
        format!("stroke of {n} dabs undone: {tiles} tiles regenerated")
    }

    /// G: writes the edit maps where the scene file reads them back.
    pub(super) fn save_edits(&mut self, dir: Option<&std::path::Path>) -> String {
        let given = dir.is_some();
        let dir = dir.map(|d| d.to_path_buf()).unwrap_or_else(|| self.edits_dir.clone());
        let hint = if self.scene_file.is_none() && !given {
            " (the embedded default scene has no file to read them: use a copy of scenes/default.toml with [maps] edits = \"sward.edits\")"
        } else {
            ""
        };
        match self.world.layer.save_edits(&dir) {
            Ok(()) => format!("edits saved in {}{hint}", dir.display()),
            Err(e) => format!("saving the edits: {e}"),
        }
    }

    /// The grass query at the ground point under the cursor, for the HUD.
    pub fn query_line(&self) -> Option<String> {
        let p = self.cursor_ground?;
        let q = self.world.layer.grass_at(p, 0.5).ok()?;
        Some(format!(
            "grass at {:.1}, {:.1}: {:.1} clumps/m², {:.2} m tall, {:.0} % deformed",
            p.x,
            p.y,
            q.density,
            q.standing_height,
            q.deformed * 100.0
        ))
    }
}
