//! Scene data: terrain, layout maps, wind, sun and sky, cameras.

pub mod camera;
pub mod image_io;
pub mod maps;
pub mod motion;
pub mod noise;
pub mod terrain;

pub use camera::{Camera, Frustum};
pub use maps::LayoutMaps;
pub use terrain::Terrain;

use crate::sim::wind::Wind;
use glam::{Vec2, Vec3};

/// Sun and sky of the placeholder lighting.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lighting {
    /// Unit vector toward the sun.
    pub sun_direction: Vec3,
    /// Sun radiance (linear RGB).
    pub sun_color: Vec3,
    /// Sky ambient (linear RGB).
    pub ambient: Vec3,
    /// Sky colour at the zenith.
    pub sky_zenith: Vec3,
    /// Sky colour at the horizon (also the fog colour).
    pub sky_horizon: Vec3,
    /// Fog density per metre.
    pub fog_density: f32,
}

impl Default for Lighting {
    fn default() -> Self {
        Self {
            sun_direction: Vec3::new(-0.45, 0.55, 0.35).normalize(),
            sun_color: Vec3::new(0.95, 0.86, 0.68),
            ambient: Vec3::new(0.2, 0.24, 0.3),
            sky_zenith: Vec3::new(0.16, 0.32, 0.62),
            sky_horizon: Vec3::new(0.62, 0.72, 0.82),
            fog_density: 0.004,
        }
    }
}

/// A named camera of a scene.
#[derive(Clone, Debug)]
pub struct CameraPreset {
    /// Name used by `--camera`.
    pub name: &'static str,
    /// What it shows.
    pub description: &'static str,
    /// The camera.
    pub camera: Camera,
}

/// Everything the grass layer needs from the world.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The ground.
    pub terrain: Terrain,
    /// Extent, direction and messiness (§4).
    pub maps: LayoutMaps,
    /// Wind (§5).
    pub wind: Wind,
    /// Sun and sky.
    pub lighting: Lighting,
    /// Camera presets, the first is the default.
    pub cameras: Vec<CameraPreset>,
    /// Colliders moving on scripted paths.
    pub colliders: Vec<motion::ScriptedCollider>,
}

impl Scene {
    /// The embedded default scene: 64 m x 64 m of rolling hills with a
    /// meadow crossed by a winding path and two clearings.
    pub fn default_scene(seed: u32) -> Self {
        let size = Vec2::splat(64.0);
        let terrain = Terrain::rolling_hills(size, 3.0, 129, seed).expect("default terrain is valid");
        let maps = LayoutMaps::procedural_default(256, seed);
        let at = |x: f32, z: f32, lift: f32| Vec3::new(x, terrain.height(Vec2::new(x, z)) + lift, z);
        let cameras = vec![
            CameraPreset {
                name: "meadow",
                description: "eye height over the path, looking across the meadow",
                camera: Camera::look_at(at(-20.0, 14.0, 2.2), at(4.0, -2.0, 0.0)),
            },
            CameraPreset {
                name: "overview",
                description: "high above a corner, the whole field with its path and clearings",
                camera: Camera::look_at(at(-38.0, 38.0, 26.0), at(0.0, 0.0, 0.0)),
            },
            CameraPreset {
                name: "closeup",
                description: "low among the clumps at the edge of the path",
                camera: Camera::look_at(at(-8.0, 2.0, 0.7), at(-4.0, -0.5, 0.25)),
            },
            CameraPreset {
                name: "tracks",
                description: "above the colliders' paths, to see the imprint and the recovery",
                camera: Camera::look_at(at(-22.0, 14.0, 9.0), at(-9.0, 4.0, 0.0)),
            },
            CameraPreset {
                name: "top",
                description: "straight down on the centre, for the tiles and the layout maps",
                camera: Camera::look_at(Vec3::new(0.0, 70.0, 0.01), Vec3::ZERO),
            },
        ];
        Self {
            terrain,
            maps,
            wind: Wind::default(),
            lighting: Lighting::default(),
            cameras,
            colliders: default_colliders(),
        }
    }

    /// The preset named `name`.
    pub fn camera(&self, name: &str) -> crate::Result<Camera> {
        self.cameras
            .iter()
            .find(|c| c.name == name)
            .map(|c| c.camera)
            .ok_or_else(|| {
                let names: Vec<_> = self.cameras.iter().map(|c| c.name).collect();
                crate::Error::invalid("camera", format!("no preset {name:?}; presets: {}", names.join(", ")))
            })
    }

    /// Extent at a world ground position.
    pub fn extent_at(&self, p: Vec2) -> f32 {
        self.maps.extent_at((p - self.terrain.origin) / self.terrain.size)
    }
}

/// The default scene's colliders: a ball rolling across the meadow in front
/// of the `meadow` camera and a torus dragged through it on a curve.
fn default_colliders() -> Vec<motion::ScriptedCollider> {
    use motion::{Motion, ScriptedCollider, Shape};
    vec![
        ScriptedCollider {
            name: "ball",
            shape: Shape::Sphere { radius: 0.55 },
            motion: Motion::Roll,
            keys: vec![(0.0, Vec2::new(-14.5, 4.0)), (8.0, Vec2::new(-8.0, 13.5))],
            lift: -0.05,
        },
        ScriptedCollider {
            name: "torus",
            shape: Shape::Torus {
                major: 0.8,
                minor: 0.28,
            },
            motion: Motion::Slide,
            keys: vec![
                (0.0, Vec2::new(-10.5, 2.5)),
                (3.0, Vec2::new(-7.5, 5.0)),
                (6.0, Vec2::new(-8.0, 8.5)),
                (8.0, Vec2::new(-5.5, 10.5)),
            ],
            lift: 0.0,
        },
    ]
}
