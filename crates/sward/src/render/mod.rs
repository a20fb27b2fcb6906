//! Paper §6: rendering. Sky, terrain and the undeformed clumps as instanced
//! quads with alpha-to-coverage (§6.2) into MSAA targets, resolved.

pub mod colliders;
pub mod common;
pub mod debug;
pub mod frame;
pub mod grass;
pub mod light_bindings;
pub mod refined;
pub mod sky;
pub mod targets;
pub mod terrain;
pub mod textures;

pub use crate::scene::Camera;
pub use frame::FrameUniform;
pub use textures::{GrassImages, GrassTextures};

use crate::gpu::{readback, GpuTimer, PassTime};
use crate::scene::Frustum;
use crate::visibility::{CullConfig, CullStats, VisibilityPass};
use crate::{Field, GpuContext, Result, Scene, Simulation};
use targets::FrameTargets;

/// How frames are rendered.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RendererConfig {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// MSAA samples: 1, 2, 4 (default) or 8.
    pub msaa: u32,
    /// Alpha-to-coverage for the grass (§6.2); off = alpha test at 0.5.
    /// With one sample per pixel there is no coverage to share, so it
    /// falls back to the alpha test.
    pub alpha_to_coverage: bool,
    /// Samples per cell side of the smooth (Catmull-Rom) patch through a
    /// deformed clump's refined grid; 1 draws the grid faceted, as the paper.
    pub refined_tessellation: u32,
    /// Visibility: GPU-driven culling and distance LOD, or the paper's tiles.
    pub culling: CullConfig,
}

impl RendererConfig {
    /// Whether alpha-to-coverage is really in effect (it needs MSAA).
    pub fn uses_alpha_to_coverage(&self) -> bool {
        self.alpha_to_coverage && self.msaa > 1
    }
}

impl Default for RendererConfig {
    fn default() -> Self {
        Self {
            width: 1280,
            height: 720,
            msaa: 4,
            alpha_to_coverage: true,
            refined_tessellation: 3,
            culling: CullConfig::default(),
        }
    }
}

/// What one frame did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrameStats {
    /// Clumps in the field.
    pub clumps: u32,
    /// Clumps in the drawn ranges.
    pub drawn_clumps: u32,
    /// Tiles that passed view culling.
    pub visible_tiles: u32,
    /// Tiles in the field.
    pub total_tiles: u32,
    /// Instanced draws issued for the grass.
    pub grass_draws: u32,
    /// GPU milliseconds per pass (empty without timestamp queries).
    pub passes: Vec<PassTime>,
    /// What the GPU culling did (`None` with the paper's CPU tile culling).
    pub cull: Option<CullStats>,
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
}

/// What the lit passes show; the debug views make the baked volumes (§6.1) visible.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LightingView {
    /// Albedo times light, as normally.
    #[default]
    Shaded,
    /// The light alone (sky from the volumes or the ambient, sun, self-occlusion) on white surfaces.
    Light,
    /// The baked ambient occlusion alone (white without volumes).
    Occlusion,
}

impl FrameStats {
    /// GPU milliseconds of pass `name`, if timed.
    pub fn pass_ms(&self, name: &str) -> Option<f64> {
        self.passes.iter().find(|p| p.pass == name).map(|p| p.ms)
    }
}

/// Renders a field offscreen. An engine with its own render pass uses the
/// passes ([`grass::GrassPass`] etc.) directly instead.
pub struct Renderer {
    config: RendererConfig,
    targets: FrameTargets,
    frame: wgpu::Buffer,
    sky: sky::SkyPass,
    terrain: terrain::TerrainPass,
    grass: grass::GrassPass,
    refined: Option<refined::RefinedPass>,
    meshes: colliders::MeshPass,
    statics: Vec<(wgpu::Buffer, wgpu::Buffer, u32, glam::Mat4)>,
    lighting: light_bindings::LightBindings,
    light: Option<LightState>,
    overlay: debug::TileOverlay,
    timer: GpuTimer,
    layers: u32,
    visibility: Option<VisibilityPass>,
    last_uniform: FrameUniform,
    /// Stands in for the culled lists when GPU culling is off.
    empty_list: wgpu::Buffer,
}

/// Frame-uniform lighting fields of baked volumes.
#[derive(Clone, Copy, Debug)]
struct LightState {
    min: glam::Vec3,
    size: glam::Vec3,
    self_occlusion: f32,
    translucency: f32,
}

/// Albedo of static meshes (rock grey) and colliders (clay).
const STATIC_COLOR: glam::Vec3 = glam::Vec3::new(0.42, 0.40, 0.37);
const COLLIDER_COLOR: glam::Vec3 = glam::Vec3::new(0.60, 0.36, 0.24);
/// Instances the mesh pass holds: statics plus the largest collider count.
const MESH_CAPACITY: u32 = 512;

impl Renderer {
    /// Creates targets and pipelines for `field` of `scene`.
    pub fn new(
        ctx: &GpuContext,
        scene: &Scene,
        field: &Field,
        textures: &GrassTextures,
        config: RendererConfig,
    ) -> Result<Self> {
        let targets = FrameTargets::new(ctx, config.width, config.height, config.msaa)?;
        config.culling.validate()?;
        let frame = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("sward frame uniform"),
            size: std::mem::size_of::<FrameUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        if config.culling.gpu && config.culling.occlusion && !targets.depth_sampleable {
            log::warn!(
                "{:?} backend with {}x MSAA: the depth target cannot be sampled there, so occlusion culling is off (frustum, LOD and edge-on culling stay)",
                ctx.adapter_info.backend,
                config.msaa
            );
        }
        let visibility = match config.culling.gpu {
            true => Some(VisibilityPass::new(
                ctx,
                field,
                &frame,
                targets.depth_sampleable.then_some(&targets.depth),
                (config.width, config.height),
                config.msaa,
            )?),
            false => None,
        };
        ctx.checked("creating the render pipelines", || {
            let device = &ctx.device;
            let samples = config.msaa;
            let empty_list = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("sward empty instance list"),
                size: 16,
                usage: wgpu::BufferUsages::STORAGE,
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
                grass: grass::GrassPass::new(
                    device,
                    &frame,
                    &field.clumps,
                    textures,
                    visibility.as_ref().map_or(&empty_list, |v| &v.visible),
                    &lighting.layout,
                    common::TargetState {
                        samples,
                        alpha_to_coverage: config.uses_alpha_to_coverage(),
                        depth: true,
                    },
                ),
                refined: None,
                meshes: colliders::MeshPass::new(device, &frame, &lighting.layout, samples, MESH_CAPACITY),
                statics,
                lighting,
                light: None,
                overlay: debug::TileOverlay::new(device, &frame, samples),
                timer: GpuTimer::new(ctx, 8),
                visibility,
                last_uniform: FrameUniform::default(),
                empty_list,
                frame,
                targets,
                config,
                layers: textures.layers,
            }
        })
    }

    /// The configuration.
    pub fn config(&self) -> RendererConfig {
        self.config
    }

    /// The GPU visibility passes (`None` with the paper's CPU tile culling).
    pub fn visibility(&self) -> Option<&VisibilityPass> {
        self.visibility.as_ref()
    }

    /// The frame uniform of the last frame (the CPU ports take it).
    pub fn last_frame_uniform(&self) -> &FrameUniform {
        &self.last_uniform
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
    /// or too large) the old targets stay.
    pub fn resize(&mut self, ctx: &GpuContext, width: u32, height: u32) -> Result<()> {
        if (width, height) == (self.config.width, self.config.height) {
            return Ok(());
        }
        self.targets = FrameTargets::new(ctx, width, height, self.config.msaa)?;
        self.config.width = width;
        self.config.height = height;
        if let Some(v) = &mut self.visibility {
            let depth = self.targets.depth_sampleable.then_some(&self.targets.depth);
            v.set_depth(&ctx.device, depth, (width, height));
        }
        Ok(())
    }

    /// Lights every pass from baked volumes (§6.1) instead of the constant ambient.
    pub fn set_lighting(&mut self, ctx: &GpuContext, volumes: &crate::lighting::LightingVolumes) {
        self.lighting.set(&ctx.device, volumes);
        self.light = Some(LightState {
            min: volumes.min,
            size: volumes.size,
            self_occlusion: volumes.self_occlusion,
            translucency: volumes.translucency,
        });
    }

    /// Prepares the pass that draws `sim`'s refined meshes.
    pub fn attach_simulation(
        &mut self,
        ctx: &GpuContext,
        field: &Field,
        textures: &GrassTextures,
        sim: &Simulation,
    ) -> Result<()> {
        let state = common::TargetState {
            samples: self.config.msaa,
            alpha_to_coverage: self.config.uses_alpha_to_coverage(),
            depth: true,
        };
        let pass = ctx.checked("creating the refined-mesh pipeline", || {
            if let Some(v) = &mut self.visibility {
                v.attach_simulation(&ctx.device, &self.frame, field, sim);
            }
            let slots = self.visibility.as_ref().map_or(&self.empty_list, |v| &v.visible_slots);
            refined::RefinedPass::new(
                &ctx.device,
                &self.frame,
                &field.clumps,
                textures,
                sim,
                slots,
                &self.lighting.layout,
                state,
            )
        })?;
        self.refined = Some(pass);
        Ok(())
    }

    /// Renders one frame at `time` seconds without collisions and waits for it.
    pub fn render(
        &mut self,
        ctx: &GpuContext,
        scene: &Scene,
        field: &Field,
        camera: &Camera,
        time: f32,
    ) -> Result<FrameStats> {
        self.render_frame(ctx, scene, field, None, camera, time, FrameOptions::default())
    }

    /// Renders one frame at `time` seconds: sky and terrain, colliders,
    /// undeformed quads, refined meshes of deformed clumps (when `sim` is
    /// given, after [`Renderer::attach_simulation`]), the debug overlay.
    #[allow(clippy::too_many_arguments)]
    pub fn render_frame(
        &mut self,
        ctx: &GpuContext,
        scene: &Scene,
        field: &Field,
        sim: Option<&Simulation>,
        camera: &Camera,
        time: f32,
        options: FrameOptions,
    ) -> Result<FrameStats> {
        camera.validate()?;
        if !time.is_finite() {
            return Err(crate::Error::invalid("time", format!("{time} is not finite")));
        }
        let aspect = self.config.width as f32 / self.config.height as f32;
        let sim = sim.filter(|_| self.refined.is_some());
        let mut uniform = FrameUniform::new(
            camera,
            aspect,
            &scene.lighting,
            scene.wind.uniform(time),
            self.config.uses_alpha_to_coverage(),
            self.layers,
        );
        uniform.flags[2] = sim.is_some() as u32;
        uniform.flags[3] = self.config.refined_tessellation.clamp(1, 8);
        let culling = self.config.culling;
        uniform.cull = [self.visibility.is_some() as u32, culling.lod.is_some() as u32, 0, 0];
        uniform.lod = culling.lod.map_or([0.0; 4], |l| l.uniform());
        let mut refined_vertices = 0;
        uniform.debug = [options.wireframe as u32, options.lighting_view as u32, 0, 0];
        if let Some(sim) = sim {
            let c = sim.config();
            let s = uniform.flags[3];
            refined_vertices = (c.rows - 1) * (c.cols - 1) * 6 * s * s;
            ctx.queue
                .write_buffer(&sim.draw_args, 0, bytemuck::bytes_of(&refined_vertices));
        }
        if let Some(l) = self.light {
            uniform.volume_min = l.min.extend(0.0).to_array();
            uniform.volume_inv_size = l.size.recip().extend(0.0).to_array();
            uniform.light = [1.0, l.self_occlusion, l.translucency, 0.0];
        }
        ctx.queue.write_buffer(&self.frame, 0, bytemuck::bytes_of(&uniform));
        self.last_uniform = uniform;

        let (ranges, visible_tiles) = match &self.visibility {
            Some(v) => {
                let order = culling.front_to_back.then_some(camera.eye);
                v.prepare(
                    &ctx.queue,
                    &v.params(&culling, uniform.view_proj()),
                    refined_vertices,
                    order,
                );
                (Vec::new(), 0)
            }
            None => field
                .octree
                .visible_ranges(&Frustum::from_view_proj(uniform.view_proj())),
        };

        self.timer.begin_frame();
        let mut enc = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("sward frame"),
        });
        {
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("sward sky + terrain pass"),
                color_attachments: &[Some(
                    self.targets
                        .color_attachment(wgpu::LoadOp::Clear(wgpu::Color::BLACK), false),
                )],
                depth_stencil_attachment: Some(self.targets.depth_attachment(wgpu::LoadOp::Clear(1.0))),
                timestamp_writes: self.timer.render_pass("terrain"),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            self.terrain.draw(&mut pass, &self.lighting.group);
            // After the terrain: the depth test skips the sky behind it.
            self.sky.draw(&mut pass);
        }
        let lines = match (options.debug_tiles, sim) {
            (true, Some(sim)) => debug::TileOverlay::lines(field, sim),
            _ => Vec::new(),
        };
        let mut instances: Vec<colliders::MeshInstance> = self
            .statics
            .iter()
            .map(|s| colliders::MeshInstance::new(s.3, STATIC_COLOR))
            .collect();
        let mut draws: Vec<colliders::MeshDraw> = self
            .statics
            .iter()
            .map(|s| colliders::MeshDraw {
                vertices: &s.0,
                indices: &s.1,
                index_count: s.2,
            })
            .collect();
        if let Some(sim) = sim {
            for (mesh, m, v, i) in sim.collider_meshes() {
                instances.push(colliders::MeshInstance::new(m, COLLIDER_COLOR));
                draws.push(colliders::MeshDraw {
                    vertices: v,
                    indices: i,
                    index_count: mesh.indices.len() as u32,
                });
            }
        }
        if !draws.is_empty() {
            self.meshes.update(&ctx.queue, &instances);
            let mut pass = load_pass(
                &self.targets,
                &mut self.timer,
                &mut enc,
                "sward mesh pass",
                "meshes",
                false,
            );
            self.meshes.draw(&mut pass, &self.lighting.group, &draws);
        }
        if let Some(v) = &self.visibility {
            v.record(&mut enc, &mut self.timer, sim.is_some());
        }
        {
            let last = sim.is_none() && lines.is_empty();
            let mut pass = load_pass(
                &self.targets,
                &mut self.timer,
                &mut enc,
                "sward grass pass",
                "grass quads",
                last,
            );
            match &self.visibility {
                Some(v) => self.grass.draw_indirect(&mut pass, &self.lighting.group, &v.quad_args),
                None => self.grass.draw(&mut pass, &self.lighting.group, &ranges),
            }
        }
        if sim.is_some() || !lines.is_empty() {
            let mut pass = load_pass(
                &self.targets,
                &mut self.timer,
                &mut enc,
                "sward refined mesh pass",
                "refined meshes",
                true,
            );
            if let (Some(sim), Some(refined)) = (sim, &self.refined) {
                let args = self.visibility.as_ref().map_or(&sim.draw_args, |v| &v.refined_args);
                refined.draw(&mut pass, &self.lighting.group, args);
            }
            self.overlay.draw(&ctx.device, &mut pass, &lines);
        }
        self.timer.resolve(&mut enc);
        ctx.queue.submit([enc.finish()]);
        ctx.wait_idle()?;
        let cull = match &self.visibility {
            Some(v) => Some(v.read_stats(ctx)?),
            None => None,
        };
        Ok(FrameStats {
            clumps: field.clump_count,
            drawn_clumps: cull.map_or(ranges.iter().map(|r| r.len() as u32).sum(), |c| c.counters.clumps_drawn),
            visible_tiles: cull.map_or(visible_tiles, |c| c.counters.tiles_visible),
            total_tiles: field.tiles.len() as u32,
            grass_draws: cull.map_or(ranges.len() as u32, |_| 1),
            passes: self.timer.read(ctx)?,
            cull,
        })
    }

    /// The last frame as tightly packed RGBA8 (sRGB) rows, opaque.
    pub fn read_rgba(&self, ctx: &GpuContext) -> Result<Vec<u8>> {
        let mut rgba = readback::read_rgba8(ctx, &self.targets.resolved)?;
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

/// A render pass that keeps colour and depth, timed as `timer_name`;
/// `resolve` on the frame's last pass.
fn load_pass<'a>(
    targets: &'a FrameTargets,
    timer: &'a mut GpuTimer,
    enc: &'a mut wgpu::CommandEncoder,
    label: &'static str,
    timer_name: &'static str,
    resolve: bool,
) -> wgpu::RenderPass<'a> {
    enc.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(targets.color_attachment(wgpu::LoadOp::Load, resolve))],
        depth_stencil_attachment: Some(targets.depth_attachment(wgpu::LoadOp::Load)),
        timestamp_writes: timer.render_pass(timer_name),
        occlusion_query_set: None,
        multiview_mask: None,
    })
}
