//! Runtime edits of a field (issue 18): an edit changes the edit maps
//! ([`crate::scene::edits`]), and only the tiles whose candidate cells read
//! a changed texel are generated again, on the GPU, in their own slots.
//! Every other tile keeps its clumps and their state, trampled ones too.
//!
//! Edits need tile slots: a streamed field has them, and a whole field
//! made with [`super::FieldConfig::editable`] holds every tile in a slot of
//! its own (a streamed field whose tiles are all resident for good).

use super::stream::StreamConfig;
use super::{Field, FieldConfig, Streamed};
use crate::scene::edits::{Edit, EditMaps, TexelRect};
use crate::{Error, GpuContext, Result, Scene};
use glam::UVec2;

impl Field {
    /// A whole heightfield field in one slot per tile, every tile generated
    /// now (and resident for good), so edits can change any tile's count.
    pub(super) fn editable(ctx: &GpuContext, scene: &Scene, config: &FieldConfig, texture_count: u32) -> Result<Self> {
        let tiles = super::tiles::TileGrid::new(&scene.terrain, config.tile_size);
        let n = tiles.len() as u64;
        if n > StreamConfig::MAX_SLOTS as u64 {
            return Err(Error::invalid(
                "editable",
                format!(
                    "an editable field keeps each tile in a slot: {n} tiles of {} m, at most {}; raise the tile size to at least {:.1} m or stream the terrain",
                    config.tile_size,
                    StreamConfig::MAX_SLOTS,
                    config.tile_size * (n as f32 / StreamConfig::MAX_SLOTS as f32).sqrt()
                ),
            ));
        }
        let sc = StreamConfig {
            // Every tile lies within the terrain's diagonal of its centre.
            radius: scene.terrain.size.length() + 2.0 * config.tile_size,
            prefetch: 0.0,
            prefetch_per_frame: 0,
            slots: n as u32,
        };
        let mut field = Self::streamed(ctx, scene, config, texture_count, sc)?;
        let centre = scene.terrain.origin + 0.5 * scene.terrain.size;
        field.stream_to(ctx, glam::Vec3::new(centre.x, 0.0, centre.y), |_| super::SlotUse::Idle)?;
        let mut encoder = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("sward editable field generate"),
        });
        field.record_stream(&mut encoder, &mut crate::gpu::GpuTimer::inert());
        ctx.queue.submit([encoder.finish()]);
        if let Some(s) = &mut field.stream {
            s.whole = true;
        }
        log::info!(
            "field: editable, {} clumps in {n} tile slots of {} clumps",
            field.resident_clumps(),
            field.stream().map_or(0, |s| s.capacity())
        );
        Ok(field)
    }

    /// Whether edits can be applied ([`Field::apply_edit`]).
    pub fn is_editable(&self) -> bool {
        self.stream.is_some()
    }

    /// The layout maps' edits (`None` for a field that is not editable).
    pub fn edit_maps(&self) -> Option<&EditMaps> {
        self.stream.as_ref().map(|s| &s.maps.edits)
    }

    /// The layout maps the field is generated from, edits included
    /// (`None` for a field that is not editable).
    pub fn layout_maps(&self) -> Option<&crate::LayoutMaps> {
        self.stream.as_ref().map(|s| &s.maps)
    }

    /// Applies `edit` and queues the generation of the resident tiles it
    /// changes for the next [`Field::record_stream`]. Returns their slots
    /// (their octree leaves are new). A bad edit, or a field that is not
    /// editable, is an error and changes nothing.
    pub fn apply_edit(&mut self, queue: &wgpu::Queue, edit: &Edit) -> Result<Vec<u32>> {
        let terrain = self.editable_terrain()?;
        let edit = self.grown_volumes(edit);
        let s = self.stream.as_mut().expect("checked editable");
        match s.maps.edits.apply(&edit, &terrain)? {
            Some(rect) => Ok(self.relayout(queue, rect)),
            None => Ok(Vec::new()),
        }
    }

    /// Undoes the last edit as [`Field::apply_edit`] applied it; `None`
    /// when there is nothing to undo.
    pub fn undo_edit(&mut self, queue: &wgpu::Queue) -> Result<Option<Vec<u32>>> {
        self.editable_terrain()?;
        let s = self.stream.as_mut().expect("checked editable");
        Ok(s.maps.edits.undo().map(|rect| self.relayout(queue, rect)))
    }

    /// `edit` with its keep-out volume grown by the reach of a clump's root
    /// from its texel ([`crate::scene::keep_out::root_reach`]), so no root
    /// lies inside a box or capsule it erases.
    fn grown_volumes(&self, edit: &Edit) -> Edit {
        use crate::scene::edits::EditShape;
        let grow = |shape: &EditShape| match shape {
            EditShape::Volume(v) => {
                let p = &self.params;
                let size = glam::Vec2::from(p.world_size);
                let texel = size / UVec2::from(p.layout_res).as_vec2();
                let cell = size / UVec2::from(p.cells).as_vec2();
                EditShape::Volume(v.grown(crate::scene::keep_out::root_reach(texel, cell)))
            }
            other => other.clone(),
        };
        match edit {
            Edit::Erase(shape) => Edit::Erase(grow(shape)),
            Edit::Mow { shape, height } => Edit::Mow {
                shape: grow(shape),
                height: *height,
            },
            paint => paint.clone(),
        }
    }

    fn editable_terrain(&self) -> Result<crate::Terrain> {
        match &self.stream {
            Some(s) => Ok(s.residency.terrain().clone()),
            None => Err(Error::invalid(
                "edit",
                if self.mesh.is_some() {
                    "a field on a ground mesh cannot be edited at run time (edit maps saved with the scene are read when it is generated)"
                } else {
                    "the field is not editable: generate it with FieldConfig::editable (scene [grass] editable = true, CLI --editable) or streamed"
                },
            )),
        }
    }

    /// The edited texels of `rect` to both copies of the layout, and the
    /// tiles that read them to the generator; returns their slots.
    fn relayout(&mut self, queue: &wgpu::Queue, rect: TexelRect) -> Vec<u32> {
        let params = self.params;
        let s: &mut Streamed = self.stream.as_mut().expect("an editable field streams");
        let w = s.maps.resolution.0;
        let words: Vec<[u32; 2]> = (rect.min.y..rect.max.y)
            .flat_map(|j| (rect.min.x..rect.max.x).map(move |i| (j * w + i) as usize))
            .map(|k| s.maps.packed_texel(k))
            .collect();
        s.residency.set_layout(&rect, &words);
        s.generator.write_layout(queue, w, &rect, &words);
        let fills = s.residency.refill(tiles_reading(&params, &rect), &mut self.octree);
        s.generator.write(queue, params, s.residency.capacity(), &fills);
        fills.iter().map(|f| f.slot).collect()
    }
}

/// The tiles whose candidate cells read a texel of `rect` (cell `g` reads
/// texel `g * layout_res / cells`; tile `t` holds the cells from
/// `ceil(t C / T)`, so cell `g` lies in tile `floor(g T / C)`).
pub fn tiles_reading(p: &super::generate::GenParams, rect: &TexelRect) -> impl Iterator<Item = u32> {
    let (res, cells, tiles) = (
        UVec2::from(p.layout_res).as_u64vec2(),
        UVec2::from(p.cells).as_u64vec2(),
        UVec2::from(p.tiles).as_u64vec2(),
    );
    let (lo, hi) = (rect.min.as_u64vec2(), rect.max.as_u64vec2());
    // First cell reading texel lo, one past the last reading texel hi - 1.
    let g_lo = (lo * cells).div_ceil_vec(res);
    let g_hi = (hi * cells).div_ceil_vec(res).min(cells);
    let t_lo = g_lo * tiles / cells;
    let t_hi = (g_hi.max(g_lo + 1) - 1) * tiles / cells;
    let count_x = p.tiles[0];
    let empty = g_hi.x <= g_lo.x || g_hi.y <= g_lo.y;
    let (ys, xs) = if empty {
        (0..0, 0..0)
    } else {
        (t_lo.y as u32..t_hi.y as u32 + 1, t_lo.x as u32..t_hi.x as u32 + 1)
    };
    ys.flat_map(move |y| xs.clone().map(move |x| y * count_x + x))
}

trait DivCeil {
    fn div_ceil_vec(self, d: Self) -> Self;
}

impl DivCeil for glam::U64Vec2 {
    fn div_ceil_vec(self, d: Self) -> Self {
        glam::U64Vec2::new(self.x.div_ceil(d.x), self.y.div_ceil(d.y))
    }
}
