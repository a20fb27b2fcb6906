//! sward's responsive grass as a Bevy 0.20 plugin: a meadow that waves in
//! the wind, is pushed aside and stamped down by any entity with a
//! [`GrassCollider`], and recovers afterwards (Orthmann, Rezk-Salama, Kolb,
//! "GPU-based Responsive Grass").
//!
//! ```no_run
//! use bevy::prelude::*;
//! use sward_bevy::{GrassCollider, GrassField, SwardPlugin};
//!
//! App::new()
//!     .add_plugins(DefaultPlugins)
//!     .add_plugins(SwardPlugin) // after DefaultPlugins
//!     .insert_resource(GrassField::default_meadow())
//!     .add_systems(Startup, |mut commands: Commands, mut meshes: ResMut<Assets<Mesh>>| {
//!         commands.spawn((Mesh3d(meshes.add(Sphere::new(0.5))), Transform::from_xyz(0.0, 0.5, 0.0), GrassCollider));
//!     })
//!     .run();
//! ```
//!
//! The grass is drawn by every 3D camera (each culled on its own) in Bevy's
//! main pass, after the opaque meshes, with the camera's MSAA
//! (alpha-to-coverage), target format and reverse-Z depth. It is lit by the
//! first [`DirectionalLight`] and the [`GlobalAmbientLight`], in the same
//! units as Bevy's meshes (give the camera [`bevy::camera::Hdr`] so that
//! Bevy's tonemapping treats both alike).

// Bevy's queries and system parameters are long types by nature.
#![allow(clippy::type_complexity)]

mod collider;
mod edit;
mod field;
mod render;

pub use collider::{collider_mesh, GrassCollider};
pub use edit::{Edit, EditShape, GrassCommand, GrassEdits, GrassProbe, GrassQuery};
pub use field::{ground_mesh, terrain_mesh, FieldSource, GrassField, GrassScene};
pub use sward;

use bevy::prelude::*;
use std::sync::{Arc, Mutex};

/// The grass layer in a Bevy app. Add it after `DefaultPlugins`.
pub struct SwardPlugin;

/// The wind over the grass (changes apply from the next frame).
#[derive(Resource, Clone, Copy, Debug, Default)]
pub struct GrassWind(pub sward::Wind);

/// Opts a 3D camera out of drawing grass.
#[derive(Component, Clone, Copy, Debug, Default)]
pub struct NoGrass;

/// sward's statistics, one frame (or more) late, and what went wrong.
#[derive(Resource, Clone, Debug, Default)]
pub struct GrassStats {
    /// Index of the frame the statistics are of (0 = the layer's first).
    pub frame: Option<u64>,
    /// Clumps drawn, deformed, the GPU times of the passes.
    pub stats: Option<sward::FrameStats>,
    /// Why there is no grass (a field sward rejected, a device too small).
    pub error: Option<String>,
    /// Colliders the layer simulates now.
    pub colliders: usize,
    /// CPU milliseconds the plugin's render-world systems took in the last
    /// frame (preparing, recording the simulation, culling and the draws).
    pub cpu_ms: f64,
}

/// Written by the render world, read by the main world each frame.
#[derive(Resource, Clone, Default)]
struct SharedStats(Arc<Mutex<GrassStats>>);

impl Plugin for SwardPlugin {
    fn build(&self, app: &mut App) {
        let shared = SharedStats::default();
        app.init_resource::<GrassWind>()
            .init_resource::<GrassStats>()
            .insert_resource(shared.clone());
        field::build(app);
        collider::build(app);
        edit::build(app);
        app.add_systems(First, publish_stats);
        render::build(app, shared);
    }
}

fn publish_stats(shared: Res<SharedStats>, mut stats: ResMut<GrassStats>) {
    if let Ok(s) = shared.0.lock() {
        *stats = s.clone();
    }
}
