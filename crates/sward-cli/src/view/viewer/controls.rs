//! What the keys, the mouse and the script commands do to the viewer.

use super::Viewer;
use crate::setup::FrameConfig;
use crate::view::ball::{ray_terrain, Ball};
use crate::view::camera::FlyCamera;
use crate::view::hud;
use crate::view::input::Key;
use crate::view::script::Command;
use anyhow::{bail, Context, Result};
use glam::Vec2;
use sward::render::LightingView;
use sward::RendererConfig;

impl Viewer {
    /// Reacts to an action key; its message shows on the HUD.
    pub fn action(&mut self, key: Key) -> Result<()> {
        self.message = match key {
            Key::Pause => self.toggle_pause(),
            Key::Step => self.step(),
            Key::Slower => self.scale_time(0.5),
            Key::Faster => self.scale_time(2.0),
            Key::Tiles => self.toggle_tiles(),
            Key::Wireframe => {
                self.options.wireframe = !self.options.wireframe;
                format!("refined-mesh wireframe {}", on(self.options.wireframe))
            }
            Key::Lighting => self.next_lighting_view(),
            Key::Msaa => self.next_msaa(),
            Key::Coverage => self.toggle_coverage(),
            Key::Vsync => {
                let vsync = self.surface.present_mode() == wgpu::PresentMode::Fifo;
                self.surface.set_vsync(&self.ctx, !vsync)?
            }
            Key::Hud => {
                self.show_hud = !self.show_hud;
                String::new()
            }
            Key::Quit => {
                self.quit = true;
                "quit".into()
            }
            Key::Camera(i) => self.camera_preset(i),
            Key::Brush => self.next_tool(),
            Key::Undo => self.undo_stroke(),
            Key::SaveEdits => self.save_edits(None),
            _ => return Ok(()),
        };
        Ok(())
    }

    fn toggle_pause(&mut self) -> String {
        self.paused = !self.paused;
        if self.paused { "paused (N steps)" } else { "running" }.to_string()
    }

    /// One step while paused; running, every frame steps anyway.
    fn step(&mut self) -> String {
        if !self.paused {
            return "N steps only while paused (P)".into();
        }
        self.step_once = true;
        "one step".into()
    }

    /// Halves or doubles the simulation speed, within 1/8 to 8 times.
    fn scale_time(&mut self, factor: f32) -> String {
        self.time_scale = (self.time_scale * factor).clamp(0.125, 8.0);
        format!("time scale x{}", self.time_scale)
    }

    /// The tile-state overlay, which only the collision system has.
    fn toggle_tiles(&mut self) -> String {
        self.options.debug_tiles = !self.options.debug_tiles;
        match self.world.layer.simulation() {
            None => "no collision system, so no tile states".into(),
            Some(_) => format!("tile states {}", on(self.options.debug_tiles)),
        }
    }

    /// Cycles shaded, light only and occlusion only; without volumes
    /// (`--lighting flat`) the last two have nothing to show, so it says so.
    fn next_lighting_view(&mut self) -> String {
        self.options.lighting_view = match self.options.lighting_view {
            LightingView::Shaded => LightingView::Light,
            LightingView::Light => LightingView::Occlusion,
            LightingView::Occlusion => LightingView::Shaded,
        };
        let flat = if self.world.volumes.is_none() {
            " (--lighting flat: no volumes)"
        } else {
            ""
        };
        format!("lighting: {}{flat}", hud::lighting_name(self.options.lighting_view))
    }

    /// The next sample count the adapter supports; the renderer is rebuilt
    /// for it, and a failure is only a message.
    fn next_msaa(&mut self) -> String {
        let choices = &self.msaa_choices;
        let i = choices.iter().position(|&n| n == self.config.renderer.msaa);
        let Some(next) = i.map(|i| choices[(i + 1) % choices.len()]).or(choices.first().copied()) else {
            return "the adapter reports no MSAA sample counts".into();
        };
        let all = format!("{choices:?}");
        self.rebuild(FrameConfig {
            renderer: RendererConfig {
                msaa: next,
                ..self.config.renderer
            },
            ..self.config
        })
        .map_or_else(
            |e| format!("MSAA {next}x failed: {e:#}"),
            |()| format!("MSAA {next}x (adapter: {all})"),
        )
    }

    /// Alpha-to-coverage against the alpha test; at 1x there is no
    /// coverage to use, so the message says the alpha test stays.
    fn toggle_coverage(&mut self) -> String {
        let mut config = self.config;
        config.layer.alpha_to_coverage = !config.layer.alpha_to_coverage;
        match (
            self.rebuild(config),
            config.layer.alpha_to_coverage,
            config.renderer.msaa,
        ) {
            (Err(e), ..) => format!("alpha-to-coverage switch failed: {e:#}"),
            (Ok(()), true, 1) => "alpha-to-coverage needs MSAA: alpha test at 1x".into(),
            (Ok(()), a, _) => format!("alpha-to-coverage {}", on(a)),
        }
    }

    /// Jumps to the scene's camera preset `i`, keeping the flying speed.
    fn camera_preset(&mut self, i: u8) -> String {
        match self.world.scene.cameras.get(i as usize) {
            Some(c) => {
                let speed = self.fly.speed;
                self.fly = FlyCamera::from_camera(&c.camera);
                self.fly.speed = speed;
                format!("camera {}: {}", c.name, c.description)
            }
            None => format!("the scene has {} camera presets", self.world.scene.cameras.len()),
        }
    }

    fn rebuild(&mut self, config: FrameConfig) -> Result<()> {
        self.world.rebuild_renderer(&self.ctx, config)?;
        self.config = config;
        Ok(())
    }

    /// The terrain point (x, z) the window pixel `px` points at.
    fn ground_at_pixel(&self, px: Vec2) -> Option<Vec2> {
        let (w, h) = self.surface.size();
        let ndc = Vec2::new(px.x / w as f32 * 2.0 - 1.0, 1.0 - px.y / h as f32 * 2.0);
        let aspect = self.config.renderer.width as f32 / self.config.renderer.height as f32;
        let (o, d) = self.fly.ray(ndc, aspect);
        // Over a ground mesh, its top surface first (a roof, a planet's top).
        let scene = &self.world.scene;
        ray_terrain(scene.rest_terrain(), o, d, 500.0)
            .or_else(|| ray_terrain(&scene.terrain, o, d, 500.0))
            .map(|p| Vec2::new(p.x, p.z))
    }

    /// The left mouse at window pixel `px` (pressed, or dragged): a dab of
    /// the brush when it is on, else the ball put where it points.
    pub fn drag_to_pixel(&mut self, px: Vec2) -> Result<()> {
        let Some(p) = self.ground_at_pixel(px) else {
            return Ok(());
        };
        if self.brushing() {
            return self.dab(p);
        }
        let terrain = &self.world.scene.terrain;
        if let Some((_, ball)) = self.ball.as_mut() {
            ball.roll_to(terrain, p);
        }
        Ok(())
    }

    /// The cursor moved to `px` (`None`: it left the window).
    pub fn hover(&mut self, px: Option<Vec2>) {
        self.cursor_ground = px.and_then(|p| self.ground_at_pixel(p));
    }

    /// Runs a script command (not `wait`, which the runner handles).
    pub fn command(&mut self, cmd: &Command) -> Result<()> {
        match cmd {
            Command::Wait(_) => {}
            Command::Hold(k) => self.held.set(*k, true),
            Command::Release(k) => self.held.set(*k, false),
            Command::Press(k) => self.action(*k)?,
            Command::Drag(x, z) => {
                let terrain = &self.world.scene.terrain;
                let p = Vec2::new(*x, *z);
                if !Ball::on_terrain(terrain, p) {
                    let hi = terrain.origin + terrain.size;
                    bail!(
                        "{x} {z} is off the terrain (x {} .. {}, z {} .. {})",
                        terrain.origin.x,
                        hi.x,
                        terrain.origin.y,
                        hi.y
                    );
                }
                if let Some((_, ball)) = self.ball.as_mut() {
                    ball.roll_to(terrain, p);
                }
            }
            Command::Look(yaw, pitch) => self.fly.turn(yaw.to_radians(), pitch.to_radians()),
            Command::Camera(name) => {
                let c = self.world.scene.camera(name)?;
                self.fly = FlyCamera::from_camera(&c);
            }
            Command::Screenshot(path) => {
                if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
                    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
                }
                self.world.renderer.save_png(&self.ctx, path)?;
                println!("screenshot -> {}", path.display());
            }
            Command::Stats(path) => {
                let json = serde_json::to_string_pretty(&self.history.last)?;
                if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
                    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
                }
                std::fs::write(path, json + "\n").with_context(|| format!("writing {}", path.display()))?;
                println!("stats -> {}", path.display());
            }
            Command::Quit => self.quit = true,
            Command::Brush(tool) => {
                let tool = super::Tool::from_name(tool).context("checked when parsed")?;
                self.message = self.set_tool(tool);
                println!("{}", self.message);
            }
            Command::Stroke(a, b) => {
                if !self.brushing() {
                    bail!("`stroke` needs a brush: put `brush mow` (or paint, erase) before it");
                }
                self.stroke(*a, *b)?;
                println!("{}", self.message);
            }
            Command::Undo => {
                self.message = self.undo_stroke();
                println!("{}", self.message);
            }
            Command::SaveEdits(dir) => {
                self.message = self.save_edits(Some(dir));
                println!("{}", self.message);
            }
            Command::Query(x, z) => {
                self.cursor_ground = Some(Vec2::new(*x, *z));
                println!("{}", self.query_line().unwrap_or_else(|| "no grass query here".into()));
            }
        }
        Ok(())
    }
}

fn on(b: bool) -> &'static str {
    if b {
        "on"
    } else {
        "off"
    }
}
