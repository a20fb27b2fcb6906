//! Scene files (TOML): terrain, layout maps, grass, wind, lighting, the
//! collision system, scripted colliders, static meshes and cameras. Unknown
//! fields and bad values are errors naming the file, the line and the field.
//! Relative paths inside a file are relative to the file's folder.

use crate::scene::motion::{Motion, ScriptedCollider, Shape};
use crate::scene::{CameraPreset, Lighting, Scene, StaticMesh};
use crate::sim::collider::{ColliderMesh, RigidTransform};
use crate::{Camera, Error, FieldConfig, LayoutMaps, Result, SimConfig, Terrain, Wind};
use glam::{Quat, Vec2, Vec3};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The default scene's file, embedded in the library.
pub const DEFAULT_SCENE: &str = include_str!("../../../../scenes/default.toml");

/// A parsed scene file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// Ground.
    pub terrain: TerrainSection,
    /// Extent, direction and messiness maps.
    #[serde(default)]
    pub maps: MapsSection,
    /// Generation.
    #[serde(default)]
    pub grass: GrassSection,
    /// Wind.
    #[serde(default)]
    pub wind: WindSection,
    /// Sun and sky.
    #[serde(default)]
    pub lighting: LightingSection,
    /// Collision system.
    #[serde(default)]
    pub simulation: SimulationSection,
    /// Scripted colliders.
    #[serde(default, rename = "collider")]
    pub colliders: Vec<ColliderSection>,
    /// Static meshes.
    #[serde(default, rename = "static")]
    pub statics: Vec<StaticSection>,
    /// Camera presets (the first is the default).
    #[serde(default, rename = "camera")]
    pub cameras: Vec<CameraSection>,
}

/// `[terrain]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TerrainSection {
    /// Edge of the square terrain, metres.
    pub size: f32,
    /// Amplitude of the procedural hills, metres.
    #[serde(default = "default_hills")]
    pub hills: f32,
    /// Seed of the procedural hills and maps.
    #[serde(default = "one")]
    pub seed: u32,
    /// Heightfield PNG instead of the hills.
    pub heightfield: Option<PathBuf>,
    /// Height of a white heightfield pixel, metres.
    #[serde(default = "default_height_scale")]
    pub height_scale: f32,
}

/// `[maps]`: PNG paths; a missing one is procedural.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapsSection {
    /// Extent (grayscale).
    pub extent: Option<PathBuf>,
    /// Direction (RGB).
    pub direction: Option<PathBuf>,
    /// Messiness (grayscale).
    pub messiness: Option<PathBuf>,
    /// Uniform maps instead of the procedural meadow: extent, messiness.
    pub uniform: Option<[f32; 2]>,
}

/// `[grass]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GrassSection {
    /// Clumps per m² at full extent.
    #[serde(default = "default_density")]
    pub density: f32,
    /// Seed of the clumps.
    #[serde(default = "one")]
    pub seed: u32,
    /// Mean clump width and height, metres.
    #[serde(default = "default_clump_size")]
    pub clump_size: [f32; 2],
    /// Tile edge, metres.
    #[serde(default = "default_tile")]
    pub tile_size: f32,
    /// Clump images (RGBA PNGs); empty = procedural.
    #[serde(default)]
    pub textures: Vec<PathBuf>,
}

impl Default for GrassSection {
    fn default() -> Self {
        Self {
            density: default_density(),
            seed: 1,
            clump_size: default_clump_size(),
            tile_size: default_tile(),
            textures: Vec::new(),
        }
    }
}

/// `[wind]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WindSection {
    /// Direction (x, z).
    #[serde(default = "default_wind_dir")]
    pub direction: [f32; 2],
    /// Strength.
    #[serde(default = "default_wind_strength")]
    pub strength: f32,
}

impl Default for WindSection {
    fn default() -> Self {
        Self {
            direction: default_wind_dir(),
            strength: default_wind_strength(),
        }
    }
}

/// `[lighting]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LightingSection {
    /// Direction toward the sun.
    pub sun_direction: Option<[f32; 3]>,
    /// Sun radiance (linear RGB).
    pub sun_color: Option<[f32; 3]>,
    /// Sky at the zenith.
    pub sky_zenith: Option<[f32; 3]>,
    /// Sky at the horizon.
    pub sky_horizon: Option<[f32; 3]>,
    /// Environment map (.hdr or .png) for the irradiance volume.
    pub environment: Option<PathBuf>,
}

/// `[simulation]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationSection {
    /// Seconds from the last contact to full recovery.
    pub recover_time: Option<f32>,
    /// Slot pool capacity.
    pub pool: Option<u32>,
}

/// `[[collider]]`: a shape moved along ground keyframes.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ColliderSection {
    /// Name.
    #[serde(default)]
    pub name: String,
    /// `sphere`, `box`, `capsule` or `torus`.
    pub shape: String,
    /// Sphere, capsule radius; torus ring radius.
    pub radius: Option<f32>,
    /// Box half extents.
    pub half: Option<[f32; 3]>,
    /// Capsule half length; torus tube radius.
    pub length: Option<f32>,
    /// `roll` or `slide`.
    #[serde(default = "default_motion")]
    pub motion: String,
    /// Keyframes `[time s, x, z]`.
    pub path: Vec<[f32; 3]>,
    /// Height over the resting height.
    #[serde(default)]
    pub lift: f32,
}

/// `[[static]]`: a static mesh (occluder of the lighting).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StaticSection {
    /// `box`, `sphere`, `rock` or `obj`.
    pub shape: String,
    /// Box half extents.
    pub half: Option<[f32; 3]>,
    /// Sphere or rock radius.
    pub radius: Option<f32>,
    /// Rock: scale per axis.
    pub squash: Option<[f32; 3]>,
    /// Rock: noise seed.
    #[serde(default = "one")]
    pub seed: u32,
    /// OBJ file.
    pub mesh: Option<PathBuf>,
    /// Ground position (x, z).
    pub position: [f32; 2],
    /// Height of the origin above the terrain (negative sinks it).
    #[serde(default)]
    pub lift: f32,
    /// Rotation about y, degrees.
    #[serde(default)]
    pub yaw: f32,
}

/// `[[camera]]`: eye and target as `[x, height above the terrain, z]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSection {
    /// Name for `--camera`.
    pub name: String,
    /// Eye.
    pub eye: [f32; 3],
    /// Point looked at.
    pub target: [f32; 3],
    /// Vertical field of view, degrees.
    #[serde(default = "default_fov")]
    pub fov: f32,
}

fn one() -> u32 {
    1
}
fn default_hills() -> f32 {
    3.0
}
fn default_height_scale() -> f32 {
    6.0
}
fn default_density() -> f32 {
    FieldConfig::default().density
}
fn default_clump_size() -> [f32; 2] {
    FieldConfig::default().clump_size.to_array()
}
fn default_tile() -> f32 {
    FieldConfig::default().tile_size
}
fn default_wind_dir() -> [f32; 2] {
    Wind::default().direction.to_array()
}
fn default_wind_strength() -> f32 {
    Wind::default().strength
}
fn default_motion() -> String {
    "roll".into()
}
fn default_fov() -> f32 {
    50.0
}

/// A scene with the settings its file gives for generation and simulation.
#[derive(Debug)]
pub struct LoadedScene {
    /// The scene.
    pub scene: Scene,
    /// Generation settings.
    pub field: FieldConfig,
    /// Collision settings.
    pub sim: SimConfig,
    /// Clump images given by the file (empty: procedural).
    pub textures: Vec<PathBuf>,
    /// Environment map given by the file.
    pub environment: Option<PathBuf>,
}

/// Loads a scene file.
pub fn load(path: &Path) -> Result<LoadedScene> {
    load_with(path, &Overrides::default())
}

/// Loads a scene file with overrides.
pub fn load_with(path: &Path, overrides: &Overrides) -> Result<LoadedScene> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse(
        &text,
        &path.display().to_string(),
        path.parent().unwrap_or(Path::new(".")),
        overrides,
    )
}

/// The embedded default scene.
pub fn default_scene() -> Result<LoadedScene> {
    parse(
        DEFAULT_SCENE,
        "<embedded default scene>",
        Path::new("."),
        &Overrides::default(),
    )
}

/// Values that replace the file's (for the CLI and benchmarks).
#[derive(Clone, Copy, Debug, Default)]
pub struct Overrides {
    /// Terrain edge, metres.
    pub terrain_size: Option<f32>,
    /// Seed of the terrain, the maps and the clumps.
    pub seed: Option<u32>,
}

/// Parses scene text; `name` appears in errors, `base` resolves relative paths.
pub fn parse(text: &str, name: &str, base: &Path, overrides: &Overrides) -> Result<LoadedScene> {
    let bad = |message: String| Error::SceneFile {
        path: name.to_string(),
        message,
    };
    let mut file: SceneFile = toml::from_str(text).map_err(|e| bad(e.to_string()))?;
    if let Some(size) = overrides.terrain_size {
        if !(size.is_finite() && (8.0..=8192.0).contains(&size)) {
            return Err(Error::invalid("terrain size", format!("{size} m (8..=8192)")));
        }
        file.terrain.size = size;
    }
    if let Some(seed) = overrides.seed {
        file.terrain.seed = seed;
        file.grass.seed = seed;
    }
    build(file, base).map_err(|e| match e {
        Error::InvalidParameter { name: field, reason } => bad(format!("{field}: {reason}")),
        other => other,
    })
}

fn finite(name: &'static str, v: &[f32]) -> Result<()> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(Error::invalid(name, format!("{v:?} must be finite")))
    }
}

fn build(f: SceneFile, base: &Path) -> Result<LoadedScene> {
    let rel = |p: &Path| if p.is_absolute() { p.to_path_buf() } else { base.join(p) };
    let t = &f.terrain;
    if !(t.size.is_finite() && (8.0..=8192.0).contains(&t.size)) {
        return Err(Error::invalid("terrain.size", format!("{} m (8..=8192)", t.size)));
    }
    let size = Vec2::splat(t.size);
    let terrain = match &t.heightfield {
        Some(p) => Terrain::from_png(&rel(p), size, t.height_scale)?,
        None => {
            finite("terrain.hills", &[t.hills])?;
            let res = ((t.size * 2.0) as u32 + 1).clamp(2, 4097);
            Terrain::rolling_hills(size, t.hills, res, t.seed)?
        }
    };
    let procedural = match f.maps.uniform {
        Some([e, m]) => {
            finite("maps.uniform", &[e, m])?;
            LayoutMaps::uniform((64, 64), e, Vec3::Y, m)
        }
        None => LayoutMaps::procedural_default((t.size * 4.0).clamp(16.0, 4096.0) as u32, t.seed),
    };
    let m = &f.maps;
    let maps = LayoutMaps::from_pngs(
        m.extent.as_deref().map(rel).as_deref(),
        m.direction.as_deref().map(rel).as_deref(),
        m.messiness.as_deref().map(rel).as_deref(),
        &procedural,
    )?;

    let mut lighting = Lighting::default();
    let l = &f.lighting;
    let v3 = |name: &'static str, v: Option<[f32; 3]>, dflt: Vec3| -> Result<Vec3> {
        match v {
            Some(a) => {
                finite(name, &a)?;
                Ok(Vec3::from(a))
            }
            None => Ok(dflt),
        }
    };
    lighting.sun_direction =
        v3("lighting.sun_direction", l.sun_direction, lighting.sun_direction)?.normalize_or(Vec3::Y);
    lighting.sun_color = v3("lighting.sun_color", l.sun_color, lighting.sun_color)?;
    lighting.sky_zenith = v3("lighting.sky_zenith", l.sky_zenith, lighting.sky_zenith)?;
    lighting.sky_horizon = v3("lighting.sky_horizon", l.sky_horizon, lighting.sky_horizon)?;

    let wind = Wind {
        direction: Vec2::from(f.wind.direction),
        strength: f.wind.strength,
    };
    wind.validate()?;

    let at = |p: [f32; 3]| Vec3::new(p[0], terrain.height(Vec2::new(p[0], p[2])) + p[1], p[2]);
    let mut cameras = Vec::new();
    for c in &f.cameras {
        finite("camera.eye", &c.eye)?;
        finite("camera.target", &c.target)?;
        let mut cam = Camera::look_at(at(c.eye), at(c.target));
        cam.fov_y = c.fov.to_radians();
        cam.far = (t.size * 3.0).max(400.0);
        cam.validate().map_err(|_| {
            Error::invalid(
                "camera",
                format!("{:?}: eye and target must differ, fov in (0, 180)", c.name),
            )
        })?;
        cameras.push(CameraPreset {
            name: Box::leak(c.name.clone().into_boxed_str()),
            description: "from the scene file",
            camera: cam,
        });
    }
    if cameras.is_empty() {
        let c = terrain.origin + terrain.size * 0.5;
        cameras.push(CameraPreset {
            name: "overview",
            description: "high above a corner",
            camera: Camera::look_at(
                at([c.x - t.size * 0.6, t.size * 0.4, c.y + t.size * 0.6]),
                at([c.x, 0.0, c.y]),
            ),
        });
    }

    let colliders = f.colliders.iter().map(collider).collect::<Result<Vec<_>>>()?;
    let statics = f
        .statics
        .iter()
        .map(|s| static_mesh(s, &terrain, &rel))
        .collect::<Result<Vec<_>>>()?;

    let field = FieldConfig {
        density: f.grass.density,
        tile_size: f.grass.tile_size,
        clump_size: Vec2::from(f.grass.clump_size),
        seed: f.grass.seed,
        ..Default::default()
    };
    field.validate()?;
    let mut sim = SimConfig::default();
    if let Some(r) = f.simulation.recover_time {
        sim.recover_duration = r;
    }
    if let Some(p) = f.simulation.pool {
        sim.pool_capacity = p;
    }
    sim.validate()?;
    let mut scene = Scene {
        terrain,
        maps,
        wind,
        lighting,
        cameras,
        colliders,
        statics,
    };
    scene.clear_extent_under_statics();
    Ok(LoadedScene {
        scene,
        field,
        sim,
        textures: f.grass.textures.iter().map(|p| rel(p)).collect(),
        environment: f.lighting.environment.as_deref().map(rel),
    })
}

fn dim(name: &'static str, v: Option<f32>) -> Result<f32> {
    match v {
        Some(x) if x.is_finite() && x > 0.0 => Ok(x),
        Some(x) => Err(Error::invalid(name, format!("{x} must be finite and > 0"))),
        None => Err(Error::invalid(name, "missing".to_string())),
    }
}

fn collider(c: &ColliderSection) -> Result<ScriptedCollider> {
    let shape = match c.shape.as_str() {
        "sphere" => Shape::Sphere {
            radius: dim("collider.radius", c.radius)?,
        },
        "box" => {
            let h = c
                .half
                .ok_or_else(|| Error::invalid("collider.half", "missing for a box"))?;
            finite("collider.half", &h)?;
            Shape::Box { half: Vec3::from(h) }
        }
        "capsule" => Shape::Capsule {
            radius: dim("collider.radius", c.radius)?,
            half_length: dim("collider.length", c.length)?,
        },
        "torus" => Shape::Torus {
            major: dim("collider.radius", c.radius)?,
            minor: dim("collider.length", c.length)?,
        },
        other => {
            return Err(Error::invalid(
                "collider.shape",
                format!("{other:?} (sphere, box, capsule or torus)"),
            ))
        }
    };
    shape.mesh()?;
    let motion = match c.motion.as_str() {
        "roll" => Motion::Roll,
        "slide" => Motion::Slide,
        other => return Err(Error::invalid("collider.motion", format!("{other:?} (roll or slide)"))),
    };
    if c.path.is_empty() {
        return Err(Error::invalid(
            "collider.path",
            "needs at least one keyframe [time, x, z]",
        ));
    }
    for k in &c.path {
        finite("collider.path", k)?;
    }
    if c.path.windows(2).any(|w| w[1][0] <= w[0][0]) {
        return Err(Error::invalid("collider.path", "keyframe times must increase"));
    }
    finite("collider.lift", &[c.lift])?;
    Ok(ScriptedCollider {
        name: Box::leak(
            if c.name.is_empty() {
                c.shape.clone()
            } else {
                c.name.clone()
            }
            .into_boxed_str(),
        ),
        shape,
        motion,
        keys: c.path.iter().map(|k| (k[0], Vec2::new(k[1], k[2]))).collect(),
        lift: c.lift,
    })
}

fn static_mesh(s: &StaticSection, terrain: &Terrain, rel: &dyn Fn(&Path) -> PathBuf) -> Result<StaticMesh> {
    let mesh = match s.shape.as_str() {
        "box" => {
            let h = s
                .half
                .ok_or_else(|| Error::invalid("static.half", "missing for a box"))?;
            finite("static.half", &h)?;
            ColliderMesh::cuboid(Vec3::from(h))?
        }
        "sphere" => ColliderMesh::sphere(dim("static.radius", s.radius)?, 12)?,
        "rock" => {
            let q = s.squash.unwrap_or([1.0; 3]);
            finite("static.squash", &q)?;
            crate::scene::rock_mesh(s.seed, dim("static.radius", s.radius)?, Vec3::from(q))?
        }
        "obj" => ColliderMesh::from_obj(&rel(s
            .mesh
            .as_deref()
            .ok_or_else(|| Error::invalid("static.mesh", "missing for an obj"))?))?,
        other => {
            return Err(Error::invalid(
                "static.shape",
                format!("{other:?} (box, sphere, rock or obj)"),
            ))
        }
    };
    finite("static.position", &s.position)?;
    finite("static.lift", &[s.lift, s.yaw])?;
    let p = Vec2::from(s.position);
    Ok(StaticMesh {
        name: "static",
        mesh,
        transform: RigidTransform {
            rotation: Quat::from_rotation_y(s.yaw.to_radians()),
            translation: Vec3::new(p.x, terrain.height(p) + s.lift, p.y),
            scale: 1.0,
        },
    })
}
