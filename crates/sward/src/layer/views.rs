//! More cameras than one: each extra view has its own frame uniform, GPU
//! culling and pipelines for its own targets, and draws the layer's one
//! field and simulation (a split screen, a minimap, an editor's second
//! viewport). The main view is the one [`GrassLayer::prepare`] takes.

use super::{draw::GrassDraw, FrameInput, GrassLayer, Targets};
use crate::{Error, Result};

/// Handle of an extra view of a [`GrassLayer`] ([`GrassLayer::add_view`]):
/// its slot and the slot's generation, so the id of a removed view is an
/// error even after another view takes its slot.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ViewId {
    index: u32,
    generation: u32,
}

pub(super) struct ExtraView {
    draw: GrassDraw,
    targets: Targets,
    /// The host's depth texture for this view and its depth-only view.
    depth: Option<(wgpu::Texture, wgpu::TextureView)>,
    /// Prepared since the last `end_frame`.
    prepared: bool,
}

/// The extra views by id; a removed one leaves `None` for the next to
/// reuse, and its slot's generation goes up.
#[derive(Default)]
pub(super) struct ExtraViews {
    slots: Vec<Option<ExtraView>>,
    generations: Vec<u32>,
}

impl ExtraViews {
    pub fn is_empty(&self) -> bool {
        self.slots.iter().all(Option::is_none)
    }

    pub fn end_frame(&mut self) {
        for v in self.slots.iter_mut().flatten() {
            v.prepared = false;
        }
    }

    /// Whether `id` names the view now in its slot.
    fn current(&self, id: ViewId) -> bool {
        self.generations.get(id.index as usize) == Some(&id.generation)
    }

    fn get(&self, id: ViewId) -> Result<&ExtraView> {
        let slot = self.slots.get(id.index as usize).and_then(Option::as_ref);
        slot.filter(|_| self.current(id)).ok_or_else(|| no_view(id))
    }

    fn get_mut(&mut self, id: ViewId) -> Result<&mut ExtraView> {
        let current = self.current(id);
        let slot = self.slots.get_mut(id.index as usize).and_then(Option::as_mut);
        slot.filter(|_| current).ok_or_else(|| no_view(id))
    }

    /// Replaces every view's drawing part with `make(its targets)`; on an
    /// error none is replaced.
    pub fn rebuild(&mut self, make: impl Fn(&Targets) -> Result<GrassDraw>) -> Result<()> {
        let mut made = Vec::new();
        for v in self.slots.iter().flatten() {
            made.push(make(&v.targets)?);
        }
        for (v, draw) in self.slots.iter_mut().flatten().zip(made) {
            v.draw = draw;
            v.depth = None;
        }
        Ok(())
    }

    pub fn each_mut(&mut self) -> impl Iterator<Item = &mut GrassDraw> {
        self.slots.iter_mut().flatten().map(|v| &mut v.draw)
    }
}

fn no_view(id: ViewId) -> Error {
    Error::invalid(
        "view",
        format!(
            "no view {} of generation {} (removed, or not from GrassLayer::add_view)",
            id.index, id.generation
        ),
    )
}

/// The depth-only view of the texture of `view` (a host's depth), cached
/// in `cache` per texture, after checking it against `targets`.
pub(super) fn depth_only(
    cache: &mut Option<(wgpu::Texture, wgpu::TextureView)>,
    targets: &Targets,
    view: &wgpu::TextureView,
) -> Result<wgpu::TextureView> {
    if let Some((host, own)) = cache {
        if host == view.texture() {
            return Ok(own.clone());
        }
    }
    targets.check_depth_view(view)?;
    let own = view.texture().create_view(&wgpu::TextureViewDescriptor {
        label: Some("sward depth-only view of the host's depth"),
        aspect: wgpu::TextureAspect::DepthOnly,
        dimension: Some(wgpu::TextureViewDimension::D2),
        base_mip_level: 0,
        mip_level_count: Some(1),
        base_array_layer: 0,
        array_layer_count: Some(1),
        ..Default::default()
    });
    *cache = Some((view.texture().clone(), own.clone()));
    Ok(own)
}

impl GrassLayer {
    /// Adds a view drawing into `targets` (any the layer accepts): its own
    /// culling and pipelines, the layer's field and simulation. While
    /// there are extra views, collisions are simulated everywhere (no
    /// simulation culling to one camera's frustum).
    pub fn add_view(&mut self, targets: Targets) -> Result<ViewId> {
        targets.validate(&self.ctx)?;
        let mut draw = GrassDraw::new(
            &self.ctx,
            &self.field,
            &self.textures,
            self.sim.as_ref(),
            &targets,
            &self.config,
        )?;
        self.attach(&mut draw);
        let view = Some(ExtraView {
            draw,
            targets,
            depth: None,
            prepared: false,
        });
        let views = &mut self.views;
        let index = match views.slots.iter().position(Option::is_none) {
            Some(i) => {
                views.slots[i] = view;
                i
            }
            None => {
                views.slots.push(view);
                views.generations.push(0);
                views.slots.len() - 1
            }
        };
        Ok(ViewId {
            index: index as u32,
            generation: views.generations[index],
        })
    }

    /// Removes an extra view; its id is an error from then on.
    pub fn remove_view(&mut self, id: ViewId) -> Result<()> {
        self.views.get(id)?;
        let i = id.index as usize;
        self.views.slots[i] = None;
        self.views.generations[i] += 1;
        Ok(())
    }

    /// The targets of an extra view.
    pub fn view_targets(&self, id: ViewId) -> Result<&Targets> {
        Ok(&self.views.get(id)?.targets)
    }

    /// Prepares an extra view for this frame, after [`GrassLayer::prepare`]:
    /// its camera from `input` (`view`, `proj`, `eye`, `debug`); the wind's
    /// time and the simulation step are the main view's.
    pub fn prepare_view(&mut self, id: ViewId, input: &FrameInput) -> Result<()> {
        let Some(main) = self.pending.as_ref().map(|_| *self.draw.last_input()) else {
            return Err(Error::invalid(
                "view",
                "prepare_view needs the frame prepared first (GrassLayer::prepare)".to_string(),
            ));
        };
        let input = FrameInput {
            time: main.time,
            dt: main.dt,
            pause_simulation: main.pause_simulation,
            ..*input
        };
        input.validate()?;
        let view = self.views.get_mut(id)?;
        view.draw.prepare(
            &self.ctx.queue,
            &self.field,
            self.sim.as_ref(),
            &input,
            (&self.lighting, &self.look),
            &self.wind,
            &self.config,
        );
        view.prepared = true;
        Ok(())
    }

    /// [`GrassLayer::record_culling`] for an extra view, with its depth.
    pub fn record_view_culling(
        &mut self,
        id: ViewId,
        encoder: &mut wgpu::CommandEncoder,
        depth: Option<&wgpu::TextureView>,
    ) -> Result<()> {
        let view = self.views.get_mut(id)?;
        if !view.prepared {
            return Ok(());
        }
        let depth_only = match depth {
            Some(d) => Some(depth_only(&mut view.depth, &view.targets, d)?),
            None => None,
        };
        let with_sim = self.sim.is_some();
        view.draw.record_culling(
            &self.ctx,
            encoder,
            &mut self.timer,
            depth_only.as_ref(),
            &self.config.culling,
            with_sim,
        );
        Ok(())
    }

    /// [`GrassLayer::draw`] for an extra view, inside a pass on its targets
    /// (nothing when the view was not prepared this frame).
    pub fn draw_view(&self, id: ViewId, pass: &mut wgpu::RenderPass<'_>) -> Result<()> {
        let view = self.views.get(id)?;
        if view.prepared {
            view.draw.draw_quads(pass);
            view.draw.draw_refined(pass, self.sim.as_ref());
        }
        Ok(())
    }
}
