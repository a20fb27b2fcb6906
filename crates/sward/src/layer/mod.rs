//! The embeddable grass layer: the paper's whole system on the host's
//! device, recorded into the host's encoder and drawn in the host's pass.
//!
//! ```text
//! layer.prepare(&FrameInput { view, proj, eye, time, dt, .. })?; // CPU: coarse phase, uploads
//! layer.record_compute(&mut encoder);                            // distance volumes, collision, recover
//! // the host draws its opaque geometry, then
//! layer.record_culling(&mut encoder, Some(&depth_view))?;      // depth pyramid, culling
//! layer.draw(&mut pass);                                         // inside the host's pass
//! layer.end_frame(&mut encoder);                                 // counters to the readback ring
//! queue.submit([encoder.finish()]);
//! let stats = layer.latest_stats();                              // a frame or more late
//! ```
//!
//! Nothing here waits for the GPU: counters and timestamps come back
//! through a ring of readback buffers ([`crate::gpu::ring`]), and what must
//! be right every frame (the slot pool, overflow, the refined meshes' draw
//! count) stays on the GPU. Submit each frame's encoder before the next
//! [`GrassLayer::prepare`].

mod draw;
mod edit;
mod query;
mod targets;
mod views;

pub use draw::DebugView;
pub use query::GrassQuery;
pub use targets::{DepthConvention, Targets};
pub use views::ViewId;

use crate::base::collider::{ColliderMesh, RigidTransform};
use crate::gpu::ring::ReadbackRing;
use crate::gpu::{GpuTimer, PassTime};
use crate::lighting::LightingVolumes;
use crate::render::shadow::ShadowMap;
use crate::render::{GrassImages, GrassTextures};
use crate::scene::{Lighting, Look};
use crate::sim::coarse::SimView;
use crate::sim::gpu_types::PoolCounters;
use crate::sim::ColliderId;
use crate::visibility::gpu_types::CullCounters;
use crate::visibility::{CullConfig, CullStats, VisibilityPass};
use crate::{Error, Field, FieldConfig, GpuContext, Result, Scene, SimConfig, SimStats, Simulation, Wind};
use glam::{Mat4, Vec3};
use std::sync::atomic::{AtomicBool, Ordering};

/// How the layer simulates and draws.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LayerConfig {
    /// Clump generation (§4), for [`GrassLayer::new`].
    pub field: FieldConfig,
    /// The collision system (§5); `None` draws wind-animated grass only.
    pub sim: Option<SimConfig>,
    /// Alpha-to-coverage for the grass (§6.2); off, or with one sample per
    /// pixel, the fragment stage alpha-tests at one half.
    pub alpha_to_coverage: bool,
    /// Sharpened coverage: with alpha-to-coverage, the texels' alpha is
    /// turned into a ramp one pixel wide about the cut-off, so only a
    /// blade's edge covers part of a pixel's samples. Off gives the plain
    /// alpha-to-coverage of the paper's §6.2, whose dithered partial
    /// coverage over most of a blade costs a 4x MSAA target about twice the
    /// grass time (docs/PERFORMANCE.md).
    pub sharpened_coverage: bool,
    /// Samples per cell side of the smooth patch through a deformed clump's
    /// refined grid; 1 draws the grid faceted, as the paper.
    pub refined_tessellation: u32,
    /// Levels of detail of the refined meshes (with GPU culling): each is
    /// drawn with the fewest segments that keep one along its height within
    /// this many pixels, down to a single quad far off; 0 draws every one
    /// at the full `refined_tessellation`. Needs [`FrameInput::viewport_size`]
    /// or a depth for [`GrassLayer::record_culling`] to know the frame's size.
    pub refined_segment_pixels: f32,
    /// GPU-driven culling and distance LOD, or the paper's tiles.
    pub culling: CullConfig,
    /// Collisions are simulated only near the camera and its loosened
    /// frustum (with GPU culling); recovery runs everywhere.
    pub simulation_culling: bool,
    /// Crossed quads near the eye, so the meadow is not flat from above.
    pub crossed: CrossedQuads,
    /// Sun shadow map of the colliders and static meshes, and contact
    /// darkening under the colliders (`None`: off). Kept by
    /// [`GrassLayer::reconfigure`] as created.
    pub shadows: Option<crate::render::shadow::ShadowConfig>,
    /// Trimmed billboards: near clumps drawn as their image's outline
    /// polygon instead of the full quad ([`crate::render::outline`]), so
    /// transparent texels are not shaded. Needs [`FrameInput::viewport_size`].
    /// Off by default: on an H100 at 1920x1080 4x MSAA the grass pass is
    /// not bound by fragment shading, and the outline's six triangles per
    /// quad cost more than the texels they skip (docs/PERFORMANCE.md).
    pub trimmed_billboards: bool,
}

/// Two or three quads per clump at angles about its root within a
/// distance of the eye (one quad beyond, as the paper), so the grass does
/// not look flat from above. Deformed clumps keep their one refined mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CrossedQuads {
    /// Quads per clump near the eye, 1 to 3 (1: off).
    pub quads: u32,
    /// Metres from the eye within which the extra quads are drawn; they
    /// narrow to nothing over the last fifth of it.
    pub distance: f32,
}

impl Default for CrossedQuads {
    fn default() -> Self {
        Self {
            quads: 2,
            distance: 15.0,
        }
    }
}

impl CrossedQuads {
    /// One quad per clump: the paper's billboards.
    pub const OFF: Self = Self {
        quads: 1,
        distance: 0.0,
    };
}

impl Default for LayerConfig {
    fn default() -> Self {
        Self {
            field: FieldConfig::default(),
            sim: Some(SimConfig::default()),
            alpha_to_coverage: true,
            sharpened_coverage: true,
            refined_tessellation: 3,
            refined_segment_pixels: crate::render::refined_lod::DEFAULT_SEGMENT_PIXELS,
            culling: CullConfig::default(),
            simulation_culling: true,
            crossed: CrossedQuads::default(),
            trimmed_billboards: false,
            shadows: Some(Default::default()),
        }
    }
}

impl LayerConfig {
    /// Whether alpha-to-coverage is in effect for `samples` per pixel.
    pub fn uses_alpha_to_coverage(&self, samples: u32) -> bool {
        self.alpha_to_coverage && samples > 1
    }

    /// Checks the drawing parameters (the field's and the simulation's are
    /// checked where they are used).
    pub fn validate(&self) -> Result<()> {
        if !(1..=8).contains(&self.refined_tessellation) {
            return Err(Error::invalid(
                "refined tessellation",
                format!("{} (1..=8)", self.refined_tessellation),
            ));
        }
        let px = self.refined_segment_pixels;
        if !(px.is_finite() && (0.0..=10_000.0).contains(&px)) {
            return Err(Error::invalid(
                "refined segment pixels",
                format!("{px} (0 for always the full patch, up to 10000)"),
            ));
        }
        self.culling.validate()?;
        let c = self.crossed;
        if !((1..=3).contains(&c.quads) && c.distance.is_finite() && c.distance >= 0.0) {
            return Err(Error::invalid(
                "crossed quads",
                format!(
                    "{} quads within {} m (1..=3 quads, a distance of 0 m or more)",
                    c.quads, c.distance
                ),
            ));
        }
        if let Some(s) = &self.sim {
            s.validate()?;
        }
        Ok(())
    }
}

impl LayerConfig {
    /// The layer settings a scene file gives: its `[grass]` generation and
    /// its `[simulation]` collision settings, the rest the defaults.
    pub fn from_scene_file(loaded: &crate::scene::file::LoadedScene) -> Self {
        Self {
            field: loaded.field,
            sim: Some(loaded.sim),
            ..Self::default()
        }
    }
}

/// A scene file, or the embedded default scene for `None`, as what
/// [`GrassLayer::new`] takes: the scene and the layer settings its file
/// gives ([`LayerConfig::from_scene_file`]; edit maps beside the file are
/// read too). The one call from a file to a layer.
pub fn open_scene(path: Option<&std::path::Path>) -> Result<(Scene, LayerConfig)> {
    let loaded = match path {
        Some(p) => crate::scene::file::load(p)?,
        None => crate::scene::file::default_scene()?,
    };
    let config = LayerConfig::from_scene_file(&loaded);
    Ok((loaded.scene, config))
}

/// The host's camera and clock for one frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameInput {
    /// View matrix (view from world), as the host uses it.
    pub view: Mat4,
    /// Projection (clip from view) for the host's depth convention; an
    /// infinite far plane is fine.
    pub proj: Mat4,
    /// Eye position in world space (distance LOD, fog, simulation culling).
    pub eye: Vec3,
    /// Seconds: the wind's clock.
    pub time: f32,
    /// Seconds since the last frame, in [0, 10): the simulation's step. A
    /// step of 0 (a host's first frame, or a frame with no time passing)
    /// simulates nothing, as `pause_simulation` does.
    pub dt: f32,
    /// Debug views.
    pub debug: DebugView,
    /// Skip this frame's simulation step (a paused host): clumps keep
    /// their deformation, the grass is still drawn with the wind at `time`.
    pub pause_simulation: bool,
    /// Size in pixels of the target the grass is drawn into; zero (the
    /// default) draws full quads instead of trimmed billboards.
    pub viewport_size: glam::UVec2,
}

impl FrameInput {
    /// Rejects NaN or infinite matrices, eye, time and step, a singular
    /// view-projection and a step outside [0, 10) s.
    pub fn validate(&self) -> Result<()> {
        let bad = |name: &'static str, what: String| Err(Error::invalid(name, what));
        if !self.view.is_finite() {
            return bad("view matrix", format!("{:?} is not finite", self.view));
        }
        if !self.proj.is_finite() {
            return bad("projection matrix", format!("{:?} is not finite", self.proj));
        }
        let vp = self.proj * self.view;
        let det = vp.determinant();
        if !(det.is_finite() && det.abs() > 1e-30) {
            return bad("view-projection", format!("singular (determinant {det})"));
        }
        if !self.eye.is_finite() {
            return bad("eye", format!("{} is not finite", self.eye));
        }
        if self.dt == 0.0 {
            // No step: only the time is used.
            return crate::sim::check_step(self.time, 1.0);
        }
        crate::sim::check_step(self.time, self.dt)
    }
}

/// What one frame drew and simulated, read back a frame or more later.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrameStats {
    /// Clumps in the field (a streamed field's resident tiles).
    pub clumps: u32,
    /// Clumps drawn as quads.
    pub drawn_clumps: u32,
    /// Tiles that passed view (and occlusion) culling.
    pub visible_tiles: u32,
    /// Tiles in the field (a streamed field's resident tiles).
    pub total_tiles: u32,
    /// Tiles a streamed field generated this frame.
    pub tiles_generated: u32,
    /// Tiles generated again this frame for the edits made since the last
    /// frame ([`GrassLayer::edit`], [`GrassLayer::undo_edit`]).
    pub tiles_edited: u32,
    /// Tiles near the eye a streamed field's pool could not hold this
    /// frame (0 unless too many tiles are kept while they recover; a
    /// warning names the pool size to ask for).
    pub tiles_missing: u32,
    /// Draws issued for the quads.
    pub grass_draws: u32,
    /// GPU milliseconds per pass: the layer's and those the host timed
    /// with [`GrassLayer::render_pass_timestamps`] (empty without timestamp queries).
    pub passes: Vec<PassTime>,
    /// What the GPU culling did (`None` with the paper's CPU tile culling).
    pub cull: Option<CullStats>,
    /// What the simulation did (`None` without one).
    pub sim: Option<SimStats>,
}

/// One line of what was drawn and the GPU times, then a line each for the
/// culling and the collisions when there are any.
impl std::fmt::Display for FrameStats {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "clumps {}/{} drawn in {} draws, tiles {}/{} visible",
            self.drawn_clumps, self.clumps, self.grass_draws, self.visible_tiles, self.total_tiles
        )?;
        if self.tiles_generated > 0 {
            write!(f, ", {} tiles streamed in", self.tiles_generated)?;
        }
        if self.tiles_edited > 0 {
            write!(f, ", {} tiles edited", self.tiles_edited)?;
        }
        if self.tiles_missing > 0 {
            write!(f, ", {} tiles missing (the stream pool is full)", self.tiles_missing)?;
        }
        for (i, p) in self.passes.iter().enumerate() {
            write!(f, "{}{} {:.3} ms", if i == 0 { ", GPU " } else { ", " }, p.pass, p.ms)?;
        }
        if let Some(c) = &self.cull {
            write!(f, "\n  culling: {c}")?;
        }
        if let Some(s) = &self.sim {
            write!(f, "\n  collisions: {s}")?;
        }
        Ok(())
    }
}

impl FrameStats {
    /// GPU milliseconds of pass `name`, if timed.
    pub fn pass_ms(&self, name: &str) -> Option<f64> {
        self.passes.iter().find(|p| p.pass == name).map(|p| p.ms)
    }
}

/// What a frame knew when it was recorded; the GPU half arrives in the ring.
struct PendingFrame {
    index: u64,
    stats: FrameStats,
    passes: std::sync::Arc<[&'static str]>,
    /// How far the frame's calls got.
    phase: FramePhase,
    /// Whether `draw` (or `draw_quads`) ran (atomic: the layer is `Sync`).
    drawn: AtomicBool,
}

/// Hosts keep the layer where threads share it (Bevy's render world).
const _: () = {
    const fn shared<T: Send + Sync>() {}
    shared::<GrassLayer>();
};

/// A frame's calls so far, in their order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum FramePhase {
    Prepared,
    Computed,
    Culled,
}

/// An [`Error::FrameOrder`] for `call`.
fn out_of_order(call: &'static str, expected: &'static str) -> Error {
    Error::FrameOrder { call, expected }
}

/// Bytes of a readback slot: pool counters, cull counters, timestamps.
const POOL_AT: u64 = 0;
const CULL_AT: u64 = 16;
const TIMES_AT: u64 = 64;
/// Timestamp pairs per frame: the layer's passes and the host's.
const TIMED_PASSES: u32 = 16;
/// Arrived statistics kept for [`GrassLayer::drain_stats`].
const ARRIVED_KEPT: usize = 64;
/// Frames whose readback may be in flight at once.
const RING_SLOTS: usize = 4;

/// The grass layer on a host's device: field, simulation, culling and the
/// grass pipelines for the host's targets.
pub struct GrassLayer {
    ctx: GpuContext,
    targets: Targets,
    config: LayerConfig,
    field: Field,
    textures: GrassTextures,
    lighting: Lighting,
    look: Look,
    shadow: Option<ShadowMap>,
    wind: Wind,
    sim: Option<Simulation>,
    draw: draw::GrassDraw,
    volumes: Option<LightingVolumes>,
    timer: GpuTimer,
    ring: ReadbackRing<PendingFrame>,
    pending: Option<PendingFrame>,
    latest: Option<(u64, FrameStats)>,
    /// The last frame's pass names (shared by the frames in flight).
    pass_names: std::sync::Arc<[&'static str]>,
    /// Frames whose statistics arrived and were not drained yet (oldest first, bounded).
    arrived: std::collections::VecDeque<(u64, FrameStats)>,
    /// The host's depth texture and the depth-only view made of it.
    depth: Option<(wgpu::Texture, wgpu::TextureView)>,
    /// More cameras on the same field and simulation, each culled on its own.
    views: views::ExtraViews,
    frames: u64,
    /// The frame from which a stream pool shortfall is logged again.
    shortfall_logged: u64,
    /// What grass queries read besides the field.
    query: query::QueryMaps,
    /// Tiles the edits since the last frame regenerate.
    tiles_edited: u32,
    /// Edits and undos that changed tiles, since the layer was made.
    edit_revision: u64,
}

impl GrassLayer {
    /// A layer on the host's `device` and `queue` for `scene` (terrain,
    /// layout maps, wind, lighting), drawing into `targets`. `adapter`,
    /// when the host has it, allows adapter-specific MSAA sample counts.
    /// Generates the field (procedural clump textures) and, with
    /// `config.sim`, the collision system. Blocks while it builds; the
    /// frame path never does.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        adapter: Option<&wgpu::Adapter>,
        scene: &Scene,
        targets: Targets,
        config: LayerConfig,
    ) -> Result<Self> {
        let ctx = GpuContext::from_host(device, queue, adapter);
        config.validate()?;
        targets.validate(&ctx)?;
        let textures =
            GrassImages::procedural(256, crate::render::textures::DEFAULT_LAYERS, config.field.seed)?.upload(&ctx);
        let field = Field::generate(&ctx, scene, &config.field, textures.layers)?;
        Self::from_parts(&ctx, scene, field, textures, targets, config)
    }

    /// A layer over a field generated already (with its clump textures):
    /// for hosts that make their own textures or show generation progress.
    pub fn from_parts(
        ctx: &GpuContext,
        scene: &Scene,
        field: Field,
        textures: GrassTextures,
        targets: Targets,
        config: LayerConfig,
    ) -> Result<Self> {
        config.validate()?;
        targets.validate(ctx)?;
        if let Some(s) = &config.shadows {
            s.validate(ctx)?;
        }
        let mut sim = config.sim.map(|c| Simulation::new(ctx, &field, c)).transpose()?;
        if let (Some(sim), None) = (&mut sim, &scene.ground) {
            sim.set_ground(ctx, &scene.terrain)?;
        }
        let mut draw = draw::GrassDraw::new(ctx, &field, &textures, sim.as_ref(), &targets, &config)?;
        let colliders = config.sim.map_or(0, |s| s.max_colliders);
        let shadow = config.shadows.map(|c| ShadowMap::new(&ctx.device, c, scene, colliders));
        if let Some(s) = &shadow {
            draw.set_shadow_map(&ctx.device, s.view());
        }
        let ring = ReadbackRing::new(
            &ctx.device,
            "sward stats readback",
            TIMES_AT + TIMED_PASSES as u64 * 16,
            RING_SLOTS,
        );
        Ok(Self {
            timer: GpuTimer::new(ctx, TIMED_PASSES),
            ctx: ctx.clone(),
            targets,
            config,
            textures,
            lighting: scene.lighting,
            look: scene.look,
            wind: scene.wind,
            sim,
            draw,
            shadow,
            volumes: None,
            ring,
            pending: None,
            latest: None,
            pass_names: Default::default(),
            arrived: Default::default(),
            depth: None,
            views: Default::default(),
            frames: 0,
            shortfall_logged: 0,
            query: query::QueryMaps::new(scene, &field),
            tiles_edited: 0,
            edit_revision: 0,
            field,
        })
    }

    /// Rebuilds the drawing part for new targets or drawing options (MSAA,
    /// culling, alpha-to-coverage, tessellation); field and simulation
    /// state are kept. It cannot change `config.field`, `config.sim` or
    /// `config.shadows` (make a new layer for those): where they differ
    /// from the layer's, the layer's are kept and a warning names them.
    /// Extra views keep their targets and take the new options. On error
    /// the old drawing part stays.
    pub fn reconfigure(&mut self, targets: Targets, config: LayerConfig) -> Result<()> {
        let kept: Vec<&str> = [
            (config.field != self.config.field, "field"),
            (config.sim != self.config.sim, "sim"),
            (config.shadows != self.config.shadows, "shadows"),
        ]
        .into_iter()
        .filter_map(|(differs, name)| differs.then_some(name))
        .collect();
        if !kept.is_empty() {
            log::warn!(
                "GrassLayer::reconfigure cannot change LayerConfig::{{{}}}: the layer keeps its own (make a new layer to change them)",
                kept.join(", ")
            );
        }
        let config = LayerConfig {
            field: self.config.field,
            sim: self.config.sim,
            shadows: self.config.shadows,
            ..config
        };
        config.validate()?;
        targets.validate(&self.ctx)?;
        let mut draw = draw::GrassDraw::new(
            &self.ctx,
            &self.field,
            &self.textures,
            self.sim.as_ref(),
            &targets,
            &config,
        )?;
        attach(&self.ctx, self.volumes.as_ref(), self.shadow.as_ref(), &mut draw);
        self.views.rebuild(|t| {
            let mut d = draw::GrassDraw::new(&self.ctx, &self.field, &self.textures, self.sim.as_ref(), t, &config)?;
            attach(&self.ctx, self.volumes.as_ref(), self.shadow.as_ref(), &mut d);
            Ok(d)
        })?;
        self.draw = draw;
        self.targets = targets;
        self.config = config;
        self.depth = None;
        Ok(())
    }

    /// Binds the layer's volumes and shadow map to a new draw half.
    fn attach(&self, draw: &mut draw::GrassDraw) {
        attach(&self.ctx, self.volumes.as_ref(), self.shadow.as_ref(), draw);
    }

    /// The sun shadow map and this frame's fields (after
    /// [`GrassLayer::prepare`]), for a host's own lit passes to sample as
    /// `lighting.wgsl` does; `None` with shadows off.
    pub fn shadow_map(&self) -> Option<(&wgpu::TextureView, crate::render::shadow::ShadowFrame)> {
        let s = self.shadow.as_ref()?;
        Some((s.view(), *s.frame()?))
    }

    /// Fits the shadow map to this frame's view and sets the contact
    /// spheres (the colliders' bounding spheres).
    fn fit_shadow(&mut self, vp: Mat4, eye: Vec3) {
        let Some(shadow) = &mut self.shadow else { return };
        let spheres = self.sim.iter().flat_map(|sim| sim.collider_spheres());
        shadow.fit(&self.ctx.queue, vp, eye, self.lighting.sun_direction, spheres);
        let frame = shadow.frame().copied();
        self.draw.set_shadow_frame(frame);
        for d in self.views.each_mut() {
            d.set_shadow_frame(frame);
        }
    }

    /// Lights the grass from baked volumes (§6.1) instead of the constant ambient.
    pub fn set_volumes(&mut self, volumes: &LightingVolumes) {
        self.draw.set_volumes(&self.ctx.device, volumes);
        for view in self.views.each_mut() {
            view.set_volumes(&self.ctx.device, volumes);
        }
        self.volumes = Some(volumes.clone());
    }

    /// Replaces the sun, ambient, sky and fog the grass is lit with (the
    /// scene's at creation), from the next prepared frame.
    pub fn set_lighting(&mut self, lighting: Lighting) {
        self.lighting = lighting;
    }

    /// Replaces the ground colours and colour variety (the scene's at
    /// creation), from the next prepared frame.
    pub fn set_look(&mut self, look: Look) {
        self.look = look;
    }

    /// Replaces the wind (the scene's at creation), from the next prepared frame.
    pub fn set_wind(&mut self, wind: Wind) {
        self.wind = wind;
    }

    /// The wind the grass moves in.
    pub fn wind(&self) -> &Wind {
        &self.wind
    }

    /// Adds a collider (a closed triangle mesh in object space) at the
    /// identity transform. Needs `config.sim`.
    pub fn add_collider(&mut self, mesh: ColliderMesh) -> Result<ColliderId> {
        let ctx = &self.ctx;
        self.sim
            .as_mut()
            .ok_or_else(|| no_sim("a collider"))?
            .add_collider(ctx, mesh)
    }

    /// Removes a collider: from the next frame it touches no clump, and
    /// the clumps it deformed recover. Its id may be reused by
    /// [`GrassLayer::add_collider`].
    pub fn remove_collider(&mut self, id: ColliderId) -> Result<()> {
        self.sim
            .as_mut()
            .ok_or_else(|| no_sim("removing a collider"))?
            .remove_collider(id)
    }

    /// Sets a collider's transform (world from object: rotation,
    /// translation, uniform scale) for the next frame. A non-rigid or
    /// non-finite matrix is an error and the old transform stays.
    pub fn set_transform(&mut self, id: ColliderId, world_from_object: Mat4) -> Result<()> {
        let t = RigidTransform::from_matrix(world_from_object)?;
        self.set_rigid_transform(id, t)
    }

    /// [`GrassLayer::set_transform`] with the parts given.
    pub fn set_rigid_transform(&mut self, id: ColliderId, t: RigidTransform) -> Result<()> {
        self.sim
            .as_mut()
            .ok_or_else(|| no_sim("a collider transform"))?
            .set_transform(id, t)
    }

    /// The CPU half of a frame: checks `input` (for a bad one the call is
    /// an error and the frame's record and draw calls do nothing), collects
    /// the readbacks that have arrived, runs the coarse phase and writes
    /// the frame's parameters to the queue.
    pub fn prepare(&mut self, input: &FrameInput) -> Result<()> {
        // A frame prepared but never ended is abandoned.
        self.pending = None;
        input.validate()?;
        self.collect_readbacks();
        let tiles_generated = self.stream_tiles(input.eye)?;
        let tiles_missing = self.stream_shortfall();
        self.timer.begin_frame();
        let vp = input.proj * input.view;
        let mut sim_stats = None;
        let step = !input.pause_simulation && input.dt > 0.0;
        if let Some(sim) = self.sim.as_mut().filter(|_| step) {
            // With several views, what one does not see another may.
            let one_view = self.views.is_empty();
            if self.config.simulation_culling && self.config.culling.gpu && one_view {
                sim.set_view(Some(SimView::from_view_proj(vp, input.eye)));
            } else {
                sim.set_view(None);
            }
            sim.prepare_step(&self.ctx, &self.field, &self.wind, input.time, input.dt)?;
            sim_stats = Some(SimStats::default());
        }
        self.fit_shadow(vp, input.eye);
        self.draw.prepare(
            &self.ctx.queue,
            &self.field,
            self.sim.as_ref(),
            input,
            (&self.lighting, &self.look),
            &self.wind,
            &self.config,
        );
        self.pending = Some(PendingFrame {
            index: self.frames,
            stats: FrameStats {
                clumps: self.field.resident_clumps() as u32,
                total_tiles: self.field.resident_tiles() as u32,
                tiles_generated,
                tiles_edited: std::mem::take(&mut self.tiles_edited),
                tiles_missing,
                sim: sim_stats,
                ..Default::default()
            },
            passes: self.pass_names.clone(),
            phase: FramePhase::Prepared,
            drawn: AtomicBool::new(false),
        });
        self.frames += 1;
        Ok(())
    }

    /// A streamed field's tiles follow the eye: the simulation and the
    /// culling take the refilled slots. Returns the tiles to generate.
    fn stream_tiles(&mut self, eye: Vec3) -> Result<u32> {
        let sim = self.sim.as_ref();
        let changed = self.field.stream_to(&self.ctx, eye, |slot| {
            sim.map_or(crate::field::SlotUse::Idle, |s| s.slot_use(slot))
        })?;
        if let Some(s) = sim {
            self.field
                .forget_recovered_trails(s.clock(), s.config().recover_duration);
        }
        if changed.is_empty() {
            return Ok(0);
        }
        if let Some(sim) = &mut self.sim {
            sim.refresh_tiles(&self.field, &changed);
        }
        self.draw.refresh_tiles(&self.ctx.queue, &self.field, &changed);
        for d in self.views.each_mut() {
            d.refresh_tiles(&self.ctx.queue, &self.field, &changed);
        }
        let stream = self.field.stream().expect("only a streamed field changes");
        Ok(changed.iter().filter(|&&s| stream.slot_tile(s).is_some()).count() as u32)
    }

    /// Tiles near the eye a streamed field's pool could not hold this
    /// frame, logged (once a second at most) with the pool size to ask for.
    fn stream_shortfall(&mut self) -> u32 {
        let Some(s) = self.field.stream() else { return 0 };
        let short = s.shortfall();
        if let Some(e) = short.error(s.slots(), s.config().radius) {
            if self.frames >= self.shortfall_logged {
                log::warn!("{e}");
                self.shortfall_logged = self.frames + 60;
            }
        }
        short.missing
    }

    /// Records the layer's compute work into the host's encoder: a
    /// streamed field's new tiles, then the simulation's distance volumes
    /// and cube maps of new colliders, the collision and the recover pass. Call it every frame,
    /// once, after [`GrassLayer::prepare`] and before [`GrassLayer::record_culling`];
    /// otherwise it records nothing and is an [`Error::FrameOrder`].
    pub fn record_compute(&mut self, encoder: &mut wgpu::CommandEncoder) -> Result<()> {
        match self.pending.as_mut() {
            Some(p) if p.phase == FramePhase::Prepared => p.phase = FramePhase::Computed,
            Some(_) => return Err(out_of_order("record_compute", "once a frame, after prepare")),
            None => return Err(out_of_order("record_compute", "after a successful prepare")),
        }
        if let Some(sim) = &mut self.sim {
            // Edited tiles' refined meshes go back before the tiles are made again.
            sim.record_release(&self.ctx.queue, encoder, &self.field);
        }
        self.field.record_stream(encoder, &mut self.timer);
        if let Some(sim) = &mut self.sim {
            let stats = sim.record_step(&self.ctx, &self.field, encoder, &mut self.timer);
            // Paused frames (no step prepared) report no simulation.
            if let Some(p) = self.pending.as_mut().filter(|p| p.stats.sim.is_some()) {
                p.stats.sim = Some(stats);
            }
        }
        if let Some(shadow) = &mut self.shadow {
            let casters = self.sim.iter().flat_map(|sim| {
                sim.collider_meshes()
                    .map(|(mesh, m, v, i)| (m, v, i, mesh.indices.len() as u32))
            });
            shadow.record(&self.ctx.queue, encoder, casters);
        }
        Ok(())
    }

    /// Records the culling into the host's encoder: the depth pyramid of
    /// `depth` (the host's depth after its opaque geometry; `None` turns
    /// occlusion culling off) and the cull kernels that fill the indirect
    /// draws. Call it outside any pass, before the pass that draws the
    /// grass, once a frame after [`GrassLayer::record_compute`] (else an
    /// [`Error::FrameOrder`]). `depth` must be a view of a 2D depth texture with the
    /// layer's depth format and sample count and `TEXTURE_BINDING` usage.
    pub fn record_culling(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        depth: Option<&wgpu::TextureView>,
    ) -> Result<()> {
        match self.pending.as_ref().map(|p| p.phase) {
            Some(FramePhase::Computed) => {}
            Some(FramePhase::Prepared) => return Err(out_of_order("record_culling", "after record_compute")),
            Some(FramePhase::Culled) => return Err(out_of_order("record_culling", "once a frame")),
            None => return Err(out_of_order("record_culling", "after a successful prepare")),
        }
        let depth_only = match depth {
            Some(view) => Some(self.depth_only(view)?),
            None => None,
        };
        let culling = self.config.culling;
        let with_sim = self.sim.is_some();
        self.draw.record_culling(
            &self.ctx,
            encoder,
            &mut self.timer,
            depth_only.as_ref(),
            &culling,
            with_sim,
        );
        if let Some(p) = self.pending.as_mut() {
            p.phase = FramePhase::Culled;
        }
        Ok(())
    }

    /// The depth-only view of the texture of the host's `view`, made once
    /// per texture: a host that makes a new view each frame does not make
    /// the layer rebuild its depth pyramid each frame.
    fn depth_only(&mut self, view: &wgpu::TextureView) -> Result<wgpu::TextureView> {
        views::depth_only(&mut self.depth, &self.targets, view)
    }

    /// Draws the grass (undeformed quads, then refined meshes) inside the
    /// host's render pass, depth-tested against what it drew there. The
    /// pass must use the layer's [`Targets`]. After [`GrassLayer::record_culling`]
    /// (else nothing is drawn and it is an [`Error::FrameOrder`]: the
    /// indirect draws would hold another frame's culling).
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>) -> Result<()> {
        self.draw_quads(pass)?;
        self.draw_refined(pass)
    }

    /// The frame, when its culling is recorded (`call` names the draw).
    fn culled_frame(&self, call: &'static str) -> Result<&PendingFrame> {
        match self.pending.as_ref() {
            Some(p) if p.phase == FramePhase::Culled => Ok(p),
            Some(_) => Err(out_of_order(call, "after record_culling")),
            None => Err(out_of_order(call, "after prepare, before end_frame")),
        }
    }

    /// Draws the undeformed clumps only (a host that times the two apart);
    /// in the order [`GrassLayer::draw`] is.
    pub fn draw_quads(&self, pass: &mut wgpu::RenderPass<'_>) -> Result<()> {
        self.culled_frame("draw_quads")?.drawn.store(true, Ordering::Relaxed);
        self.draw.draw_quads(pass);
        Ok(())
    }

    /// Draws the deformed clumps' refined meshes only; in the order
    /// [`GrassLayer::draw`] is.
    pub fn draw_refined(&self, pass: &mut wgpu::RenderPass<'_>) -> Result<()> {
        self.culled_frame("draw_refined")?;
        self.draw.draw_refined(pass, self.sim.as_ref());
        Ok(())
    }

    /// Timestamp writes for one of the host's render passes, reported as
    /// `name` in [`FrameStats::passes`] with the layer's own (`None`
    /// without timestamp queries or when the frame's 16 pairs are used).
    pub fn render_pass_timestamps(&mut self, name: &'static str) -> Option<wgpu::RenderPassTimestampWrites<'_>> {
        self.timer.render_pass(name)
    }

    /// Ends the frame in the host's encoder: resolves the timestamps and
    /// copies the counters into a readback slot (when all are still in
    /// flight, the oldest frame's statistics are given up for this one's).
    /// Call after the last pass that drew grass, then submit. A frame whose
    /// grass no pass drew reports no clumps drawn. Without a prepared frame
    /// it records nothing and is an [`Error::FrameOrder`].
    pub fn end_frame(&mut self, encoder: &mut wgpu::CommandEncoder) -> Result<()> {
        self.views.end_frame();
        let Some(mut pending) = self.pending.take() else {
            return Err(out_of_order("end_frame", "after prepare"));
        };
        // Frees the slots whose readback has arrived, so none is given up needlessly.
        self.harvest();
        self.timer.resolve(encoder);
        // The passes' names, shared with the frames before while unchanged.
        if *self.pass_names != *self.timer.passes() {
            self.pass_names = self.timer.passes().into();
        }
        pending.passes = self.pass_names.clone();
        let sources = [
            self.sim.as_ref().map(|sim| (&sim.pool.counters, 0, POOL_AT, 16)),
            (self.draw.cull_counters()).map(|c| (c, 0, CULL_AT, std::mem::size_of::<CullCounters>() as u64)),
            self.timer.resolved().map(|(buf, bytes)| (buf, 0, TIMES_AT, bytes)),
        ];
        let (drawn, visible, draws) = self.draw.cpu_culling();
        if self.draw.visibility().is_none() {
            pending.stats.drawn_clumps = drawn;
            pending.stats.visible_tiles = visible;
            pending.stats.grass_draws = draws;
        } else {
            pending.stats.grass_draws = 1;
        }
        self.ring.record(encoder, sources.into_iter().flatten(), pending);
        Ok(())
    }

    /// Tells the layer that the encoder [`GrassLayer::end_frame`] ended the
    /// frame in has been submitted: its statistics start reading back now,
    /// not at the next [`GrassLayer::prepare`], so [`GrassLayer::latest_stats`]
    /// can return the last ended frame once the GPU has run it (after the
    /// host waits on the device, say). Optional; never waits. Calling it
    /// before the submit is an error of wgpu's (a buffer mapped while in use).
    pub fn submitted(&mut self) {
        self.ring.map_submitted();
    }

    /// The statistics of the newest frame whose readback has arrived, with
    /// its index (0 = the first prepared frame): a frame or more late
    /// ([`GrassLayer::submitted`] makes it the last ended frame as soon as
    /// the GPU has run it). Never waits.
    pub fn latest_stats(&mut self) -> Option<(u64, FrameStats)> {
        let _ = self.ctx.device.poll(wgpu::PollType::Poll);
        self.harvest();
        self.latest.clone()
    }

    /// Every frame's statistics that arrived since the last call, oldest
    /// first (at most the last 64): for hosts that log each frame. Never waits.
    pub fn drain_stats(&mut self) -> Vec<(u64, FrameStats)> {
        let _ = self.ctx.device.poll(wgpu::PollType::Poll);
        self.harvest();
        self.arrived.drain(..).collect()
    }

    /// Waits for the GPU and returns the statistics of the last frame that
    /// was ended (tests and tools, after submitting; a frame loop uses
    /// [`GrassLayer::latest_stats`]).
    pub fn wait_for_stats(&mut self) -> Result<(u64, FrameStats)> {
        self.ring.map_submitted();
        self.ctx.wait_idle()?;
        self.harvest();
        self.latest.clone().ok_or_else(|| Error::Gpu {
            during: "reading the frame statistics".into(),
            message: "no frame was ended with GrassLayer::end_frame, or its readback was dropped".into(),
        })
    }

    /// Frames whose statistics were given up (the GPU was more than
    /// four frames behind) or failed to read.
    pub fn dropped_stats(&self) -> u64 {
        self.ring.dropped()
    }

    /// Maps the slots of frames submitted since, and takes finished ones.
    fn collect_readbacks(&mut self) {
        if let Some(sim) = &mut self.sim {
            sim.collect_deformed(&self.ctx.device);
        }
        self.ring.map_submitted();
        let _ = self.ctx.device.poll(wgpu::PollType::Poll);
        self.harvest();
    }

    fn harvest(&mut self) {
        let (draw, timer) = (&self.draw, &self.timer);
        let (latest, arrived) = (&mut self.latest, &mut self.arrived);
        self.ring.harvest_each(|pending, bytes| {
            if latest.as_ref().is_some_and(|(i, _)| *i > pending.index) {
                return;
            }
            // The pass lists of the replaced latest frame and of the oldest
            // kept one are refilled: the frame path allocates nothing.
            let passes_of = |s: Option<(u64, FrameStats)>| s.map(|(_, s)| s.passes).unwrap_or_default();
            let times = passes_of(latest.take());
            let drawn = pending.drawn.load(Ordering::Relaxed);
            let mut stats = decode(draw, timer, pending.stats, &pending.passes, bytes, times);
            if !drawn {
                // Culled, but no pass drew the grass.
                (stats.drawn_clumps, stats.grass_draws) = (0, 0);
            }
            let mut kept = match arrived.len() >= ARRIVED_KEPT {
                true => passes_of(arrived.pop_front()),
                false => Vec::new(),
            };
            kept.clear();
            kept.extend_from_slice(&stats.passes);
            let passes = std::mem::take(&mut stats.passes);
            arrived.push_back((
                pending.index,
                FrameStats {
                    passes: kept,
                    ..stats.clone()
                },
            ));
            stats.passes = passes;
            *latest = Some((pending.index, stats));
        });
    }

    /// The device, queue and adapter the layer runs on.
    pub fn context(&self) -> &GpuContext {
        &self.ctx
    }

    /// The targets the grass pipelines were made for.
    pub fn targets(&self) -> &Targets {
        &self.targets
    }

    /// The configuration.
    pub fn config(&self) -> &LayerConfig {
        &self.config
    }

    /// The field of clumps.
    pub fn field(&self) -> &Field {
        &self.field
    }

    /// The collision system, when there is one.
    pub fn simulation(&self) -> Option<&Simulation> {
        self.sim.as_ref()
    }

    /// The collision system, mutable (replacing collider vertices, tools).
    pub fn simulation_mut(&mut self) -> Option<&mut Simulation> {
        self.sim.as_mut()
    }

    /// The GPU culling passes (`None` with the paper's CPU tile culling).
    pub fn visibility(&self) -> Option<&VisibilityPass> {
        self.draw.visibility()
    }

    /// The frame uniform of the last prepared frame (the CPU ports take it).
    pub fn last_frame_uniform(&self) -> &crate::render::FrameUniform {
        self.draw.last_uniform()
    }

    /// Frames prepared so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// Bytes of GPU memory held (clumps, pool, cube maps, culling lists).
    pub fn gpu_bytes(&self) -> u64 {
        self.field.clump_bytes()
            + self.sim.as_ref().map_or(0, |s| s.gpu_bytes())
            + self.draw.visibility().map_or(0, |v| v.gpu_bytes())
    }
}

fn no_sim(what: &str) -> Error {
    Error::invalid(
        "collider",
        format!("{what} needs the collision system (LayerConfig::sim is None)"),
    )
}

/// Binds `volumes` and `shadow` to a new draw half.
fn attach(ctx: &GpuContext, volumes: Option<&LightingVolumes>, shadow: Option<&ShadowMap>, draw: &mut draw::GrassDraw) {
    if let Some(v) = volumes {
        draw.set_volumes(&ctx.device, v);
    }
    if let Some(s) = shadow {
        draw.set_shadow_map(&ctx.device, s.view());
    }
}

/// A frame's statistics with the GPU half from its readback bytes (the
/// pass times into `times`, cleared first).
fn decode(
    draw: &draw::GrassDraw,
    timer: &crate::gpu::GpuTimer,
    mut stats: FrameStats,
    passes: &[&'static str],
    bytes: &[u8],
    mut times: Vec<PassTime>,
) -> FrameStats {
    let at = |o: u64, n: usize| &bytes[o as usize..o as usize + n];
    if let Some(s) = &mut stats.sim {
        let c: PoolCounters = bytemuck::pod_read_unaligned(at(POOL_AT, 16));
        s.apply_counters(&c);
    }
    if draw.visibility().is_some() {
        let c: CullCounters = bytemuck::pod_read_unaligned(at(CULL_AT, std::mem::size_of::<CullCounters>()));
        stats.drawn_clumps = c.clumps_drawn;
        stats.visible_tiles = c.tiles_visible;
        stats.cull = Some(CullStats {
            tiles: stats.total_tiles,
            counters: c,
        });
    }
    timer.times_from_bytes(passes, &bytes[TIMES_AT as usize..], &mut times);
    stats.passes = times;
    stats
}
