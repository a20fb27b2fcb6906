//! Scene data: terrain, layout maps, wind, sun and sky, cameras.

mod cap_sums;
pub mod edits;
pub mod file;
mod gltf_ground;
pub mod ground_mesh;
pub mod herd;
pub mod image_io;
pub mod keep_out;
pub mod look;
pub mod maps;
pub mod motion;
pub mod noise;
pub(crate) mod terrain;

pub use crate::base::camera::{Camera, Frustum};
pub use look::Look;
pub use maps::LayoutMaps;
pub use terrain::{MeshChunk, PatchMesh, Terrain, CHUNK_QUADS};

use crate::base::wind::Wind;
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
    /// Where the sky is for the lighting bake (§6.1).
    pub sky: Sky,
}

/// Where the sky of the lighting bake (§6.1) lies. It sets each voxel's
/// "up": the hemisphere its ambient occlusion is weighted over, and how the
/// environment is turned so that its zenith is overhead.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Sky {
    /// Above the scene: up is world up everywhere, and the heightfield is a
    /// ground that goes on past its edges.
    #[default]
    Above,
    /// Around a ground mesh (a planet): a point's up points away from
    /// `centre`, and the heightfield is no occluder (the mesh and the
    /// statics are). A voxel inside the ground mesh takes the lighting just
    /// outside its outermost surface along that up.
    Around {
        /// The centre the sky surrounds (a planet's centre).
        centre: Vec3,
    },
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
            sky: Sky::Above,
        }
    }
}

/// A named camera of a scene.
#[derive(Clone, Debug)]
pub struct CameraPreset {
    /// Name used by `--camera`.
    pub name: String,
    /// What it shows.
    pub description: String,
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
    /// Ground colours and colour variety.
    pub look: Look,
    /// Camera presets, the first is the default.
    pub cameras: Vec<CameraPreset>,
    /// Colliders moving on scripted paths.
    pub colliders: Vec<motion::ScriptedCollider>,
    /// Static meshes (rocks, walls): drawn, occluders of the lighting bake,
    /// and keep-out volumes of the grass.
    pub statics: Vec<StaticMesh>,
    /// More volumes no grass grows in (`[[keep_out]]`), besides the statics.
    pub keep_out: Vec<keep_out::KeepOut>,
    /// A mesh grass grows on instead of the heightfield (`[terrain] mesh`);
    /// the heightfield then stays flat under it (the lighting bake's ground),
    /// and what rests on the ground rests on [`Ground::top`].
    pub ground: Option<Ground>,
}

/// A triangle mesh the field grows on, and how the layout maps lie on it.
#[derive(Clone, Debug, PartialEq)]
pub struct Ground {
    /// The mesh, in world space.
    pub mesh: ground_mesh::GroundMesh,
    /// How the extent, direction and messiness maps are read on it.
    pub mapping: ground_mesh::LayoutMapping,
    /// Steepest surface grass grows on, degrees from +y (180: any facing,
    /// as on a planet; 90: no overhangs).
    pub max_slope: f32,
    /// Facets meeting at less than this many degrees are smoothed: their
    /// clumps stand along the interpolated normal, not the facet's
    /// ([`ground_mesh::GroundMesh::corner_normals`]; 0: flat facets). Moot
    /// for a mesh with normals of its own (a file's `vn` or `NORMAL`).
    pub smooth_angle: f32,
    /// The mesh seen from above ([`ground_mesh::GroundMesh::top_surface`]):
    /// the ground scripted colliders roll on and statics, keep-out volumes
    /// and the viewer's ball are placed on ([`Scene::rest_terrain`]; camera
    /// heights stay over the flat heightfield under the mesh). Made by
    /// [`Ground::new`]; make the ground again after changing the mesh.
    pub top: Terrain,
}

/// [`Ground::smooth_angle`] by default, degrees: a planet's or rolling
/// ground's facets are smooth, a roof's ridge and a wall's foot are not.
pub const DEFAULT_SMOOTH_ANGLE: f32 = 45.0;

/// Sample spacing of [`Ground::top`], metres.
const TOP_CELL: f32 = 0.25;

impl Ground {
    /// Grass on every face of `mesh` with room above it, the maps read
    /// from above.
    pub fn new(mesh: ground_mesh::GroundMesh) -> crate::Result<Self> {
        Ok(Self {
            top: mesh.top_surface(TOP_CELL)?,
            mesh,
            mapping: ground_mesh::LayoutMapping::WorldXz,
            max_slope: 180.0,
            smooth_angle: DEFAULT_SMOOTH_ANGLE,
        })
    }
}

/// A mesh that never moves: drawn, and an occluder of the lighting volumes.
/// Grass does not grow inside it (see [`Scene::keep_out_volumes`]).
#[derive(Clone, Debug, PartialEq)]
pub struct StaticMesh {
    /// Name, for logs.
    pub name: String,
    /// Closed triangle mesh in object space.
    pub mesh: crate::base::collider::ColliderMesh,
    /// Placement.
    pub transform: crate::base::collider::RigidTransform,
}

impl Scene {
    /// The embedded default scene (`scenes/default.toml`): 64 m x 64 m of
    /// rolling hills with a meadow crossed by a winding path and two
    /// clearings, rocks and a wall, a rolling ball and a dragged torus.
    pub fn default_scene(seed: u32) -> Self {
        Self::default_scene_sized(seed, 64.0).expect("the embedded default scene is valid")
    }

    /// The default scene with another terrain edge (the layout maps stretch
    /// with it; terrain and maps keep their sample spacing) and seed.
    pub fn default_scene_sized(seed: u32, size: f32) -> crate::Result<Self> {
        let o = file::Overrides {
            terrain_size: Some(size),
            seed: Some(seed),
            ..Default::default()
        };
        Ok(file::parse(
            file::DEFAULT_SCENE,
            "<embedded default scene>",
            std::path::Path::new("."),
            &o,
        )?
        .scene)
    }

    /// Its static meshes, and the ground mesh in chunks of about 8 m, as
    /// occluders of rays (world triangles, bounding spheres).
    pub fn occluders(&self) -> crate::base::geom::Occluders {
        let mut occ = self.static_occluders();
        if let Some(g) = &self.ground {
            g.mesh.push_chunks(&mut occ, 8.0);
        }
        occ
    }

    /// Its static meshes alone as occluders (see [`Scene::occluders`]).
    pub fn static_occluders(&self) -> crate::base::geom::Occluders {
        let mut occ = crate::base::geom::Occluders::default();
        for s in &self.statics {
            let m = s.transform.matrix();
            let first = occ.triangles.len() as u32 / 3;
            for &i in &s.mesh.indices {
                occ.triangles.push(m.transform_point3(s.mesh.positions[i as usize]));
            }
            let (c, r) = s.mesh.bounding_sphere();
            occ.spheres.push((m.transform_point3(c), r * s.transform.scale + 1e-3));
            occ.ranges.push((first, s.mesh.indices.len() as u32 / 3));
        }
        occ
    }

    /// Every volume no grass grows in: the static meshes, then
    /// [`Scene::keep_out`].
    pub fn keep_out_volumes(&self) -> crate::Result<Vec<keep_out::KeepOut>> {
        let mut v = self
            .statics
            .iter()
            .map(|s| keep_out::KeepOut::mesh(&s.name, &s.mesh, &s.transform))
            .collect::<crate::Result<Vec<_>>>()?;
        v.extend(self.keep_out.iter().cloned());
        Ok(v)
    }

    /// Sets the extent map to 0 wherever a point
    /// [`keep_out::TEST_HEIGHT`] above the terrain lies inside a keep-out
    /// volume ([`Scene::keep_out_volumes`]), so no clump grows through a
    /// rock or inside a building. Boxes and capsules are grown by
    /// [`keep_out::root_reach`] for candidate cells of `cell` metres (the
    /// field's `1 / sqrt(density)`), so no clump's root lies inside them;
    /// meshes (the statics among them) are tested at texel centres. On a
    /// ground mesh the generator leaves out what the volumes cover instead.
    pub fn apply_keep_out(&mut self, cell: f32) -> crate::Result<()> {
        if self.ground.is_some() {
            return Ok(());
        }
        let (w, h) = self.maps.resolution;
        let res = Vec2::new(w as f32, h as f32);
        let reach = keep_out::root_reach(self.terrain.size / res, Vec2::splat(cell));
        for v in self.keep_out_volumes()? {
            v.validate()?;
            let v = v.grown(reach);
            let b = v.bounds();
            let to_texel = |p: Vec2| (p - self.terrain.origin) / self.terrain.size * res - 0.5;
            let lo = to_texel(Vec2::new(b.min.x, b.min.z)).ceil().max(Vec2::ZERO).as_uvec2();
            let hi = (to_texel(Vec2::new(b.max.x, b.max.z)).floor() + 1.0)
                .min(res)
                .max(Vec2::ZERO)
                .as_uvec2();
            for j in lo.y..hi.y {
                for i in lo.x..hi.x {
                    let uv = (Vec2::new(i as f32, j as f32) + 0.5) / res;
                    let p = self.terrain.origin + uv * self.terrain.size;
                    let q = Vec3::new(p.x, self.terrain.height(p) + keep_out::TEST_HEIGHT, p.y);
                    if v.contains(q) {
                        self.maps.extent[(j * w + i) as usize] = 0;
                    }
                }
            }
        }
        Ok(())
    }

    /// Adds `n` balls rolling on seeded straight paths across the middle of
    /// the terrain (for crowds and benchmarks).
    pub fn add_rolling_balls(&mut self, n: u32, seed: u32, duration: f32) {
        use crate::base::rng::{pcg, rand01};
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
                name: "extra ball".into(),
                // One mesh at scales 0.7-1.6 (radius 0.35-0.8 m): all the
                // balls share one distance cube map.
                shape: motion::Shape::Sphere { radius: 0.5 },
                motion: motion::Motion::Roll,
                keys: vec![(0.0, a), (duration, a + dir * speed * duration)],
                lift: 0.0,
                scale: 0.7 + 0.9 * r(),
            });
        }
    }

    /// Distinct collider shapes (equal shapes at any scale share one
    /// distance cube map in the simulation): the least
    /// [`crate::SimConfig::max_shapes`] that holds the scene's colliders.
    pub fn distinct_collider_shapes(&self) -> u32 {
        let mut seen: Vec<&motion::Shape> = Vec::new();
        for c in &self.colliders {
            if !seen.contains(&&c.shape) {
                seen.push(&c.shape);
            }
        }
        seen.len() as u32
    }

    /// The preset named `name`.
    pub fn camera(&self, name: &str) -> crate::Result<Camera> {
        self.cameras
            .iter()
            .find(|c| c.name == name)
            .map(|c| c.camera)
            .ok_or_else(|| {
                let names: Vec<_> = self.cameras.iter().map(|c| c.name.as_str()).collect();
                crate::Error::invalid("camera", format!("no preset {name:?}; presets: {}", names.join(", ")))
            })
    }

    /// The camera of a flight over the terrain at `speed` m/s, `t` seconds
    /// in: 3 m above the ground, looking ahead and a little down, along a
    /// gentle S-curve from one side of the terrain to the other and back
    /// (within the middle 80 %), so a streamed field keeps moving its tiles.
    pub fn flight_camera(&self, speed: f32, t: f32) -> Camera {
        let (o, size) = (self.terrain.origin, self.terrain.size);
        let span = 0.8 * size.x;
        // Out and back: a triangle wave of the distance flown.
        let d = (speed * t).rem_euclid(2.0 * span);
        let (x, heading) = if d < span { (d, 1.0) } else { (2.0 * span - d, -1.0) };
        let at = |x: f32| {
            let z = 0.5 * size.y + 0.25 * size.y * (x / span * std::f32::consts::TAU).sin();
            Vec2::new(o.x + 0.1 * size.x + x, o.y + z)
        };
        let (p, ahead) = (at(x), at(x + heading * 20.0));
        let eye = Vec3::new(p.x, self.terrain.height(p) + 3.0, p.y);
        let target = Vec3::new(ahead.x, self.terrain.height(ahead) + 1.0, ahead.y);
        Camera {
            far: 2000.0,
            ..Camera::look_at(eye, target)
        }
    }

    /// The ground things rest on: the heightfield, or over a ground mesh
    /// the mesh seen from above ([`Ground::top`]). Scripted colliders and
    /// the scene file's statics and keep-out volumes rest on it.
    pub fn rest_terrain(&self) -> &Terrain {
        self.ground.as_ref().map_or(&self.terrain, |g| &g.top)
    }

    /// Extent at a world ground position.
    pub fn extent_at(&self, p: Vec2) -> f32 {
        self.maps.extent_at((p - self.terrain.origin) / self.terrain.size)
    }
}

/// A rock: a sphere of `radius` scaled per axis by `squash` and roughened by noise.
pub fn rock_mesh(seed: u32, radius: f32, squash: Vec3) -> crate::Result<crate::base::collider::ColliderMesh> {
    use crate::base::collider::ColliderMesh;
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
}
