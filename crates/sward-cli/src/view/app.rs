//! The winit event loop: opens the viewer when the application resumes,
//! routes window events to egui, the camera, the ball and the keys, plays
//! the script between frames, and keeps the first error to return it.

use super::input::Key;
use super::script::{Next, Runner, Script};
use super::viewer::Viewer;
use super::ViewArgs;
use anyhow::{Context, Result};
use glam::Vec2;
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::ActiveEventLoop;
use winit::keyboard::PhysicalKey;
use winit::window::WindowId;

/// The application: options, script, the open viewer, the first error.
pub struct App {
    args: ViewArgs,
    runner: Option<Runner>,
    viewer: Option<Viewer>,
    error: Option<anyhow::Error>,
    cursor: Option<Vec2>,
    looking: bool,
    dragging: bool,
}

impl App {
    /// An application that opens its window on the first `resumed`.
    pub fn new(args: ViewArgs, script: Option<Script>) -> Self {
        Self {
            args,
            runner: script.map(Runner::new),
            viewer: None,
            error: None,
            cursor: None,
            looking: false,
            dragging: false,
        }
    }

    /// The run's outcome once the event loop has returned.
    pub fn finish(self) -> Result<()> {
        match self.error {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    fn fail(&mut self, event_loop: &ActiveEventLoop, e: anyhow::Error) {
        if self.error.is_none() {
            self.error = Some(e);
        }
        event_loop.exit();
    }

    /// One frame: the script's commands first (with a script), then render.
    fn redraw(&mut self) -> Result<bool> {
        let Some(v) = self.viewer.as_mut() else {
            return Ok(true);
        };
        if v.quit {
            return Ok(false);
        }
        if let Some(runner) = self.runner.as_mut() {
            let (commands, render) = match runner.advance() {
                Next::Frame(c) => (c, true),
                Next::End(c) => (c, false),
            };
            for (line, cmd) in &commands {
                v.command(cmd).with_context(|| runner.locate(*line))?;
                if v.quit {
                    return Ok(false);
                }
            }
            if !render {
                v.quit = true;
                return Ok(false);
            }
        }
        v.frame()?;
        Ok(!v.quit)
    }

    fn on_event(&mut self, event: &WindowEvent) -> Result<()> {
        let Some(v) = self.viewer.as_mut() else {
            return Ok(());
        };
        let egui_took = v.egui_state.on_window_event(&v.surface.window, event).consumed;
        if let WindowEvent::Resized(size) = event {
            return v.resize(size.width, size.height);
        }
        if self.runner.is_some() {
            // A script's run must not depend on stray input or focus changes.
            return Ok(());
        }
        match event {
            WindowEvent::Focused(false) => {
                v.held.clear();
                self.looking = false;
                self.dragging = false;
            }
            WindowEvent::KeyboardInput { event: k, .. } => {
                let PhysicalKey::Code(code) = k.physical_key else {
                    return Ok(());
                };
                let Some(key) = Key::from_code(code) else {
                    return Ok(());
                };
                let down = k.state == ElementState::Pressed;
                if key.is_held() {
                    v.held.set(key, down);
                } else if down && !k.repeat && !egui_took {
                    v.action(key)?;
                }
            }
            WindowEvent::MouseInput { state, button, .. } => {
                let down = *state == ElementState::Pressed;
                let free = !egui_took && !v.egui.egui_wants_pointer_input();
                match button {
                    MouseButton::Right => self.looking = down && free,
                    MouseButton::Left => {
                        self.dragging = down && free;
                        if let (true, Some(p)) = (self.dragging, self.cursor) {
                            v.drag_to_pixel(p)?;
                        }
                        if !down {
                            v.end_stroke();
                        }
                    }
                    _ => {}
                }
            }
            WindowEvent::CursorMoved { position, .. } => {
                let p = Vec2::new(position.x as f32, position.y as f32);
                if let Some(last) = self.cursor {
                    if self.looking {
                        let d = p - last;
                        v.fly.look(d.x, d.y);
                    }
                }
                if self.dragging {
                    v.drag_to_pixel(p)?;
                }
                self.cursor = Some(p);
                v.hover(self.cursor);
            }
            WindowEvent::CursorLeft { .. } => {
                self.cursor = None;
                v.hover(None);
            }
            WindowEvent::MouseWheel { delta, .. } if !egui_took => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => *y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                v.fly.scroll(lines);
            }
            _ => {}
        }
        Ok(())
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.viewer.is_some() || self.error.is_some() {
            return;
        }
        match Viewer::open(event_loop, &self.args, self.runner.is_some()) {
            Ok(v) => {
                v.surface.window.request_redraw();
                self.viewer = Some(v);
            }
            Err(e) => self.fail(event_loop, e),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let result = match event {
            WindowEvent::CloseRequested => {
                event_loop.exit();
                Ok(())
            }
            WindowEvent::RedrawRequested => match self.redraw() {
                Ok(true) => Ok(()),
                Ok(false) => {
                    event_loop.exit();
                    Ok(())
                }
                Err(e) => Err(e),
            },
            other => self.on_event(&other),
        };
        if let Err(e) = result {
            self.fail(event_loop, e);
        } else if self.viewer.as_ref().is_some_and(|v| v.quit) {
            event_loop.exit();
        }
    }

    fn about_to_wait(&mut self, _event_loop: &ActiveEventLoop) {
        if let Some(v) = &self.viewer {
            v.surface.window.request_redraw();
        }
    }
}
