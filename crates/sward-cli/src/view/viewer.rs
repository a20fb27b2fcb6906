//! The viewer's state and one frame of it: input to camera and ball, the
//! simulation step, the render, the HUD and the presentation; the switches
//! the keys flip; the script commands.

use super::ball::{ray_terrain, Ball};
use super::camera::FlyCamera;
use super::hud::{self, Hud};
use super::input::{Held, Key};
use super::stats::History;
use super::surface::{self, Overlay, Surface};
use super::ViewArgs;

mod brush;
mod controls;
use crate::setup::FrameConfig;
use crate::setup::{self, World};
use anyhow::Result;
pub use brush::Tool;
use glam::{Vec2, Vec3};
use std::time::Instant;
use sward::sim::ColliderId;
use sward::{FrameOptions, GpuContext};
use winit::event_loop::ActiveEventLoop;

/// Simulation seconds per frame with a script.
pub const SCRIPT_DT: f32 = 1.0 / 60.0;

/// Everything the open viewer holds.
pub struct Viewer {
    pub ctx: GpuContext,
    pub surface: Surface,
    world: World,
    config: FrameConfig,
    msaa_choices: Vec<u32>,
    pub fly: FlyCamera,
    ball: Option<(ColliderId, Ball)>,
    pub held: Held,
    options: FrameOptions,
    paused: bool,
    step_once: bool,
    time_scale: f32,
    time: f32,
    last_frame: Option<Instant>,
    scripted: bool,
    pub show_hud: bool,
    pub egui: egui::Context,
    pub egui_state: egui_winit::State,
    history: History,
    message: String,
    /// Esc was pressed.
    pub quit: bool,
    /// `--fly`: the camera follows the scene's flight path at this speed.
    fly_speed: Option<f32>,
    /// The grass brush (B, left mouse, U).
    brush: brush::Brush,
    /// The ground point under the cursor (the HUD's grass query).
    cursor_ground: Option<Vec2>,
    /// Where G saves the edits: beside the scene file.
    edits_dir: std::path::PathBuf,
    /// The scene file (`None`: the embedded default scene).
    scene_file: Option<std::path::PathBuf>,
}

impl Viewer {
    /// Opens the window, sets the scene up and places the ball.
    pub fn open(event_loop: &ActiveEventLoop, args: &ViewArgs, scripted: bool) -> Result<Self> {
        let (ctx, surface) = surface::open(event_loop, args.scene.size, !args.no_vsync)?;
        println!("adapter: {}", ctx.describe());
        let own = u32::from(!args.no_driven_collider);
        let opts = setup::SetupOptions {
            duration: 600.0,
            own_colliders: own,
            scene_colliders: !args.no_colliders,
            editable: true,
        };
        let mut world = setup::build(&ctx, &args.scene, &opts)?;
        let fly = FlyCamera::from_camera(&world.camera);
        let ball = match world.layer.simulation() {
            Some(_) if own == 1 => Some(add_driven(&mut world, args, &fly)?),
            _ => None,
        };
        if let Some((_, b)) = &ball {
            announce_driven(b, &world, args);
        }
        let msaa_choices = msaa_choices(&ctx);
        let (egui, egui_state) = hud_input(&ctx, &surface);
        let config = world.frame_config();
        let mut v = Self {
            ctx,
            surface,
            world,
            config,
            msaa_choices,
            fly,
            ball,
            held: Held::default(),
            options: FrameOptions::default(),
            paused: false,
            step_once: false,
            time_scale: 1.0,
            time: 0.0,
            last_frame: None,
            scripted,
            show_hud: true,
            egui,
            egui_state,
            history: History::default(),
            message: String::new(),
            quit: false,
            fly_speed: args.fly,
            brush: Default::default(),
            cursor_ground: None,
            edits_dir: args
                .scene
                .scene
                .as_deref()
                .map_or_else(|| "sward.edits".into(), sward::scene::file::edits_dir),
            scene_file: args.scene.scene.clone(),
        };
        if !scripted {
            let (w, h) = v.surface.size();
            v.resize(w, h)?;
        }
        Ok(v)
    }

    /// Follows a resized window. A script keeps the frame at `--size` (the
    /// blit scales it) so its screenshots do not depend on the window manager.
    pub fn resize(&mut self, w: u32, h: u32) -> Result<()> {
        self.surface.resize(&self.ctx, w, h)?;
        if !self.scripted && w > 0 && h > 0 {
            self.world.renderer.resize(&self.ctx, w, h)?;
            self.config = self.world.frame_config();
        }
        Ok(())
    }

    /// Renders and presents one frame.
    pub fn frame(&mut self) -> Result<()> {
        let start = Instant::now();
        let dt = if self.scripted {
            SCRIPT_DT
        } else {
            self.last_frame
                .map(|t| t.elapsed().as_secs_f32())
                .unwrap_or(SCRIPT_DT)
                .clamp(1e-4, 0.1)
        };
        self.last_frame = Some(start);
        self.apply_held(dt);
        let (step_dt, paused) = self.advance(dt)?;
        if let Some(speed) = self.fly_speed {
            self.fly = FlyCamera::from_camera(&self.world.scene.flight_camera(speed, self.time));
        }
        let camera = self.fly.camera();
        let options = FrameOptions {
            pause_simulation: paused,
            ..self.options
        };
        let w = &mut self.world;
        w.renderer
            .render_frame(&self.ctx, &w.scene, &mut w.layer, &camera, self.time, step_dt, options)?;
        let overlay = self.hud_overlay();
        self.surface
            .present(&self.ctx, self.world.renderer.frame_view(), overlay)?;
        let cpu_ms = start.elapsed().as_secs_f64() * 1e3;
        // The statistics of a frame or two ago: the frame path never waits.
        let stats = self.world.layer.latest_stats().map(|(_, s)| s).unwrap_or_default();
        self.history.push(cpu_ms, &stats, stats.sim.as_ref());
        self.fill_record();
        Ok(())
    }

    /// Camera flight and ball driving from the held keys.
    fn apply_held(&mut self, dt: f32) {
        let h = &self.held;
        let axis = |pos: Key, neg: Key| h.axis(pos) - h.axis(neg);
        let fly = Vec3::new(axis(Key::D, Key::A), axis(Key::E, Key::Q), axis(Key::W, Key::S));
        let fast = h.has(Key::Shift);
        let terrain = &self.world.scene.terrain;
        self.fly.fly(fly, fast, dt, terrain);
        let drive = Vec2::new(axis(Key::Right, Key::Left), axis(Key::Up, Key::Down));
        if let Some((_, ball)) = self.ball.as_mut() {
            if drive != Vec2::ZERO {
                // Up rolls away from the camera, right to its right.
                let f = self.fly.ground_forward();
                let right = Vec2::new(-f.y, f.x);
                ball.drive(terrain, f * drive.y + right * drive.x, fast, dt);
            }
        }
    }

    /// Advances the clock and moves the colliders unless paused (N steps
    /// once while paused): the step's length and whether it is paused.
    fn advance(&mut self, dt: f32) -> Result<(f32, bool)> {
        if self.paused && !self.step_once {
            return Ok((dt, true));
        }
        self.step_once = false;
        let dt = dt * self.time_scale;
        self.time += dt;
        self.world.move_scene_colliders(self.time)?;
        if let Some((id, ball)) = &self.ball {
            let t = ball.transform(self.world.scene.rest_terrain());
            self.world.layer.set_rigid_transform(*id, t)?;
        }
        Ok((dt, false))
    }

    /// Runs egui for the HUD (nothing when hidden).
    fn hud_overlay(&mut self) -> Overlay {
        let raw = self.egui_state.take_egui_input(&self.surface.window);
        let hud = Hud {
            record: &self.history.last,
            tiles: self.options.debug_tiles,
            wireframe: self.options.wireframe,
            lighting: self.options.lighting_view,
            message: &self.message,
            scripted: self.scripted,
            brush: self.brush.tool.name(),
            query: self.query_line(),
        };
        let show = self.show_hud;
        let out = self.egui.run_pass(raw, |ctx| {
            if show {
                hud::show(ctx, &hud);
            }
        });
        self.egui_state
            .handle_platform_output(&self.surface.window, out.platform_output);
        Overlay {
            jobs: self.egui.tessellate(out.shapes, out.pixels_per_point),
            textures: out.textures_delta,
            pixels_per_point: out.pixels_per_point,
        }
    }

    /// Completes the latest record with the viewer's own state.
    fn fill_record(&mut self) {
        let r = &mut self.history.last;
        r.time = self.time;
        r.collisions = self.world.layer.simulation().is_some();
        r.msaa = self.config.renderer.msaa;
        r.alpha_to_coverage = self.config.uses_alpha_to_coverage();
        r.present_mode = format!("{:?}", self.surface.present_mode());
        r.paused = self.paused;
        r.time_scale = self.time_scale;
        let (w, h) = self.surface.size();
        r.window = [w, h];
        r.frame_size = [self.config.renderer.width, self.config.renderer.height];
        r.ball = self
            .ball
            .as_ref()
            .map(|(_, b)| b.centre(&self.world.scene.terrain).to_array());
    }
}

/// Adds the driven collider (`--collider`'s mesh, else a ball) where the
/// camera looks, so it is in view from the first frame.
fn add_driven(world: &mut World, args: &ViewArgs, fly: &FlyCamera) -> Result<(ColliderId, Ball)> {
    use sward::base::collider::ColliderMesh;
    let mesh = match &args.collider {
        Some(path) => ColliderMesh::from_obj(path)?,
        None => ColliderMesh::sphere(args.ball_radius, 16)?,
    };
    let rest = -mesh.positions.iter().map(|p| p.y).fold(f32::INFINITY, f32::min);
    let id = world.layer.add_collider(mesh)?;
    let (o, d) = fly.ray(Vec2::ZERO, 1.0);
    let terrain = &world.scene.terrain;
    let start = ray_terrain(terrain, o, d, 60.0)
        .map(|p| Vec2::new(p.x, p.z))
        .unwrap_or(Vec2::new(fly.eye.x, fly.eye.z) + fly.ground_forward() * 6.0);
    let ball = match &args.collider {
        Some(_) => Ball::sliding(terrain, start, rest),
        None => Ball::new(terrain, start, args.ball_radius),
    };
    Ok((id, ball))
}

/// Tells where the driven collider is and how to move it.
fn announce_driven(ball: &Ball, world: &World, args: &ViewArgs) {
    let c = ball.centre(&world.scene.terrain);
    match &args.collider {
        Some(path) => println!(
            "driven mesh: {} at {:.1}, {:.1} (arrow keys slide it, left drag places it)",
            path.display(),
            c.x,
            c.z
        ),
        None => println!(
            "driven ball: radius {} m at {:.1}, {:.1} (arrow keys roll it, left drag places it)",
            ball.radius, c.x, c.z
        ),
    }
}

/// The sample counts the MSAA key cycles through: those the adapter
/// supports (1 and 4 if it cannot say).
fn msaa_choices(ctx: &GpuContext) -> Vec<u32> {
    let supported = sward::render::targets::supported_sample_counts(ctx).unwrap_or(vec![1, 4]);
    [1, 2, 4, 8].into_iter().filter(|n| supported.contains(n)).collect()
}

/// The HUD's egui context, with its fonts, and the window input it reads.
fn hud_input(ctx: &GpuContext, surface: &Surface) -> (egui::Context, egui_winit::State) {
    let egui = egui::Context::default();
    hud::install_fonts(&egui);
    let state = egui_winit::State::new(
        egui.clone(),
        egui::ViewportId::ROOT,
        &surface.window,
        Some(surface.window.scale_factor() as f32),
        None,
        Some(ctx.device.limits().max_texture_dimension_2d as usize),
    );
    (egui, state)
}
