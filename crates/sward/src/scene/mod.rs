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
    /// Static meshes (rocks, walls): drawn, and occluders of the lighting bake.
    pub statics: Vec<StaticMesh>,
}

/// A mesh that never moves: drawn, and an occluder of the lighting volumes.
/// Grass does not grow inside it (see [`Scene::clear_extent_under_statics`]).
#[derive(Clone, Debug, PartialEq)]
pub struct StaticMesh {
    /// Name, for logs.
    pub name: &'static str,
    /// Closed triangle mesh in object space.
    pub mesh: crate::sim::collider::ColliderMesh,
    /// Placement.
    pub transform: crate::sim::collider::RigidTransform,
}

impl Scene {
    /// The embedded default scene: 64 m x 64 m of rolling hills with a
    /// meadow crossed by a winding path and two clearings.
    pub fn default_scene(seed: u32) -> Self {
        Self::default_scene_sized(seed, 64.0).expect("the default scene is valid")
    }

    /// The default scene stretched to `size` metres square (the layout maps
    /// stretch with it; terrain and maps keep their sample spacing).
    pub fn default_scene_sized(seed: u32, size: f32) -> crate::Result<Self> {
        if !(size.is_finite() && (8.0..=8192.0).contains(&size)) {
            return Err(crate::Error::invalid("terrain size", format!("{size} m (8..=8192)")));
        }
        let res = ((size * 2.0) as u32 + 1).min(4097);
        let terrain = Terrain::rolling_hills(Vec2::splat(size), 3.0, res, seed)?;
        let maps = LayoutMaps::procedural_default((size * 4.0).min(4096.0) as u32, seed);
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
                camera: Camera::look_at(at(-18.0, 16.0, 4.5), at(-11.0, 8.0, 0.0)),
            },
            CameraPreset {
                name: "trail",
                description: "close behind the ball's path, to see clumps pushed aside and stamped down",
                camera: Camera::look_at(at(-14.5, 12.0, 1.8), at(-11.5, 8.0, 0.0)),
            },
            CameraPreset {
                name: "top",
                description: "straight down on the centre, for the tiles and the layout maps",
                camera: Camera::look_at(Vec3::new(0.0, 70.0, 0.01), Vec3::ZERO),
            },
        ];
        let statics = default_statics(&terrain)?;
        let mut scene = Self {
            terrain,
            maps,
            wind: Wind::default(),
            lighting: Lighting::default(),
            cameras,
            colliders: default_colliders(),
            statics,
        };
        scene.clear_extent_under_statics();
        Ok(scene)
    }

    /// Sets the extent map to 0 wherever a point 15 cm above the terrain
    /// lies inside a static mesh, so no clump grows through a rock.
    pub fn clear_extent_under_statics(&mut self) {
        use crate::lighting::cpu::hits_meshes;
        let occ = crate::lighting::occluders(self);
        if occ.ranges.is_empty() {
            return;
        }
        let (w, h) = self.maps.resolution;
        for j in 0..h {
            for i in 0..w {
                let uv = (Vec2::new(i as f32, j as f32) + 0.5) / Vec2::new(w as f32, h as f32);
                let p = self.terrain.origin + uv * self.terrain.size;
                let q = Vec3::new(p.x, self.terrain.height(p) + 0.15, p.y);
                // Inside a closed mesh every direction hits it; test a few.
                let inside = [Vec3::X, Vec3::NEG_X, Vec3::Z, Vec3::NEG_Z, Vec3::Y]
                    .iter()
                    .all(|&d| hits_meshes(&occ, q, d));
                if inside {
                    self.maps.extent[(j * w + i) as usize] = 0;
                }
            }
        }
    }

    /// Adds `n` balls rolling on seeded straight paths across the middle of
    /// the terrain (for crowds and benchmarks).
    pub fn add_rolling_balls(&mut self, n: u32, seed: u32, duration: f32) {
        use crate::field::generate::{pcg, rand01};
        let mut h = pcg(seed ^ 0xba11);
        let mut r = move || {
            h = pcg(h);
            rand01(h)
        };
        let half = self.terrain.size * 0.4;
        for _ in 0..n {
            let a = Vec2::new(r() * 2.0 - 1.0, r() * 2.0 - 1.0) * half;
            let dir = Vec2::from_angle(r() * std::f32::consts::TAU);
            let speed = 0.8 + 2.0 * r();
            self.colliders.push(motion::ScriptedCollider {
                name: "extra ball",
                shape: motion::Shape::Sphere {
                    radius: 0.35 + 0.45 * r(),
                },
                motion: motion::Motion::Roll,
                keys: vec![(0.0, a), (duration, a + dir * speed * duration)],
                lift: 0.0,
            });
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
            shape: Shape::Sphere { radius: 0.7 },
            motion: Motion::Roll,
            keys: vec![(0.0, Vec2::new(-17.0, 9.6)), (8.0, Vec2::new(-7.3, 8.0))],
            lift: 0.0,
        },
        ScriptedCollider {
            name: "torus",
            shape: Shape::Torus {
                major: 0.8,
                minor: 0.28,
            },
            motion: Motion::Slide,
            keys: vec![
                (0.0, Vec2::new(-13.6, 12.8)),
                (4.0, Vec2::new(-11.0, 9.5)),
                (8.0, Vec2::new(-9.7, 6.0)),
            ],
            lift: 0.0,
        },
    ]
}

/// The default scene's static meshes: three rocks and a low wall, so the
/// lighting volumes have something to occlude.
fn default_statics(terrain: &Terrain) -> crate::Result<Vec<StaticMesh>> {
    use crate::sim::collider::{ColliderMesh, RigidTransform};
    let rock = |seed: u32, radius: f32, squash: Vec3| -> crate::Result<ColliderMesh> {
        let base = ColliderMesh::sphere(radius, 10)?;
        let positions = base
            .positions
            .iter()
            .map(|p| {
                let n = noise::fbm(Vec2::new(p.x + p.y * 0.7, p.z - p.y * 0.3) * 2.2 / radius, 3, seed);
                *p * squash * (0.8 + 0.4 * n)
            })
            .collect();
        ColliderMesh::new("rock", positions, base.indices)
    };
    let place = |x: f32, z: f32, sink: f32, yaw: f32| RigidTransform {
        rotation: glam::Quat::from_rotation_y(yaw),
        translation: Vec3::new(x, terrain.height(Vec2::new(x, z)) - sink, z),
        scale: 1.0,
    };
    Ok(vec![
        StaticMesh {
            name: "rock",
            mesh: rock(11, 2.0, Vec3::new(1.2, 0.75, 1.0))?,
            transform: place(-12.5, 15.0, 0.4, 0.4),
        },
        StaticMesh {
            name: "rock",
            mesh: rock(23, 0.9, Vec3::new(1.0, 0.8, 1.3))?,
            transform: place(-8.0, 4.0, 0.2, 1.3),
        },
        StaticMesh {
            name: "rock",
            mesh: rock(37, 1.8, Vec3::new(1.3, 0.9, 0.9))?,
            transform: place(-4.0, 12.5, 0.4, 2.1),
        },
        StaticMesh {
            name: "wall",
            mesh: ColliderMesh::cuboid(Vec3::new(4.0, 1.4, 0.3))?,
            transform: place(-15.0, 4.0, 0.3, 0.5),
        },
    ])
}
