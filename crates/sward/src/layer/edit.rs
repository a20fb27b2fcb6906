//! The layer's runtime edits and grass queries (issue 18).

use super::query::GrassQuery;
use super::GrassLayer;
use crate::scene::edits::Edit;
use crate::{Error, Result};
use glam::Vec2;

impl GrassLayer {
    /// Applies a paint, erase or mow edit: the edit maps change, and the
    /// tiles that read the changed texels are generated again on the GPU in
    /// the next frame's [`GrassLayer::record_compute`]; every other tile
    /// keeps its clumps and their state. Returns the tiles regenerated.
    /// Call it between frames (not between [`GrassLayer::prepare`] and
    /// [`GrassLayer::end_frame`]). A bad edit, or a field that is not
    /// editable ([`crate::FieldConfig::editable`]), is an error and changes
    /// nothing.
    pub fn edit(&mut self, edit: &Edit) -> Result<usize> {
        self.check_between_frames()?;
        let changed = self.field.apply_edit(&self.ctx.queue, edit)?;
        self.regenerated(&changed);
        Ok(changed.len())
    }

    /// Undoes the last edit (its tiles are generated again); returns the
    /// tiles regenerated, `None` when there is nothing to undo.
    pub fn undo_edit(&mut self) -> Result<Option<usize>> {
        self.check_between_frames()?;
        let Some(changed) = self.field.undo_edit(&self.ctx.queue)? else {
            return Ok(None);
        };
        self.regenerated(&changed);
        Ok(Some(changed.len()))
    }

    /// Saves the edit maps as PNGs in `dir` (see
    /// [`crate::scene::edits::EditMaps::save`]); a scene file reads them
    /// back from `[maps] edits`, or from the folder named like it with
    /// `.edits` ([`crate::scene::file::edits_dir`]).
    pub fn save_edits(&self, dir: &std::path::Path) -> Result<()> {
        match self.field.edit_maps() {
            Some(e) => e.save(dir),
            None => Err(Error::invalid(
                "edits",
                "the field is not editable, so it has no edit maps",
            )),
        }
    }

    /// Counts the edits and undos that changed tiles: a host that draws
    /// something from the layout maps (the demo's ground colour) redraws it
    /// from [`GrassLayer::layout_maps`] when this moves.
    pub fn edit_revision(&self) -> u64 {
        self.edit_revision
    }

    /// The layout maps the field is generated from, edits included: the
    /// field's own for an editable or streamed field, `None` otherwise (the
    /// scene's maps, unchanged).
    pub fn layout_maps(&self) -> Option<&crate::LayoutMaps> {
        self.field.layout_maps()
    }

    fn check_between_frames(&self) -> Result<()> {
        if self.pending.is_some() {
            return Err(Error::invalid(
                "edit",
                "a frame is prepared and not ended: edit between end_frame and the next prepare",
            ));
        }
        Ok(())
    }

    /// Tile slots generated again: their refined meshes go back to the
    /// pool, and the culling takes their new ranges.
    fn regenerated(&mut self, changed: &[u32]) {
        if changed.is_empty() {
            return;
        }
        self.tiles_edited += changed.len() as u32;
        self.edit_revision += 1;
        if let Some(sim) = &mut self.sim {
            sim.release_tiles(&self.field, changed);
        }
        self.draw.refresh_tiles(&self.ctx.queue, &self.field, changed);
        for d in self.views.each_mut() {
            d.refresh_tiles(&self.ctx.queue, &self.field, changed);
        }
    }

    /// What grows within `radius` metres of the ground point `at` (x, z):
    /// see [`GrassQuery`]. Answered on the CPU from the layout maps with
    /// their edits and the latest per-leaf counts of deformed clumps that
    /// arrived (a frame or more late); never waits for the GPU. A field on
    /// a ground mesh is not answered (an error).
    pub fn grass_at(&self, at: Vec2, radius: f32) -> Result<GrassQuery> {
        let Some(maps) = self.field.layout_maps().or(self.query.maps.as_ref()) else {
            return Err(Error::invalid(
                "grass query",
                "grass queries are answered over heightfield terrains; this field grows on a ground mesh",
            ));
        };
        let mut q = super::query::from_maps(maps, &self.query.rect, &self.field.config, at, radius)?;
        if let Some((_, counts)) = self.sim.as_ref().and_then(|s| s.deformed_per_leaf()) {
            q.deformed = super::query::deformed_fraction(&self.field, counts, &self.query.leaf_of, at, radius);
        }
        Ok(q)
    }
}
