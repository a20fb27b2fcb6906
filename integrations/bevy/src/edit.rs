//! Runtime edits and grass queries in a Bevy app (sward issue 18).
//!
//! * [`GrassEdits`]: mow, paint and erase the grass, undo, save: queued from
//!   any system and applied by the render world before its next frame, so
//!   only the tiles an edit touches are generated again (the field must be
//!   editable: [`crate::GrassField::editable`]).
//! * [`GrassProbe`]: "is this entity standing in grass, and how much?" A
//!   probe's answer (density, standing height, deformed share) is computed
//!   on the CPU by the render world from its position and written back a
//!   frame later, with no GPU stall.

use bevy::prelude::*;
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
pub use sward::scene::edits::{Edit, EditShape};
pub use sward::GrassQuery;

/// A queued change of the grass.
#[derive(Clone, Debug)]
pub enum GrassCommand {
    /// Paint, erase or mow.
    Edit(Edit),
    /// Undo the last edit.
    Undo,
    /// Save the edit maps as PNGs in a folder (a scene file reads them back).
    Save(PathBuf),
}

/// The edits queue: `edits.edit(Edit::Mow { .. })` from any system. Errors
/// (a bad brush, a field that is not editable) are logged once each and
/// kept in [`GrassEdits::last_error`].
#[derive(Resource, Clone, Default)]
pub struct GrassEdits(pub(crate) Arc<Mutex<EditQueue>>);

#[derive(Default)]
pub(crate) struct EditQueue {
    pub(crate) commands: Vec<GrassCommand>,
    pub(crate) last_error: Option<String>,
    pub(crate) applied: u64,
}

impl GrassEdits {
    /// Queues an edit.
    pub fn edit(&self, edit: Edit) {
        self.push(GrassCommand::Edit(edit));
    }

    /// Queues an undo of the last edit.
    pub fn undo(&self) {
        self.push(GrassCommand::Undo);
    }

    /// Queues a save of the edit maps into `dir`.
    pub fn save(&self, dir: impl Into<PathBuf>) {
        self.push(GrassCommand::Save(dir.into()));
    }

    fn push(&self, c: GrassCommand) {
        if let Ok(mut q) = self.0.lock() {
            q.commands.push(c);
        }
    }

    /// The last command the render world refused, and why.
    pub fn last_error(&self) -> Option<String> {
        self.0.lock().ok().and_then(|q| q.last_error.clone())
    }

    /// Commands applied so far (edits, undos and saves that succeeded).
    pub fn applied(&self) -> u64 {
        self.0.lock().map_or(0, |q| q.applied)
    }

    /// Takes the queued commands (the render world, before its frame).
    pub(crate) fn take(&self) -> Vec<GrassCommand> {
        self.0
            .lock()
            .map(|mut q| std::mem::take(&mut q.commands))
            .unwrap_or_default()
    }

    pub(crate) fn result(&self, r: Result<(), String>) {
        if let Ok(mut q) = self.0.lock() {
            match r {
                Ok(()) => q.applied += 1,
                Err(e) => {
                    warn!("sward: {e}");
                    q.last_error = Some(e);
                }
            }
        }
    }
}

/// Asks what grass grows within `radius` metres of the entity's ground
/// position each frame; [`GrassProbe::grass`] holds the answer of a frame
/// or two ago (`None` until the first arrives, or without a layer).
#[derive(Component, Clone, Debug, Default)]
pub struct GrassProbe {
    /// Radius of the disc asked about, metres.
    pub radius: f32,
    /// The latest answer.
    pub grass: Option<GrassQuery>,
}

impl GrassProbe {
    /// A probe of `radius` metres.
    pub fn new(radius: f32) -> Self {
        Self { radius, grass: None }
    }
}

/// Probe answers, written by the render world, read by the main world.
#[derive(Resource, Clone, Default)]
pub(crate) struct ProbeAnswers(pub(crate) Arc<Mutex<HashMap<Entity, GrassQuery>>>);

pub(crate) fn build(app: &mut App) {
    app.init_resource::<GrassEdits>()
        .init_resource::<ProbeAnswers>()
        .add_systems(First, publish_answers);
}

fn publish_answers(answers: Res<ProbeAnswers>, mut probes: Query<(Entity, &mut GrassProbe)>) {
    let Ok(map) = answers.0.lock() else { return };
    for (e, mut p) in &mut probes {
        if let Some(q) = map.get(&e) {
            p.grass = Some(*q);
        }
    }
}

/// The render world's half: applies the queued commands to `layer` (between
/// its frames) and answers the probes (entity, ground x z, radius).
pub(crate) fn apply_and_answer(
    layer: &mut sward::GrassLayer,
    edits: &GrassEdits,
    answers: &ProbeAnswers,
    probes: &[(Entity, Vec2, f32)],
) {
    for c in edits.take() {
        let r = match &c {
            GrassCommand::Edit(e) => layer.edit(e).map(|_| ()),
            GrassCommand::Undo => layer.undo_edit().map(|_| ()),
            GrassCommand::Save(dir) => layer.save_edits(dir),
        };
        edits.result(r.map_err(|e| format!("grass {c:?} refused: {e}")));
    }
    let Ok(mut map) = answers.0.lock() else { return };
    map.clear();
    for &(e, p, radius) in probes {
        if let Ok(q) = layer.grass_at(p, radius) {
            map.insert(e, q);
        }
    }
}
