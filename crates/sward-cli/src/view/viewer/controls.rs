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
    /// Reacts to an action key.
    pub fn action(&mut self, key: Key) -> Result<()> {
        self.message = match key {
            Key::Pause => {
                self.paused = !self.paused;
                if self.paused { "paused (N steps)" } else { "running" }.to_string()
            }
            Key::Step if self.paused => {
                self.step_once = true;
                "one step".into()
            }
            Key::Step => "N steps only while paused (P)".into(),
            Key::Slower | Key::Faster => {
                let f = if key == Key::Faster { 2.0 } else { 0.5 };
                self.time_scale = (self.time_scale * f).clamp(0.125, 8.0);
                format!("time scale x{}", self.time_scale)
            }
            Key::Tiles => {
                self.options.debug_tiles = !self.options.debug_tiles;
                match self.world.layer.simulation() {
                    None => "no collision system, so no tile states".into(),
                    Some(_) => format!("tile states {}", on(self.options.debug_tiles)),
                }
            }
            Key::Wireframe => {
                self.options.wireframe = !self.options.wireframe;
                format!("refined-mesh wireframe {}", on(self.options.wireframe))
            }
            Key::Lighting => {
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
            Key::Msaa => {
                let choices = &self.msaa_choices;
                let i = choices.iter().position(|&n| n == self.config.renderer.msaa);
                match i.map(|i| choices[(i + 1) % choices.len()]).or(choices.first().copied()) {
                    None => "the adapter reports no MSAA sample counts".into(),
                    Some(next) => {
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
                }
            }
            Key::Coverage => {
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
            Key::Camera(i) => match self.world.scene.cameras.get(i as usize) {
                Some(c) => {
                    let speed = self.fly.speed;
                    self.fly = FlyCamera::from_camera(&c.camera);
                    self.fly.speed = speed;
                    format!("camera {}: {}", c.name, c.description)
                }
                None => format!("the scene has {} camera presets", self.world.scene.cameras.len()),
            },
            _ => return Ok(()),
        };
        Ok(())
    }

    fn rebuild(&mut self, config: FrameConfig) -> Result<()> {
        self.world.rebuild_renderer(&self.ctx, config)?;
        self.config = config;
        Ok(())
    }

    /// Puts the ball where the window pixel `px` points on the terrain.
    pub fn drag_to_pixel(&mut self, px: Vec2) {
        let (w, h) = self.surface.size();
        let ndc = Vec2::new(px.x / w as f32 * 2.0 - 1.0, 1.0 - px.y / h as f32 * 2.0);
        let aspect = self.config.renderer.width as f32 / self.config.renderer.height as f32;
        let (o, d) = self.fly.ray(ndc, aspect);
        let terrain = &self.world.scene.terrain;
        if let (Some((_, ball)), Some(p)) = (self.ball.as_mut(), ray_terrain(terrain, o, d, 500.0)) {
            ball.roll_to(terrain, Vec2::new(p.x, p.z));
        }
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
