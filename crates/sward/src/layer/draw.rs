//! The drawing half of the layer (§6): frame uniform, lighting bindings,
//! the quad and refined-mesh pipelines for the host's targets, and the
//! GPU culling that feeds their indirect draws.

use super::{FrameInput, LayerConfig, Targets};
use crate::render::common::TargetState;
use crate::render::{grass, light_bindings, refined, FrameUniform, GrassTextures, LightingView};
use crate::scene::{Frustum, Lighting, Look};
use crate::visibility::{RefinedLod, VisibilityPass};
use crate::{Field, GpuContext, Result, Simulation};
use std::ops::Range;

/// Debug views of the grass (the CLI's viewer toggles them).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DebugView {
    /// Draw the refined meshes of deformed clumps as the edges of their
    /// simulation grid (rows x columns), to see what the collision pass moved.
    pub wireframe: bool,
    /// Show the lighting alone instead of the shaded grass.
    pub lighting_view: LightingView,
}

pub(super) struct GrassDraw {
    frame: wgpu::Buffer,
    lighting: light_bindings::LightBindings,
    grass: grass::GrassPass,
    refined: Option<refined::RefinedPass>,
    visibility: Option<VisibilityPass>,
    last_uniform: FrameUniform,
    last_input: FrameInput,
    /// Clump ranges of the paper's CPU tile culling (without GPU culling).
    ranges: Vec<Range<u32>>,
    visible_tiles: u32,
    state: TargetState,
    encodes_srgb: bool,
    layers: u32,
}

impl GrassDraw {
    pub fn new(
        ctx: &GpuContext,
        field: &Field,
        textures: &GrassTextures,
        sim: Option<&Simulation>,
        targets: &Targets,
        config: &LayerConfig,
    ) -> Result<Self> {
        let device = &ctx.device;
        let frame = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("sward layer frame uniform"),
            size: std::mem::size_of::<FrameUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let reverse_z = targets.depth_convention.is_reverse();
        let mut visibility = match config.culling.gpu {
            true => Some(VisibilityPass::new(ctx, field, &frame, targets.samples, reverse_z)?),
            false => None,
        };
        let state = TargetState {
            samples: targets.samples,
            alpha_to_coverage: config.uses_alpha_to_coverage(targets.samples),
            depth: true,
            color_format: targets.color,
            depth_format: targets.depth,
            reverse_z,
        };
        ctx.checked("creating the grass pipelines", || {
            let empty_list = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("sward empty instance list"),
                size: 16,
                usage: wgpu::BufferUsages::STORAGE,
                mapped_at_creation: false,
            });
            let lighting = light_bindings::LightBindings::new(device);
            let visible = visibility.as_ref().map_or(&empty_list, |v| &v.visible);
            let grass = grass::GrassPass::new(
                device,
                &frame,
                (&field.clumps, &field.trails),
                textures,
                visible,
                &lighting.layout,
                state,
                (config.crossed.quads, config.trimmed_billboards),
            );
            let refined = sim.map(|sim| {
                if let Some(v) = &mut visibility {
                    v.attach_simulation(device, &frame, field, sim);
                }
                let slots = visibility.as_ref().map_or(&empty_list, |v| &v.visible_slots);
                refined::RefinedPass::new(
                    device,
                    &frame,
                    &field.clumps,
                    textures,
                    sim,
                    slots,
                    &lighting.layout,
                    state,
                )
            });
            Self {
                frame,
                lighting,
                grass,
                refined,
                visibility,
                last_uniform: FrameUniform::default(),
                last_input: FrameInput::default(),
                ranges: Vec::new(),
                visible_tiles: 0,
                state,
                encodes_srgb: targets.encodes_srgb(),
                layers: textures.layers,
            }
        })
    }

    pub fn set_volumes(&mut self, device: &wgpu::Device, volumes: &crate::lighting::LightingVolumes) {
        self.lighting.set(device, volumes);
    }

    /// Binds the sun shadow map for the grass passes.
    pub fn set_shadow_map(&mut self, device: &wgpu::Device, view: &wgpu::TextureView) {
        self.lighting.set_shadow_map(device, view);
    }

    /// This frame's shadow fields, written with the next prepare.
    pub fn set_shadow_frame(&mut self, frame: Option<crate::render::shadow::ShadowFrame>) {
        self.lighting.set_shadow_frame(frame);
    }

    /// Takes a streamed field's refilled tile slots into the GPU culling.
    pub fn refresh_tiles(&mut self, queue: &wgpu::Queue, field: &Field, changed: &[u32]) {
        if let Some(v) = &mut self.visibility {
            v.refresh_tiles(queue, field, changed);
        }
    }

    pub fn visibility(&self) -> Option<&VisibilityPass> {
        self.visibility.as_ref()
    }

    pub fn last_uniform(&self) -> &FrameUniform {
        &self.last_uniform
    }

    /// The input of the last [`GrassDraw::prepare`].
    pub fn last_input(&self) -> &FrameInput {
        &self.last_input
    }

    /// Clumps drawn, tiles visible and draws issued by the CPU tile culling.
    pub fn cpu_culling(&self) -> (u32, u32, u32) {
        let clumps = self.ranges.iter().map(|r| r.len() as u32).sum();
        (clumps, self.visible_tiles, self.ranges.len() as u32)
    }

    /// Writes the frame uniform and the culling's inputs for `input`.
    #[allow(clippy::too_many_arguments)]
    pub fn prepare(
        &mut self,
        queue: &wgpu::Queue,
        field: &Field,
        sim: Option<&Simulation>,
        input: &FrameInput,
        (lighting, look): (&Lighting, &Look),
        wind: &crate::Wind,
        config: &LayerConfig,
    ) {
        self.last_input = *input;
        let vp = input.proj * input.view;
        let mut uniform = FrameUniform::from_view_proj(
            vp,
            input.eye,
            lighting,
            wind.uniform(input.time),
            self.state.alpha_to_coverage,
            self.layers,
        );
        if self.state.alpha_to_coverage && !config.sharpened_coverage {
            uniform.alpha_to_coverage = 2;
        }
        let sim_any = sim;
        let sim = sim.filter(|_| self.refined.is_some());
        uniform.refined_drawn = sim.is_some() as u32;
        if let Some(sim) = sim_any {
            let c = sim.config();
            uniform.sim_clock = sim.clock() as f32;
            uniform.trail_duration = if c.lasting_trails { c.recover_duration } else { 0.0 };
        }
        uniform.refined_samples = config.refined_tessellation.clamp(1, 8);
        let culling = config.culling;
        uniform.culled_list = self.visibility.is_some() as u32;
        uniform.lod_on = culling.lod.is_some() as u32;
        uniform.lod = culling.lod.map_or([0.0; 4], |l| l.uniform());
        uniform.wireframe = input.debug.wireframe as u32;
        uniform.lighting_view = input.debug.lighting_view as u32;
        uniform.encode_srgb = self.encodes_srgb as u32;
        uniform.set_look(look);
        uniform.crossed_quads = config.crossed.quads;
        uniform.crossed_distance = config.crossed.distance;
        uniform.trim = config.trimmed_billboards as u32;
        uniform.viewport = input.viewport_size.as_vec2().to_array();
        let mut refined_lod = RefinedLod::default();
        if let (Some(sim), Some(refined)) = (sim, &self.refined) {
            let c = sim.config();
            let s = uniform.refined_samples;
            refined_lod = RefinedLod {
                segment_px: config.refined_segment_pixels,
                rows: c.rows,
                cols: c.cols,
                samples: s,
                viewport_h: input.viewport_size.y as f32,
                args: refined.indices.level_args(c.rows, c.cols, s),
            };
            // The full level's index count, first index (the instance count
            // is the collision pass's high-water mark).
            let full = refined_lod.args[0];
            queue.write_buffer(&sim.draw_args, 0, bytemuck::bytes_of(&full[0]));
            queue.write_buffer(&sim.draw_args, 8, bytemuck::bytes_of(&full[2]));
        }
        self.lighting.fill_uniform(&mut uniform);
        queue.write_buffer(&self.frame, 0, bytemuck::bytes_of(&uniform));
        self.last_uniform = uniform;
        match &mut self.visibility {
            Some(v) => {
                let order = culling.front_to_back.then_some(input.eye);
                // The cull parameters are written with the depth, in `record_culling`.
                v.prepare(queue, self.grass.index_count(), refined_lod, order);
            }
            None => {
                (self.ranges, self.visible_tiles) = field.octree.visible_ranges(&Frustum::from_view_proj(vp));
            }
        }
    }

    /// The depth pyramid of `depth` (or none) and the cull kernels.
    pub fn record_culling(
        &mut self,
        ctx: &GpuContext,
        enc: &mut wgpu::CommandEncoder,
        timer: &mut crate::gpu::GpuTimer,
        depth: Option<&wgpu::TextureView>,
        culling: &crate::visibility::CullConfig,
        with_sim: bool,
    ) {
        let vp = self.last_uniform.view_proj();
        if let Some(v) = &mut self.visibility {
            v.set_depth(&ctx.device, depth);
            // Written here: whether occlusion runs depends on the depth given now.
            ctx.queue
                .write_buffer(v.params_buffer(), 0, bytemuck::bytes_of(&v.params(culling, vp)));
            v.record(enc, timer, with_sim && self.refined.is_some());
        }
    }

    /// The undeformed clumps as quads.
    pub fn draw_quads(&self, pass: &mut wgpu::RenderPass<'_>) {
        match &self.visibility {
            Some(v) => self.grass.draw_indirect(pass, &self.lighting.group, &v.quad_args),
            None => self.grass.draw(pass, &self.lighting.group, &self.ranges),
        }
    }

    /// The deformed clumps' refined meshes (nothing without a simulation).
    pub fn draw_refined(&self, pass: &mut wgpu::RenderPass<'_>, sim: Option<&Simulation>) {
        if let (Some(sim), Some(refined)) = (sim, &self.refined) {
            match &self.visibility {
                Some(v) => refined.draw(pass, &self.lighting.group, &v.refined_args, true),
                None => refined.draw(pass, &self.lighting.group, &sim.draw_args, false),
            }
        }
    }

    /// The cull counters buffer (GPU culling only).
    pub fn cull_counters(&self) -> Option<&wgpu::Buffer> {
        self.visibility.as_ref().map(|v| &v.counters)
    }
}
