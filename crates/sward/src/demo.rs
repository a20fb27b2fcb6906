//! The demo scene's host: sward's own renderer of sky, terrain, static
//! meshes and colliders into offscreen targets, with the grass drawn by a
//! [`GrassLayer`] like any other host would. `sward render`, `view` and
//! `bench` all run frames through [`Renderer::render_frame`].

use crate::base::camera::Camera;
use crate::layer::{DebugView, DepthConvention, FrameInput, GrassLayer, Targets};
use crate::render::targets::{FrameTargets, COLOR_FORMAT, DEPTH_FORMAT};
use crate::render::{colliders, debug, light_bindings, sky, terrain, FrameUniform, LightingView};
use crate::{GpuContext, Result, Scene};

/// Size and MSAA of the demo host's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RendererConfig {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// MSAA samples: 1, 2, 4 (default) or 8.
    pub msaa: u32,
}

impl Default for RendererConfig {
    fn default() -> Self {
        Self {
            width: 1280,
            height: 720,
            msaa: 4,
        }
    }
}

/// Per-frame switches.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameOptions {
    /// Draw the coarse phase's tile states (red colliding, green recovering).
    pub debug_tiles: bool,
    /// Draw the refined meshes of deformed clumps as the edges of their
    /// simulation grid (rows x columns), to see what the collision pass moved.
    pub wireframe: bool,
    /// Show the lighting alone instead of the shaded frame.
    pub lighting_view: LightingView,
    /// Draw without a simulation step (a paused viewer).
    pub pause_simulation: bool,
    /// Paint every visible terrain pixel pure magenta (255, 0, 255), to
    /// measure the gaps between the clumps ([`bare_ground_fraction`]).
    pub bare_ground: bool,
}

/// Fraction of the lower half of an RGBA8 frame (`width` x `height`) that
/// is pure magenta: the terrain seen between the clumps in the
/// [`FrameOptions::bare_ground`] view. With MSAA, pixels that the resolve
/// blended with grass are not counted, so the strict measure is a frame of
/// one sample per pixel (alpha-tested grass: each pixel is terrain or not).
pub fn bare_ground_fraction(rgba: &[u8], width: u32, height: u32) -> f64 {
    let row = width as usize * 4;
    let lower = &rgba[(height / 2) as usize * row..height as usize * row];
    let magenta = lower
        .chunks_exact(4)
        .filter(|p| p[0] >= 250 && p[1] <= 5 && p[2] >= 250)
        .count();
    magenta as f64 / (lower.len() / 4).max(1) as f64
}

/// Albedo of static meshes (rock grey) and colliders (clay).
const STATIC_COLOR: glam::Vec3 = glam::Vec3::new(0.42, 0.40, 0.37);
const COLLIDER_COLOR: glam::Vec3 = glam::Vec3::new(0.60, 0.36, 0.24);
/// Instances the mesh pass holds: the most colliders plus 512 statics.
const MESH_CAPACITY: u32 = crate::base::collider::MAX_COLLIDERS + 512;

/// Renders the demo scene offscreen, the grass through a [`GrassLayer`].
pub struct Renderer {
    config: RendererConfig,
    targets: FrameTargets,
    frame: wgpu::Buffer,
    sky: sky::SkyPass,
    terrain: terrain::TerrainPass,
    meshes: colliders::MeshPass,
    statics: Vec<(wgpu::Buffer, wgpu::Buffer, u32, glam::Mat4)>,
    lighting: light_bindings::LightBindings,
    overlay: debug::TileOverlay,
    /// The layer's shadow map bound in `lighting`.
    shadow_bound: Option<wgpu::TextureView>,
    /// Submissions of the frames the GPU may not have finished, oldest first.
    in_flight: std::collections::VecDeque<wgpu::SubmissionIndex>,
    cpu: FrameCpuTimes,
    /// The layer's edit revision the terrain's ground colour was made for.
    edit_revision: u64,
    /// Clustered draw levels of the collider meshes, by their vertex buffer.
    /// (A few distinct meshes: searched in order.)
    mesh_lods: Vec<(wgpu::Buffer, colliders::MeshLods)>,
    /// The mesh pass's lists, kept between frames (the frame path
    /// allocates nothing once they have grown).
    mesh_scratch: MeshScratch,
}

/// See [`Renderer::record_meshes`].
#[derive(Default)]
struct MeshScratch {
    /// The colliders' draw handles, cloned (wgpu handles are reference
    /// counted) so the layer can be borrowed again for pass timestamps.
    colliders: Vec<(glam::Mat4, wgpu::Buffer, wgpu::Buffer, u32)>,
    draws: Vec<colliders::MeshDraw>,
    instances: Vec<colliders::MeshInstance>,
}

/// CPU milliseconds of the last [`Renderer::render_frame`], by phase.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameCpuTimes {
    /// [`GrassLayer::prepare`]: validation, readbacks, coarse phase, uploads.
    pub prepare_ms: f64,
    /// Recording the layer's and the host's passes (encoder finished).
    pub record_ms: f64,
    /// `queue.submit`.
    pub submit_ms: f64,
}

impl Renderer {
    /// Creates targets and pipelines for `scene`'s sky, terrain and meshes.
    pub fn new(ctx: &GpuContext, scene: &Scene, config: RendererConfig) -> Result<Self> {
        let targets = FrameTargets::new(ctx, config.width, config.height, config.msaa)?;
        if !targets.depth_sampleable {
            log::warn!(
                "{:?} backend with {}x MSAA: the depth target cannot be sampled there, so occlusion culling is off (frustum, LOD and edge-on culling stay)",
                ctx.adapter_info.backend,
                config.msaa
            );
        }
        ctx.checked("creating the demo scene's pipelines", || {
            let device = &ctx.device;
            let samples = config.msaa;
            let frame = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("sward demo frame uniform"),
                size: std::mem::size_of::<FrameUniform>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let lighting = light_bindings::LightBindings::new(device);
            let statics = scene
                .statics
                .iter()
                .map(|s| {
                    let (v, i) = crate::sim::upload_mesh_buffers(device, &s.mesh);
                    (v, i, s.mesh.indices.len() as u32, s.transform.matrix())
                })
                .collect();
            Self {
                sky: sky::SkyPass::new(device, &frame, samples),
                terrain: terrain::TerrainPass::new(device, &frame, &lighting.layout, scene, samples),
                meshes: colliders::MeshPass::new(device, &frame, &lighting.layout, samples, MESH_CAPACITY),
                statics,
                lighting,
                overlay: debug::TileOverlay::new(device, &frame, samples),
                shadow_bound: None,
                in_flight: Default::default(),
                cpu: FrameCpuTimes::default(),
                edit_revision: 0,
                mesh_lods: Default::default(),
                mesh_scratch: Default::default(),
                frame,
                targets,
                config,
            }
        })
    }

    /// The targets a [`GrassLayer`] drawn by this host must be made for.
    pub fn layer_targets(&self) -> Targets {
        Targets {
            color: COLOR_FORMAT,
            depth: DEPTH_FORMAT,
            samples: self.config.msaa,
            depth_convention: DepthConvention::Standard,
        }
    }

    /// The configuration.
    pub fn config(&self) -> RendererConfig {
        self.config
    }

    /// The frame targets (colour, depth).
    pub fn targets(&self) -> &FrameTargets {
        &self.targets
    }

    /// The resolved colour of the last frame (`Rgba8UnormSrgb`, sampleable):
    /// what a viewer draws to its window.
    pub fn frame_view(&self) -> &wgpu::TextureView {
        &self.targets.resolved_view
    }

    /// Recreates the frame targets at `width` x `height` (a resized window);
    /// the pipelines do not depend on the size and are kept. On error (zero
    /// or too large) the old targets stay. The layer follows the new depth
    /// target at its next [`GrassLayer::record_culling`].
    pub fn resize(&mut self, ctx: &GpuContext, width: u32, height: u32) -> Result<()> {
        if (width, height) == (self.config.width, self.config.height) {
            return Ok(());
        }
        self.targets = FrameTargets::new(ctx, width, height, self.config.msaa)?;
        self.config.width = width;
        self.config.height = height;
        Ok(())
    }

    /// Lights terrain and meshes from baked volumes (§6.1); give the layer
    /// the same volumes ([`GrassLayer::set_volumes`]).
    pub fn set_lighting(&mut self, ctx: &GpuContext, volumes: &crate::lighting::LightingVolumes) {
        self.lighting.set(&ctx.device, volumes);
    }

    /// The layer's input for `camera` at this frame's aspect.
    pub fn frame_input(&self, camera: &Camera, time: f32, dt: f32, options: FrameOptions) -> FrameInput {
        let aspect = self.config.width as f32 / self.config.height as f32;
        FrameInput {
            view: camera.view(),
            proj: camera.proj(aspect),
            eye: camera.eye,
            time,
            dt,
            debug: DebugView {
                wireframe: options.wireframe,
                lighting_view: options.lighting_view,
            },
            pause_simulation: options.pause_simulation,
            viewport_size: glam::UVec2::new(self.config.width, self.config.height),
        }
    }

    /// Records and submits one frame at `time`, `dt` after the last: the
    /// layer's simulation, sky and terrain, static meshes and colliders,
    /// the layer's culling against that depth, the grass, the debug
    /// overlay. Never waits for the GPU; the frame's statistics arrive
    /// later through [`GrassLayer::latest_stats`]. Returns the frame's index.
    #[allow(clippy::too_many_arguments)]
    pub fn render_frame(
        &mut self,
        ctx: &GpuContext,
        scene: &Scene,
        layer: &mut GrassLayer,
        camera: &Camera,
        time: f32,
        dt: f32,
        options: FrameOptions,
    ) -> Result<u64> {
        camera.validate()?;
        let start = std::time::Instant::now();
        let input = self.frame_input(camera, time, dt, options);
        layer.prepare(&input)?;
        self.follow_shadow_map(ctx, layer);
        let prepared = std::time::Instant::now();
        let index = layer.frames() - 1;
        self.write_uniform(ctx, scene, camera, time, options.bare_ground);
        let maps = layer.layout_maps().unwrap_or(&scene.maps);
        if layer.edit_revision() != self.edit_revision {
            self.terrain.refresh_extent(&ctx.queue, scene, maps);
            self.edit_revision = layer.edit_revision();
        }
        // A streamed field's grass stands only near the eye (its tiles
        // within the radius, and those generated ahead).
        let reach = layer.field().stream().map(|s| {
            let c = s.config();
            c.radius + c.prefetch + layer.field().config.tile_size * std::f32::consts::SQRT_2
        });
        self.terrain
            .follow(&ctx.device, &ctx.queue, scene, maps, camera.eye, reach);
        let aspect = self.config.width as f32 / self.config.height as f32;
        self.terrain.cull(camera.view_proj(aspect));
        let mut enc = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("sward demo frame"),
        });
        layer.record_compute(&mut enc)?;
        self.record_meshes(ctx, &mut enc, layer, camera);
        let depth = self.targets.depth_sampleable.then_some(&self.targets.depth);
        layer.record_culling(&mut enc, depth)?;
        let lines = match (options.debug_tiles, layer.simulation()) {
            (true, Some(sim)) => debug::TileOverlay::lines(layer.field(), sim),
            _ => Vec::new(),
        };
        {
            let ts = layer.render_pass_timestamps("grass quads");
            let mut pass = self.load_pass(&mut enc, "sward grass pass", ts, false);
            layer.draw_quads(&mut pass)?;
        }
        if layer.simulation().is_some() || !lines.is_empty() {
            let ts = layer.render_pass_timestamps("refined meshes");
            let mut pass = self.load_pass(&mut enc, "sward refined mesh pass", ts, false);
            layer.draw_refined(&mut pass)?;
            self.overlay.draw(&ctx.device, &mut pass, &lines);
        }
        self.record_ground(&mut enc, layer);
        layer.end_frame(&mut enc)?;
        let commands = enc.finish();
        let recorded = std::time::Instant::now();
        self.in_flight.push_back(ctx.queue.submit([commands]));
        let ms = |a: std::time::Instant, b: std::time::Instant| (b - a).as_secs_f64() * 1e3;
        self.cpu = FrameCpuTimes {
            prepare_ms: ms(start, prepared),
            record_ms: ms(prepared, recorded),
            submit_ms: ms(recorded, std::time::Instant::now()),
        };
        Ok(index)
    }

    /// Samples the layer's sun shadow map in the terrain and mesh passes.
    fn follow_shadow_map(&mut self, ctx: &GpuContext, layer: &GrassLayer) {
        let map = layer.shadow_map();
        let view = map.map(|(v, _)| v);
        if view != self.shadow_bound.as_ref() {
            if let Some(v) = view {
                self.lighting.set_shadow_map(&ctx.device, v);
            }
            self.shadow_bound = view.cloned();
        }
        self.lighting.set_shadow_frame(map.map(|(_, f)| f));
    }

    /// CPU time of the last frame's phases.
    pub fn last_cpu_times(&self) -> FrameCpuTimes {
        self.cpu
    }

    /// Frame pacing of a loop without a swapchain: waits until at most
    /// `frames` submitted frames are unfinished, as a swapchain's latency
    /// limit would (else a headless loop queues frames without bound while
    /// the GPU falls behind). `render_frame` itself never waits; the CPU's
    /// work of the next frame overlaps the GPU's of the last ones.
    pub fn limit_frames_in_flight(&mut self, ctx: &GpuContext, frames: usize) -> Result<()> {
        while self.in_flight.len() > frames {
            let oldest = self.in_flight.pop_front().expect("non-empty");
            ctx.device
                .poll(wgpu::PollType::Wait {
                    submission_index: Some(oldest),
                    timeout: None,
                })
                .map_err(|e| crate::Error::Gpu {
                    during: "pacing the frames".into(),
                    message: e.to_string(),
                })?;
        }
        Ok(())
    }

    fn write_uniform(&self, ctx: &GpuContext, scene: &Scene, camera: &Camera, time: f32, bare_ground: bool) {
        let aspect = self.config.width as f32 / self.config.height as f32;
        let mut uniform = FrameUniform::new(camera, aspect, &scene.lighting, scene.wind.uniform(time), false, 0);
        uniform.set_look(&scene.look);
        uniform.bare_ground = bare_ground as u32;
        self.lighting.fill_uniform(&mut uniform);
        ctx.queue.write_buffer(&self.frame, 0, bytemuck::bytes_of(&uniform));
    }

    /// The terrain's colour, after the grass: the grass covers most of the
    /// ground, so the depth test rejects most of the terrain's samples
    /// before they are shaded or written. On a fill-bound GPU (an H200's
    /// few raster units) the terrain shaded before the grass cost 1.5 ms at
    /// 1080p 4x MSAA, after it 0.15 ms. Then the sky and the MSAA resolve,
    /// a pass of their own (timed apart: the resolve is most of it).
    fn record_ground(&mut self, enc: &mut wgpu::CommandEncoder, layer: &mut GrassLayer) {
        {
            let ts = layer.render_pass_timestamps("terrain");
            let mut pass = self.load_pass(enc, "sward terrain pass", ts, false);
            self.terrain
                .draw(&mut pass, &self.lighting.group, terrain::TerrainPhase::Colour);
        }
        let ts = layer.render_pass_timestamps("sky + resolve");
        let mut pass = self.load_pass(enc, "sward sky pass", ts, true);
        // After the terrain: the depth test skips the sky behind it.
        self.sky.draw(&mut pass);
    }

    /// Static meshes and the layer's colliders into the cleared targets:
    /// the opaque geometry the grass is occlusion-culled against.
    /// Colliders far off are drawn from clustered meshes
    /// ([`colliders::MeshLods`]), by their size on screen.
    fn record_meshes(
        &mut self,
        ctx: &GpuContext,
        enc: &mut wgpu::CommandEncoder,
        layer: &mut GrassLayer,
        camera: &Camera,
    ) {
        if let Some(sim) = layer.simulation() {
            if self.mesh_lods.len() > 4 * crate::base::collider::MAX_COLLIDER_SHAPES as usize {
                self.mesh_lods.clear();
            }
            for (mesh, _, v, _) in sim.collider_meshes() {
                if !self.mesh_lods.iter().any(|(k, _)| k == v) {
                    self.mesh_lods
                        .push((v.clone(), colliders::MeshLods::new(&ctx.device, mesh)));
                }
            }
        }
        let mut sc = std::mem::take(&mut self.mesh_scratch);
        sc.colliders.clear();
        if let Some(sim) = layer.simulation() {
            let handles = sim.collider_meshes();
            sc.colliders
                .extend(handles.map(|(mesh, m, v, i)| (m, v.clone(), i.clone(), mesh.indices.len() as u32)));
        }
        // Nearest first: the depth test then rejects the samples of
        // colliders behind others before they are shaded (the herd's mesh
        // pass 0.51 -> 0.48 ms on an H200). Instanced draws keep the order.
        let eye = camera.eye;
        let distance = |m: &glam::Mat4| m.w_axis.truncate().distance_squared(eye);
        sc.colliders
            .sort_unstable_by(|a, b| distance(&a.0).total_cmp(&distance(&b.0)));
        // Pixels per metre at unit distance.
        let px = 0.5 * self.config.height as f32 / (0.5 * camera.fov_y).tan();
        let lods = &self.mesh_lods;
        let level = |m: &glam::Mat4, v: &'_ wgpu::Buffer| {
            let lod = &lods.iter().find(|(k, _)| k == v)?.1;
            let distance = m.w_axis.truncate().distance(camera.eye).max(1e-3);
            lod.level(lod.radius * m.x_axis.truncate().length() * px / distance)
        };
        let statics = self
            .statics
            .iter()
            .map(|s| (&s.0, &s.1, s.2, colliders::MeshInstance::new(s.3, STATIC_COLOR)));
        let movers = sc.colliders.iter().map(|(m, v, i, n)| {
            let (v, i, n) = level(m, v).map_or((v, i, *n), |l| (&l.0, &l.1, l.2));
            (v, i, n, colliders::MeshInstance::new(*m, COLLIDER_COLOR))
        });
        sc.draws.clear();
        sc.instances.clear();
        colliders::instanced(statics.chain(movers), &mut sc.draws, &mut sc.instances);
        self.meshes.update(&ctx.queue, &sc.instances);
        {
            let ts = layer.render_pass_timestamps("clear");
            // SAFETY: every sample of the colour target is written before it
            // is read or resolved: the sky, drawn at the far plane with the
            // depth test passing at equal depth, covers every sample that no
            // mesh, clump or terrain did (the depth is cleared to the far
            // plane). A clear of the 4x MSAA colour costs a fill-bound GPU.
            let dont_care = wgpu::LoadOp::DontCare(unsafe { wgpu::LoadOpDontCare::enabled() });
            drop(enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("sward clear pass"),
                color_attachments: &[Some(self.targets.color_attachment(dont_care, false))],
                depth_stencil_attachment: Some(self.targets.depth_attachment(wgpu::LoadOp::Clear(1.0))),
                timestamp_writes: ts,
                occlusion_query_set: None,
                multiview_mask: None,
            }));
        }
        if !sc.draws.is_empty() {
            let ts = layer.render_pass_timestamps("meshes");
            let mut pass = self.load_pass(enc, "sward mesh pass", ts, false);
            self.meshes.draw(&mut pass, &self.lighting.group, &sc.draws);
        }
        self.mesh_scratch = sc;
        // The terrain's depth: an occluder for the culling and the grass.
        let ts = layer.render_pass_timestamps("terrain depth");
        let mut pass = self.load_pass(enc, "sward terrain depth pass", ts, false);
        self.terrain
            .draw(&mut pass, &self.lighting.group, terrain::TerrainPhase::Depth);
    }

    /// A render pass that keeps colour and depth; `resolve` on the frame's last pass.
    fn load_pass<'a>(
        &'a self,
        enc: &'a mut wgpu::CommandEncoder,
        label: &'static str,
        timestamp_writes: Option<wgpu::RenderPassTimestampWrites<'_>>,
        resolve: bool,
    ) -> wgpu::RenderPass<'a> {
        enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(label),
            color_attachments: &[Some(self.targets.color_attachment(wgpu::LoadOp::Load, resolve))],
            depth_stencil_attachment: Some(self.targets.depth_attachment(wgpu::LoadOp::Load)),
            timestamp_writes,
            occlusion_query_set: None,
            multiview_mask: None,
        })
    }

    /// The last frame as tightly packed RGBA8 (sRGB) rows, opaque. Waits
    /// for the GPU (output, not the frame path).
    pub fn read_rgba(&self, ctx: &GpuContext) -> Result<Vec<u8>> {
        let mut rgba = crate::gpu::readback::read_rgba8(ctx, &self.targets.resolved)?;
        // The alpha channel holds the grass coverage alpha, not opacity: the frame is opaque.
        for px in rgba.chunks_exact_mut(4) {
            px[3] = 255;
        }
        Ok(rgba)
    }

    /// Writes the last frame as a PNG.
    pub fn save_png(&self, ctx: &GpuContext, path: &std::path::Path) -> Result<()> {
        let rgba = self.read_rgba(ctx)?;
        crate::scene::image_io::write_png_rgba(path, self.config.width, self.config.height, &rgba)
    }
}
