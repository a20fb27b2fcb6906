//! `sward view`: the grass layer in a window, live. A fly camera, a ball the
//! user rolls through the grass, the debug views and a HUD; or, with
//! `--script`, the same driven by a text file at a fixed time step, for
//! tests and timing.

mod app;
mod ball;
mod blit;
mod camera;
mod hud;
mod input;
mod script;
mod stats;
mod surface;
mod viewer;

use anyhow::{Context, Result};
use std::path::PathBuf;

/// The `--help` text after the options: the keys and the script commands.
pub fn help() -> String {
    format!(
        "Keys:\n{}\n\nScript commands (--script FILE, one per line, # comments):\n{}",
        input::KEY_LIST,
        script::SUMMARY
    )
}

/// Options of `sward view`.
#[derive(clap::Args)]
pub struct ViewArgs {
    #[command(flatten)]
    pub scene: crate::setup::SceneArgs,
    /// Input script (one command per line, see README): runs at 1/60 s per
    /// frame and exits 0 at `quit` or its end.
    #[arg(long)]
    pub script: Option<PathBuf>,
    /// No user-driven ball (arrow keys, left drag and the script's `drag` do nothing).
    #[arg(long)]
    pub no_driven_collider: bool,
    /// Leave the scene's scripted colliders out (the driven ball stays).
    #[arg(long)]
    pub no_colliders: bool,
    /// Radius of the driven ball, metres.
    #[arg(long, default_value_t = 0.6)]
    pub ball_radius: f32,
    /// Drive this mesh (a Wavefront OBJ; several closed parts may touch)
    /// instead of the ball: it slides upright, its lowest vertex on the ground.
    #[arg(long, value_name = "FILE.obj")]
    pub collider: Option<PathBuf>,
    /// Start with vsync off (V toggles it).
    #[arg(long)]
    pub no_vsync: bool,
    /// Fly the camera along the scene's flight path at this speed (m/s), as `render --fly` (the keys no longer steer it).
    #[arg(long, conflicts_with = "camera")]
    pub fly: Option<f32>,
}

/// Runs the viewer until Esc, the window closes or the script ends.
pub fn view(args: ViewArgs) -> Result<()> {
    if let Some(v) = args.fly {
        if !(v.is_finite() && v > 0.0 && v <= 10_000.0) {
            anyhow::bail!("--fly {v} must be a speed in m/s in (0, 10000]");
        }
    }
    if !(args.ball_radius.is_finite() && args.ball_radius > 0.05 && args.ball_radius < 20.0) {
        anyhow::bail!("--ball-radius {} must be between 0.05 and 20 m", args.ball_radius);
    }
    // Load the driven mesh and parse the script before opening anything,
    // so a bad file fails at once.
    if let Some(path) = &args.collider {
        sward::base::collider::ColliderMesh::from_obj(path)?;
    }
    let script = args.script.as_deref().map(script::Script::load).transpose()?;
    let event_loop = winit::event_loop::EventLoop::new()
        .context("opening the window system (no display? set DISPLAY or WAYLAND_DISPLAY, or run under Xvfb)")?;
    event_loop.set_control_flow(winit::event_loop::ControlFlow::Poll);
    let mut app = app::App::new(args, script);
    event_loop
        .run_app(&mut app)
        .context("running the window's event loop")?;
    app.finish()
}
