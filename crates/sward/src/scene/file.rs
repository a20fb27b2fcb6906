//! Scene files (TOML): terrain, layout maps, grass, wind, lighting, the
//! collision system, scripted colliders, static meshes and cameras. Unknown
//! fields and bad values are errors naming the file, the line and the field.
//! Relative paths inside a file are relative to the file's folder.

use crate::base::collider::{ColliderMesh, RigidTransform};
use crate::scene::edits::EditMaps;
use crate::scene::motion::{Motion, ScriptedCollider, Shape};
use crate::scene::{CameraPreset, Lighting, Scene, StaticMesh};
use crate::{Camera, Error, FieldConfig, LayoutMaps, Result, SimConfig, Terrain, Wind};
use glam::{Quat, Vec2, Vec3};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The default scene's file, embedded in the library.
pub const DEFAULT_SCENE: &str = include_str!("../../scenes/default.toml");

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
    /// Ground colours and colour variety.
    #[serde(default)]
    pub look: LookSection,
    /// Collision system.
    #[serde(default)]
    pub simulation: SimulationSection,
    /// Scripted colliders.
    #[serde(default, rename = "collider")]
    pub colliders: Vec<ColliderSection>,
    /// Herds of colliders on random walks.
    #[serde(default, rename = "herd")]
    pub herds: Vec<HerdSection>,
    /// Static meshes.
    #[serde(default, rename = "static")]
    pub statics: Vec<StaticSection>,
    /// Volumes no grass grows in.
    #[serde(default, rename = "keep_out")]
    pub keep_out: Vec<KeepOutSection>,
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
    /// Stream the grass around the camera instead of generating the whole
    /// terrain (open worlds, up to 65,536 m a side).
    #[serde(default)]
    pub stream: bool,
    /// Metres about the camera within which every tile is resident (streamed).
    #[serde(default = "default_stream_radius")]
    pub stream_radius: f32,
    /// Tile slots of the streamed pool; 0 sizes it from the radius.
    #[serde(default)]
    pub stream_slots: u32,
    /// A triangle mesh (Wavefront OBJ, glTF 2.0) the grass grows on instead of the
    /// heightfield, which then lies flat under it (at its lowest point).
    pub mesh: Option<PathBuf>,
    /// How the layout maps lie on the mesh: `"world-xz"` (from above, over
    /// its x-z bounds), `"uv"` (through its texture coordinates, clamped)
    /// or `"uv-repeat"` (through them, the maps repeating).
    #[serde(default)]
    pub mapping: MappingName,
    /// Metres per unit of the mesh file.
    #[serde(default = "one_f32")]
    pub mesh_scale: f32,
    /// Steepest face of the mesh grass grows on, degrees from up (180: any
    /// facing, as on a planet; 90: no overhangs).
    #[serde(default = "default_max_slope")]
    pub max_slope: f32,
    /// Facets of the mesh meeting at less than this many degrees are
    /// smoothed: clumps stand along the interpolated normal (0: flat). A
    /// file with normals of its own (`vn`, `NORMAL`) uses those instead.
    #[serde(default = "default_smooth_angle")]
    pub smooth_angle: f32,
}

/// `terrain.mapping`.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum MappingName {
    /// From above.
    #[default]
    WorldXz,
    /// Through the mesh's uvs.
    Uv,
    /// Through the mesh's uvs, the maps repeating.
    UvRepeat,
}

fn one_f32() -> f32 {
    1.0
}

fn default_max_slope() -> f32 {
    180.0
}

fn default_smooth_angle() -> f32 {
    crate::scene::DEFAULT_SMOOTH_ANGLE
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
    /// Folder of edit maps (paint, erase, mow) saved by
    /// [`crate::GrassLayer::save_edits`]; without it, a folder named like
    /// the scene file with `.edits` for `.toml` is read when it exists.
    pub edits: Option<PathBuf>,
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
    /// Keep every tile in a slot of its own, so edits can change any tile
    /// at run time (see [`FieldConfig::editable`]).
    #[serde(default)]
    pub editable: bool,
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
            editable: false,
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
    /// Where the sky is: `"above"` (world up) or `"around"` the ground
    /// mesh (a planet: up points away from `sky_centre`).
    #[serde(default)]
    pub sky: SkyName,
    /// The centre an `"around"` sky surrounds (default: the centre of the
    /// ground mesh's bounds).
    pub sky_centre: Option<[f32; 3]>,
}

/// `lighting.sky`.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum SkyName {
    /// World up is up.
    #[default]
    Above,
    /// Around the ground mesh.
    Around,
}

/// `[look]`: what is missing keeps [`crate::scene::Look`]'s default.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LookSection {
    /// Shade the ground from the layout (grass floor, textured soil).
    pub ground: Option<bool>,
    /// Linear albedo of the grass floor.
    pub floor_color: Option<[f32; 3]>,
    /// Linear albedo of bare soil.
    pub soil_color: Option<[f32; 3]>,
    /// Metres across one lush or dry patch (0: no colour field).
    pub patch_size: Option<f32>,
    /// How far dry patches turn toward straw, 0 to 1.
    pub dryness: Option<f32>,
    /// Per-clump hue jitter, 0 to 1.
    pub hue_jitter: Option<f32>,
    /// Per-clump brightness jitter, 0 to 1.
    pub brightness_jitter: Option<f32>,
}

/// `[simulation]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationSection {
    /// Seconds from the last contact to full recovery.
    pub recover_time: Option<f32>,
    /// Slot pool capacity.
    pub pool: Option<u32>,
    /// Lasting trails (default true): the pool holds only clumps in
    /// contact; false is the paper's recovery in the slots.
    pub lasting_trails: Option<bool>,
}

/// `[[collider]]`: a shape moved along ground keyframes.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ColliderSection {
    /// Name.
    #[serde(default)]
    pub name: String,
    /// Its shape.
    pub shape: ColliderShape,
    /// Mesh: a Wavefront OBJ file (several closed parts may touch).
    pub mesh: Option<PathBuf>,
    /// Uniform scale of the shape.
    #[serde(default = "unit")]
    pub scale: f32,
    /// Sphere, capsule radius; torus ring radius.
    pub radius: Option<f32>,
    /// Box half extents.
    pub half: Option<[f32; 3]>,
    /// Capsule half length; torus tube radius.
    pub length: Option<f32>,
    /// How it moves along the path.
    #[serde(default)]
    pub motion: Motion,
    /// Keyframes `[time s, x, z]`.
    pub path: Vec<[f32; 3]>,
    /// Height over the resting height.
    #[serde(default)]
    pub lift: f32,
}

/// `[[herd]]`: `count` colliders of one shape on seeded random walks over
/// a ground rectangle (they share one distance cube map).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HerdSection {
    /// Name (of the members, numbered).
    #[serde(default)]
    pub name: String,
    /// Members (1..=4096, with the scene's other colliders).
    pub count: u32,
    /// Their shape, with `mesh`, `radius`, `half`, `length` as for `[[collider]]`.
    pub shape: ColliderShape,
    /// Mesh: a Wavefront OBJ file.
    pub mesh: Option<PathBuf>,
    /// Sphere, capsule radius; torus ring radius.
    pub radius: Option<f32>,
    /// Box half extents.
    pub half: Option<[f32; 3]>,
    /// Capsule half length; torus tube radius.
    pub length: Option<f32>,
    /// Range of the members' uniform scale.
    #[serde(default = "unit_range")]
    pub scale: [f32; 2],
    /// Range of the members' speed, m/s.
    #[serde(default = "default_herd_speed")]
    pub speed: [f32; 2],
    /// Ground rectangle `[[x0, z0], [x1, z1]]` (default: the terrain less 5 % a side).
    pub area: Option<[[f32; 2]; 2]>,
    /// Seconds of walking.
    #[serde(default = "default_herd_duration")]
    pub duration: f32,
    /// Seed of the walks.
    #[serde(default = "one")]
    pub seed: u32,
    /// How members move along their walks (default: slide, turned along the path).
    #[serde(default = "slide")]
    pub motion: Motion,
    /// Height over the resting height.
    #[serde(default)]
    pub lift: f32,
}

/// `[[static]]`: a static mesh (occluder of the lighting).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StaticSection {
    /// Its shape.
    pub shape: StaticShape,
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

/// `[[keep_out]]`: a volume no grass grows in (not drawn, no occluder).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KeepOutSection {
    /// `box`, `capsule` or `obj`.
    pub shape: KeepOutShape,
    /// Box half extents.
    pub half: Option<[f32; 3]>,
    /// Capsule radius.
    pub radius: Option<f32>,
    /// Capsule half length of the axis.
    pub length: Option<f32>,
    /// Capsule axis direction (default up), turned by `yaw`.
    pub axis: Option<[f32; 3]>,
    /// OBJ file of a closed mesh.
    pub mesh: Option<PathBuf>,
    /// Ground position (x, z).
    pub position: [f32; 2],
    /// Height of the centre (the mesh's origin) above the terrain.
    #[serde(default)]
    pub lift: f32,
    /// Rotation about y, degrees.
    #[serde(default)]
    pub yaw: f32,
}

/// `shape` of a `[[keep_out]]`.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(rename_all = "lowercase")]
pub enum KeepOutShape {
    /// `half` extents.
    Box,
    /// `radius`, half `length`, `axis`.
    Capsule,
    /// An OBJ file, `mesh`.
    Obj,
}

/// `shape` of a `[[collider]]`.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(rename_all = "lowercase")]
pub enum ColliderShape {
    /// `radius`.
    Sphere,
    /// `half` extents.
    Box,
    /// `radius` and half `length`.
    Capsule,
    /// Ring `radius` and tube radius `length`.
    Torus,
    /// An OBJ file, `mesh`.
    Mesh,
}

/// `shape` of a `[[static]]`.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(rename_all = "lowercase")]
pub enum StaticShape {
    /// `half` extents.
    Box,
    /// `radius`.
    Sphere,
    /// A noise-displaced sphere: `radius`, `squash`, `seed`.
    Rock,
    /// An OBJ file, `mesh`.
    Obj,
}

impl ColliderShape {
    /// The word a scene file uses.
    pub fn name(self) -> &'static str {
        match self {
            ColliderShape::Sphere => "sphere",
            ColliderShape::Box => "box",
            ColliderShape::Capsule => "capsule",
            ColliderShape::Torus => "torus",
            ColliderShape::Mesh => "mesh",
        }
    }
}

impl StaticShape {
    /// The word a scene file uses.
    pub fn name(self) -> &'static str {
        match self {
            StaticShape::Box => "box",
            StaticShape::Sphere => "sphere",
            StaticShape::Rock => "rock",
            StaticShape::Obj => "obj",
        }
    }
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

fn unit_range() -> [f32; 2] {
    [1.0, 1.0]
}
fn default_herd_speed() -> [f32; 2] {
    [0.8, 1.6]
}
fn default_herd_duration() -> f32 {
    120.0
}
fn slide() -> Motion {
    Motion::Slide
}
fn one() -> u32 {
    1
}
fn unit() -> f32 {
    1.0
}
fn default_stream_radius() -> f32 {
    crate::StreamConfig::default().radius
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
    let text = crate::error::read_text(path)?;
    let mut loaded = parse(
        &text,
        &path.display().to_string(),
        path.parent().unwrap_or(Path::new(".")),
        overrides,
    )?;
    let dir = edits_dir(path);
    if loaded.scene.maps.edits.is_empty() && dir.is_dir() {
        let res = loaded.scene.maps.resolution;
        loaded.scene.maps.edits = EditMaps::load(&dir, res).map_err(|error| Error::SceneFile {
            path: path.display().to_string(),
            line: None,
            message: format!("the edits beside it ({}): {error}", dir.display()),
            field: None,
        })?;
        log::info!("scene {}: edits read from {}", path.display(), dir.display());
    }
    Ok(loaded)
}

/// The folder of edit maps read with the scene file `path` when its
/// `[maps] edits` is not given: `meadow.toml` → `meadow.edits`.
pub fn edits_dir(path: &Path) -> PathBuf {
    path.with_extension("edits")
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
pub struct Overrides<'a> {
    /// Terrain edge, metres.
    pub terrain_size: Option<f32>,
    /// Seed of the terrain, the maps and the clumps.
    pub seed: Option<u32>,
    /// Clumps per m² (replaces `grass.density`).
    pub density: Option<f32>,
    /// A heightfield PNG and the height of its white, replacing the
    /// terrain's hills or heightfield before anything is placed on it, so
    /// static meshes and cameras stand on the terrain in use.
    pub heightfield: Option<(&'a Path, f32)>,
    /// The largest clump buffer the device holds, in bytes: when given, a
    /// field that cannot fit is an error before the terrain is built.
    pub max_clump_buffer_bytes: Option<u64>,
    /// Stream the grass around the camera (replaces `terrain.stream`).
    pub stream: bool,
}

/// The terrain edges a scene may have, metres.
pub const TERRAIN_SIZE: std::ops::RangeInclusive<f32> = 8.0..=8192.0;
/// The terrain edges of a streamed scene (`terrain.stream`), metres: the
/// heightfield and the maps keep at most 4,097 and 4,096 samples a side.
pub const STREAMED_TERRAIN_SIZE: std::ops::RangeInclusive<f32> = 8.0..=65_536.0;
/// Amplitude of the procedural hills, metres.
pub const HILLS: std::ops::RangeInclusive<f32> = 0.0..=1000.0;
/// Height of a white heightfield pixel, metres.
pub const HEIGHT_SCALE: std::ops::RangeInclusive<f32> = 0.0..=2000.0;
/// Linear RGB radiance of the sun and the sky.
pub const RADIANCE: std::ops::RangeInclusive<f32> = 0.0..=1000.0;
/// Wind strength.
pub const WIND_STRENGTH: std::ops::RangeInclusive<f32> = 0.0..=100.0;
/// Collider and static-mesh dimensions (radius, half extent, length), metres.
pub const OBJECT_SIZE: std::ops::RangeInclusive<f32> = 0.01..=100.0;
/// Uniform scale of a collider.
pub const SCALE: std::ops::RangeInclusive<f32> = 0.01..=100.0;
/// Rock squash factors per axis.
pub const SQUASH: std::ops::RangeInclusive<f32> = 0.05..=20.0;
/// Lift of colliders and statics over the ground, metres.
pub const LIFT: std::ops::RangeInclusive<f32> = -100.0..=100.0;
/// Keyframe times, seconds.
pub const KEY_TIME: std::ops::RangeInclusive<f32> = 0.0..=1.0e6;
/// Static-mesh yaw, degrees.
pub const YAW: std::ops::RangeInclusive<f32> = -3600.0..=3600.0;
/// Camera field of view, degrees.
pub const FOV: std::ops::RangeInclusive<f32> = 1.0..=179.0;
/// How far outside the terrain positions of colliders and statics may lie,
/// metres (at least; a terrain size when that is larger).
const OUTSIDE: f32 = 1000.0;
/// How far from the terrain's centre a camera may be, metres.
const CAMERA_RANGE: f32 = 1.0e5;

/// Where a value sits in a scene file: a section, or one entry of an
/// array of tables (`collider[2] "ball"`), and a field of it.
#[derive(Clone, Debug)]
struct At {
    section: &'static str,
    entry: Option<(usize, String)>,
    field: &'static str,
}

impl At {
    fn new(section: &'static str, field: &'static str) -> Self {
        Self {
            section,
            entry: None,
            field,
        }
    }

    /// `collider[2] "ball".radius`, `terrain.size`.
    fn label(&self) -> String {
        let mut s = self.section.to_string();
        if let Some((i, name)) = &self.entry {
            s.push_str(&format!("[{i}]"));
            if !name.is_empty() {
                s.push_str(&format!(" {name:?}"));
            }
        }
        if !self.field.is_empty() {
            s.push('.');
            s.push_str(self.field);
        }
        s
    }
}

/// One entry of an array of tables, to name its fields.
#[derive(Clone, Debug)]
struct Entry {
    section: &'static str,
    index: usize,
    name: String,
}

impl Entry {
    fn at(&self, field: &'static str) -> At {
        At {
            section: self.section,
            entry: Some((self.index, self.name.clone())),
            field,
        }
    }
}

/// An error and the place in the file it belongs to.
struct Located {
    at: At,
    error: Error,
}

/// Boxed: a `Located` is as large as an `Error` plus its place.
type Checked<T> = std::result::Result<T, Box<Located>>;

/// Attaches a place in the file to a library error.
trait AtExt<T> {
    fn at(self, at: At) -> Checked<T>;
}

impl<T> AtExt<T> for Result<T> {
    fn at(self, at: At) -> Checked<T> {
        self.map_err(|error| Box::new(Located { at, error }))
    }
}

fn fail<T>(at: At, reason: impl Into<String>) -> Checked<T> {
    Err(Box::new(Located {
        at,
        error: Error::invalid("value", reason),
    }))
}

/// A finite number inside `range` (the bound is in the error).
fn ranged(at: At, v: f32, range: std::ops::RangeInclusive<f32>, unit: &str) -> Checked<f32> {
    crate::error::check_range("value", v, range, unit).at(at)?;
    Ok(v)
}

/// Every component finite and inside `range`.
fn ranged_n<const N: usize>(
    at: At,
    v: [f32; N],
    range: std::ops::RangeInclusive<f32>,
    unit: &str,
) -> Checked<[f32; N]> {
    for x in v {
        if !(x.is_finite() && range.contains(&x)) {
            return fail(
                at,
                format!(
                    "{v:?}: every component must be finite and in {}..={} {unit}",
                    range.start(),
                    range.end()
                ),
            );
        }
    }
    Ok(v)
}

/// Parses scene text; `name` appears in errors, `base` resolves relative paths.
pub fn parse(text: &str, name: &str, base: &Path, overrides: &Overrides) -> Result<LoadedScene> {
    let mut file: SceneFile = toml::from_str(text).map_err(|e| {
        let field = e.span().and_then(|s| field_at(text, s.start));
        Error::SceneFile {
            path: name.to_string(),
            line: e.span().map(|s| line_at(text, s.start)),
            message: match &field {
                // A value of the wrong type or an unknown word: name it.
                Some(f) => format!("{f}: {}", e.to_string().trim_end()),
                None => e.to_string().trim_end().to_string(),
            },
            field,
        }
    })?;
    file.terrain.stream |= overrides.stream;
    if let Some(size) = overrides.terrain_size {
        crate::error::check_range("terrain size", size, terrain_sizes(&file.terrain), "m")?;
        file.terrain.size = size;
    }
    if let Some(seed) = overrides.seed {
        file.terrain.seed = seed;
        file.grass.seed = seed;
    }
    if let Some(density) = overrides.density {
        crate::error::check_range("density", density, FieldConfig::DENSITY, "clumps/m²")?;
        file.grass.density = density;
    }
    build(&file, base, overrides).map_err(|located| {
        let Located { at, error } = *located;
        let reason = match error {
            Error::InvalidParameter { reason, .. } => reason,
            other => other.to_string(),
        };
        Error::SceneFile {
            path: name.to_string(),
            line: locate(text, &at),
            field: Some(at.label()),
            message: format!("{}: {reason}", at.label()),
        }
    })
}

/// 1-based line of byte `offset`.
fn line_at(text: &str, offset: usize) -> usize {
    text.as_bytes()[..offset.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// The value holding byte `offset` of `text`, as `section.key` or
/// `entry[i].key` (`None` in a syntax error or outside any value).
fn field_at(text: &str, offset: usize) -> Option<String> {
    use toml::de::{DeTable, DeValue};
    let doc = DeTable::parse(text).ok()?;
    let inside = |span: std::ops::Range<usize>| span.contains(&offset);
    let key_in = |t: &DeTable, prefix: &str| {
        t.iter()
            .find(|(_, v)| inside(v.span()))
            .map(|(k, _)| format!("{prefix}.{}", k.get_ref()))
    };
    for (k, v) in doc.get_ref().iter() {
        let name = k.get_ref();
        match v.get_ref() {
            DeValue::Table(t) => {
                if let Some(f) = key_in(t, name) {
                    return Some(f);
                }
            }
            DeValue::Array(entries) => {
                for (i, e) in entries.iter().enumerate() {
                    if let DeValue::Table(t) = e.get_ref() {
                        if let Some(f) = key_in(t, &format!("{name}[{i}]")) {
                            return Some(f);
                        }
                    }
                }
            }
            _ if inside(v.span()) => return Some(name.to_string()),
            _ => {}
        }
    }
    None
}

/// The line of `at` in `text`: the field's key, else its entry's or
/// section's header; `None` for a value the file does not give (a default).
fn locate(text: &str, at: &At) -> Option<usize> {
    use toml::de::{DeTable, DeValue};
    let doc = DeTable::parse(text).ok()?;
    fn find<'i>(t: &DeTable<'i>, key: &str) -> Option<(std::ops::Range<usize>, toml::Spanned<DeValue<'i>>)> {
        t.iter()
            .find(|(k, _)| k.get_ref() == key)
            .map(|(k, v)| (k.span(), v.clone()))
    }
    let (mut span, section) = find(doc.get_ref(), at.section)?;
    let table = match (section.into_inner(), &at.entry) {
        (DeValue::Table(t), None) => t,
        (DeValue::Array(a), Some((i, _))) => {
            let entry = a.get(*i)?;
            span = entry.span();
            match entry.get_ref() {
                DeValue::Table(t) => t.clone(),
                _ => return Some(line_at(text, span.start)),
            }
        }
        _ => return Some(line_at(text, span.start)),
    };
    if let Some((key_span, _)) = find(&table, at.field) {
        span = key_span;
    }
    Some(line_at(text, span.start))
}

fn build(f: &SceneFile, base: &Path, overrides: &Overrides) -> Checked<LoadedScene> {
    let rel = |p: &Path| if p.is_absolute() { p.to_path_buf() } else { base.join(p) };
    let (field, sim) = generation(f)?;
    let t = &f.terrain;
    let size = Vec2::splat(ranged(At::new("terrain", "size"), t.size, terrain_sizes(t), "m")?);
    // Before the terrain and the maps are built (seconds at 8 km): the tile
    // count and, given the device, the clump buffer (a streamed field's
    // pool is checked when it is made).
    if field.stream.is_none() {
        let capacity_at = At::new("grass", "tile_size");
        field.capacity(size).at(capacity_at.clone())?;
        if let Some(limit) = overrides.max_clump_buffer_bytes {
            field.check_clump_buffer(size, limit).at(At::new("grass", "density"))?;
        }
    }
    // A ground mesh replaces the heightfield: it lies flat under the mesh.
    let ground = t.mesh.as_ref().map(|p| ground_mesh(t, &rel(p))).transpose()?;
    let terrain = match (&ground, overrides.heightfield) {
        (Some(g), _) => flat_under(g, size)?,
        (None, Some((path, scale))) => {
            crate::error::check_range("height scale", scale, HEIGHT_SCALE, "m")
                .at(At::new("terrain", "height_scale"))?;
            Terrain::from_png(path, size, scale).at(At::new("terrain", "heightfield"))?
        }
        (None, None) => terrain(t, size, &rel)?,
    };
    let maps = maps(&f.maps, t, &rel)?;
    let lighting = lighting(&f.lighting, ground.as_ref())?;
    let look = look(&f.look)?;
    let wind = Wind {
        direction: Vec2::from(ranged_n(
            At::new("wind", "direction"),
            f.wind.direction,
            -1e3..=1e3,
            "",
        )?),
        strength: ranged(At::new("wind", "strength"), f.wind.strength, WIND_STRENGTH, "")?,
    };
    wind.validate().at(At::new("wind", "direction"))?;
    let rest = ground.as_ref().map_or(&terrain, |g| &g.top);
    let cameras = cameras(&f.cameras, &terrain, t.size)?;
    let total = f.colliders.len() as u64 + f.herds.iter().map(|h| h.count as u64).sum::<u64>();
    if total > crate::base::collider::MAX_COLLIDERS as u64 {
        let section = if f.herds.is_empty() { "collider" } else { "herd" };
        return fail(
            At::new(section, ""),
            format!(
                "{total} colliders ([[collider]] entries and herd members); at most {}",
                crate::base::collider::MAX_COLLIDERS
            ),
        );
    }
    let mut colliders = f
        .colliders
        .iter()
        .enumerate()
        .map(|(i, c)| collider(c, i, &terrain, &rel))
        .collect::<Checked<Vec<_>>>()?;
    for (i, h) in f.herds.iter().enumerate() {
        colliders.extend(herd(h, i, &terrain, &rel)?.members());
    }
    let statics = f
        .statics
        .iter()
        .enumerate()
        .map(|(i, s)| static_mesh(s, i, &terrain, rest, &rel))
        .collect::<Checked<Vec<_>>>()?;
    let keep_out = f
        .keep_out
        .iter()
        .enumerate()
        .map(|(i, k)| keep_out_volume(k, i, &terrain, rest, &rel))
        .collect::<Checked<Vec<_>>>()?;
    let mut scene = Scene {
        terrain,
        maps,
        wind,
        lighting,
        look,
        cameras,
        colliders,
        statics,
        keep_out,
        ground,
    };
    scene
        .apply_keep_out(1.0 / field.density.sqrt())
        .at(At::new("keep_out", ""))?;
    Ok(LoadedScene {
        scene,
        field,
        sim,
        textures: f.grass.textures.iter().map(|p| rel(p)).collect(),
        environment: f.lighting.environment.as_deref().map(rel),
    })
}

/// `[grass]` and `[simulation]`, checked field by field.
fn generation(f: &SceneFile) -> Checked<(FieldConfig, SimConfig)> {
    let g = &f.grass;
    let field = FieldConfig {
        density: ranged(
            At::new("grass", "density"),
            g.density,
            FieldConfig::DENSITY,
            "clumps/m²",
        )?,
        tile_size: ranged(At::new("grass", "tile_size"), g.tile_size, FieldConfig::TILE_SIZE, "m")?,
        clump_size: Vec2::from(ranged_n(
            At::new("grass", "clump_size"),
            g.clump_size,
            FieldConfig::CLUMP_SIZE,
            "m",
        )?),
        seed: g.seed,
        stream: stream_config(&f.terrain)?,
        editable: g.editable,
        ..Default::default()
    };
    field.validate().at(At::new("grass", ""))?;
    let mut sim = SimConfig::default();
    if let Some(r) = f.simulation.recover_time {
        sim.recover_duration = ranged(
            At::new("simulation", "recover_time"),
            r,
            SimConfig::RECOVER_DURATION,
            "s",
        )?;
    }
    if let Some(p) = f.simulation.pool {
        sim.pool_capacity = p;
    }
    if let Some(l) = f.simulation.lasting_trails {
        sim.lasting_trails = l;
    }
    sim.validate().at(At::new("simulation", "pool"))?;
    Ok((field, sim))
}

/// The terrain edges `t` may have.
fn terrain_sizes(t: &TerrainSection) -> std::ops::RangeInclusive<f32> {
    if t.stream {
        STREAMED_TERRAIN_SIZE
    } else {
        TERRAIN_SIZE
    }
}

/// `terrain.stream`, `stream_radius` and `stream_slots`.
fn stream_config(t: &TerrainSection) -> Checked<Option<crate::StreamConfig>> {
    if !t.stream {
        return Ok(None);
    }
    let c = crate::StreamConfig {
        radius: ranged(
            At::new("terrain", "stream_radius"),
            t.stream_radius,
            1.0..=100_000.0,
            "m",
        )?,
        slots: t.stream_slots,
        ..Default::default()
    };
    c.validate().at(At::new("terrain", "stream_slots"))?;
    Ok(Some(c))
}

/// `terrain.mesh`, `mapping`, `mesh_scale`, `max_slope` and `smooth_angle`.
fn ground_mesh(t: &TerrainSection, path: &Path) -> Checked<crate::scene::Ground> {
    use crate::scene::ground_mesh::{GroundMesh, LayoutMapping};
    if t.stream {
        return fail(
            At::new("terrain", "stream"),
            "a ground mesh's field is generated whole; streaming is for heightfields",
        );
    }
    let scale = ranged(At::new("terrain", "mesh_scale"), t.mesh_scale, 1e-4..=1e4, "")?;
    let max_slope = ranged(At::new("terrain", "max_slope"), t.max_slope, 0.0..=180.0, "degrees")?;
    let smooth_angle = ranged(
        At::new("terrain", "smooth_angle"),
        t.smooth_angle,
        0.0..=180.0,
        "degrees",
    )?;
    let mesh = GroundMesh::from_file(path).at(At::new("terrain", "mesh"))?;
    let mesh = if scale == 1.0 { mesh } else { mesh.scaled(scale) };
    let mapping = match t.mapping {
        MappingName::WorldXz => LayoutMapping::WorldXz,
        MappingName::Uv => LayoutMapping::Uv,
        MappingName::UvRepeat => LayoutMapping::UvRepeat,
    };
    mesh.validate_mapping(mapping).at(At::new("terrain", "mapping"))?;
    Ok(crate::scene::Ground {
        mapping,
        max_slope,
        smooth_angle,
        ..crate::scene::Ground::new(mesh).at(At::new("terrain", "mesh"))?
    })
}

/// The heightfield under a ground mesh: flat at its lowest point over the
/// terrain's square (the lighting bake's ground; what rests on the ground
/// rests on the mesh's top surface, `Ground::top`).
fn flat_under(g: &crate::scene::Ground, size: Vec2) -> Checked<Terrain> {
    let low = g.mesh.bounds().min.y;
    Terrain::from_heights(-size / 2.0, size, (2, 2), vec![low; 4]).at(At::new("terrain", "mesh"))
}

fn terrain(t: &TerrainSection, size: Vec2, rel: &dyn Fn(&Path) -> PathBuf) -> Checked<Terrain> {
    match &t.heightfield {
        Some(p) => {
            let scale = ranged(At::new("terrain", "height_scale"), t.height_scale, HEIGHT_SCALE, "m")?;
            Terrain::from_png(&rel(p), size, scale).at(At::new("terrain", "heightfield"))
        }
        None => {
            let hills = ranged(At::new("terrain", "hills"), t.hills, HILLS, "m")?;
            let res = ((t.size * 2.0) as u32 + 1).clamp(2, 4097);
            Terrain::rolling_hills(size, hills, res, t.seed).at(At::new("terrain", "hills"))
        }
    }
}

fn maps(m: &MapsSection, t: &TerrainSection, rel: &dyn Fn(&Path) -> PathBuf) -> Checked<LayoutMaps> {
    let procedural = match m.uniform {
        Some(u) => {
            let [e, s] = ranged_n(At::new("maps", "uniform"), u, 0.0..=1.0, "")?;
            LayoutMaps::uniform((64, 64), e, Vec3::Y, s)
        }
        None => LayoutMaps::procedural_default((t.size * 4.0).clamp(16.0, 4096.0) as u32, t.seed),
    };
    let paths = [&m.extent, &m.direction, &m.messiness].map(|p| p.as_deref().map(rel));
    let mut maps = base_maps(&paths, &procedural)?;
    if let Some(dir) = &m.edits {
        maps.edits = EditMaps::load(&rel(dir), maps.resolution).at(At::new("maps", "edits"))?;
    }
    Ok(maps)
}

fn base_maps(paths: &[Option<PathBuf>; 3], procedural: &LayoutMaps) -> Checked<LayoutMaps> {
    LayoutMaps::from_pngs(
        paths[0].as_deref(),
        paths[1].as_deref(),
        paths[2].as_deref(),
        procedural,
    )
    .map_err(|error| {
        // The field of the file that failed.
        let bad = match &error {
            Error::Io { path, .. } | Error::Image { path, .. } => paths.iter().position(|p| p.as_ref() == Some(path)),
            _ => None,
        };
        let field = bad.map_or("", |i| ["extent", "direction", "messiness"][i]);
        Box::new(Located {
            at: At::new("maps", field),
            error,
        })
    })
}

fn lighting(l: &LightingSection, ground: Option<&crate::scene::Ground>) -> Checked<Lighting> {
    let mut lighting = Lighting::default();
    let colour = |field, v: Option<[f32; 3]>, dflt: Vec3| -> Checked<Vec3> {
        match v {
            Some(a) => Ok(Vec3::from(ranged_n(At::new("lighting", field), a, RADIANCE, "")?)),
            None => Ok(dflt),
        }
    };
    if let Some(d) = l.sun_direction {
        let at = At::new("lighting", "sun_direction");
        let v = Vec3::from(ranged_n(at.clone(), d, -1e3..=1e3, "")?);
        if v.length_squared() < 1e-12 {
            return fail(at, format!("{d:?} must not be zero"));
        }
        lighting.sun_direction = v.normalize();
    }
    lighting.sun_color = colour("sun_color", l.sun_color, lighting.sun_color)?;
    lighting.sky_zenith = colour("sky_zenith", l.sky_zenith, lighting.sky_zenith)?;
    lighting.sky_horizon = colour("sky_horizon", l.sky_horizon, lighting.sky_horizon)?;
    lighting.sky = sky(l, ground)?;
    Ok(lighting)
}

/// `lighting.sky` and `sky_centre`.
fn sky(l: &LightingSection, ground: Option<&crate::scene::Ground>) -> Checked<crate::scene::Sky> {
    match (l.sky, ground) {
        (SkyName::Above, _) => match l.sky_centre {
            Some(_) => fail(At::new("lighting", "sky_centre"), "is read only with sky = \"around\""),
            None => Ok(crate::scene::Sky::Above),
        },
        (SkyName::Around, None) => fail(
            At::new("lighting", "sky"),
            "\"around\" needs a ground mesh ([terrain] mesh): a heightfield's sky is above it",
        ),
        (SkyName::Around, Some(g)) => {
            let b = g.mesh.bounds();
            let centre = match l.sky_centre {
                Some(c) => Vec3::from(ranged_n(At::new("lighting", "sky_centre"), c, -1e5..=1e5, "m")?),
                None => (b.min + b.max) / 2.0,
            };
            Ok(crate::scene::Sky::Around { centre })
        }
    }
}

fn look(l: &LookSection) -> Checked<crate::scene::Look> {
    let mut look = crate::scene::Look::default();
    let albedo = |field, v: Option<[f32; 3]>, dflt: Vec3| -> Checked<Vec3> {
        v.map_or(Ok(dflt), |a| {
            Ok(Vec3::from(ranged_n(At::new("look", field), a, 0.0..=1.0, "")?))
        })
    };
    let unit = |field, v: Option<f32>, dflt: f32| -> Checked<f32> {
        v.map_or(Ok(dflt), |x| ranged(At::new("look", field), x, 0.0..=1.0, ""))
    };
    look.ground = l.ground.unwrap_or(look.ground);
    look.floor_color = albedo("floor_color", l.floor_color, look.floor_color)?;
    look.soil_color = albedo("soil_color", l.soil_color, look.soil_color)?;
    if let Some(p) = l.patch_size {
        look.patch_size = ranged(At::new("look", "patch_size"), p, 0.0..=1e4, "m")?;
    }
    look.dryness = unit("dryness", l.dryness, look.dryness)?;
    look.hue_jitter = unit("hue_jitter", l.hue_jitter, look.hue_jitter)?;
    look.brightness_jitter = unit("brightness_jitter", l.brightness_jitter, look.brightness_jitter)?;
    Ok(look)
}

/// A ground position `[x, z]` on the terrain or at most `margin` metres
/// (a terrain size, if larger) outside it.
fn ground_within(at: At, p: [f32; 2], terrain: &Terrain, margin: f32) -> Checked<Vec2> {
    let m = terrain.size.max(Vec2::splat(margin));
    let lo = terrain.origin - m;
    let hi = terrain.origin + terrain.size + m;
    let v = Vec2::from(p);
    if !(v.is_finite() && v.cmpge(lo).all() && v.cmple(hi).all()) {
        return fail(
            at,
            format!(
                "{p:?} must be finite and within x {}..={}, z {}..={} (the terrain and {} m around it)",
                lo.x, hi.x, lo.y, hi.y, m.x
            ),
        );
    }
    Ok(v)
}

/// A ground position of a collider or static mesh.
fn ground(at: At, p: [f32; 2], terrain: &Terrain) -> Checked<Vec2> {
    ground_within(at, p, terrain, OUTSIDE)
}

fn cameras(list: &[CameraSection], terrain: &Terrain, size: f32) -> Checked<Vec<CameraPreset>> {
    let at = |p: Vec2, h: f32| Vec3::new(p.x, terrain.height(p) + h, p.y);
    let mut cameras = Vec::new();
    for (i, c) in list.iter().enumerate() {
        let e = Entry {
            section: "camera",
            index: i,
            name: c.name.clone(),
        };
        let place = |field, v: [f32; 3]| -> Checked<Vec3> {
            let p = ground_within(e.at(field), [v[0], v[2]], terrain, CAMERA_RANGE)?;
            let h = ranged(e.at(field), v[1], -1e4..=1e4, "m")?;
            Ok(at(p, h))
        };
        let (eye, target) = (place("eye", c.eye)?, place("target", c.target)?);
        let mut cam = Camera::look_at(eye, target);
        cam.fov_y = ranged(e.at("fov"), c.fov, FOV, "degrees")?.to_radians();
        cam.far = (size * 3.0).max(400.0);
        if eye.distance_squared(target) < 1e-8 {
            return fail(e.at("target"), "eye and target must differ");
        }
        cam.validate().at(e.at("eye"))?;
        cameras.push(CameraPreset {
            name: c.name.clone(),
            description: "from the scene file".into(),
            camera: cam,
        });
    }
    if cameras.is_empty() {
        let c = terrain.origin + terrain.size * 0.5;
        let corner = Vec2::new(c.x - size * 0.6, c.y + size * 0.6);
        cameras.push(CameraPreset {
            name: "overview".into(),
            description: "high above a corner".into(),
            camera: Camera::look_at(at(corner, size * 0.4), at(c, 0.0)),
        });
    }
    Ok(cameras)
}

fn entry_name(name: &str, shape: &str) -> String {
    if name.is_empty() {
        shape.to_string()
    } else {
        name.to_string()
    }
}

fn dim(at: At, v: Option<f32>, what: &str) -> Checked<f32> {
    match v {
        Some(x) => ranged(at, x, OBJECT_SIZE, "m"),
        None => fail(at, format!("missing for {what}")),
    }
}

fn half_extents(at: At, v: Option<[f32; 3]>) -> Checked<Vec3> {
    match v {
        Some(h) => Ok(Vec3::from(ranged_n(at, h, OBJECT_SIZE, "m")?)),
        None => fail(at, "missing for a box"),
    }
}

fn collider(
    c: &ColliderSection,
    index: usize,
    terrain: &Terrain,
    rel: &dyn Fn(&Path) -> PathBuf,
) -> Checked<ScriptedCollider> {
    let e = Entry {
        section: "collider",
        index,
        name: c.name.clone(),
    };
    let dims = ShapeDims {
        shape: c.shape,
        mesh: c.mesh.as_deref(),
        radius: c.radius,
        half: c.half,
        length: c.length,
    };
    let shape = collider_shape(&e, &dims, rel)?;
    let scale = ranged(e.at("scale"), c.scale, SCALE, "")?;
    let motion = c.motion;
    if c.path.is_empty() {
        return fail(e.at("path"), "needs at least one keyframe [time, x, z]");
    }
    let mut keys = Vec::with_capacity(c.path.len());
    for (k, key) in c.path.iter().enumerate() {
        let t = ranged(e.at("path"), key[0], KEY_TIME, "s").map_err(|mut l| {
            l.error = Error::invalid("value", format!("keyframe {k}: time {} s (0..=1e6 s)", key[0]));
            l
        })?;
        let p = ground(e.at("path"), [key[1], key[2]], terrain).map_err(|mut l| {
            if let Error::InvalidParameter { reason, .. } = &l.error {
                l.error = Error::invalid("value", format!("keyframe {k}: position {reason}"));
            }
            l
        })?;
        keys.push((t, p));
    }
    if keys.windows(2).any(|w| w[1].0 <= w[0].0) {
        return fail(e.at("path"), "keyframe times must increase");
    }
    Ok(ScriptedCollider {
        name: entry_name(&c.name, c.shape.name()),
        shape,
        motion,
        keys,
        lift: ranged(e.at("lift"), c.lift, LIFT, "m")?,
        scale,
    })
}

/// The shape fields of a `[[collider]]` or `[[herd]]`.
struct ShapeDims<'a> {
    shape: ColliderShape,
    mesh: Option<&'a Path>,
    radius: Option<f32>,
    half: Option<[f32; 3]>,
    length: Option<f32>,
}

fn collider_shape(e: &Entry, c: &ShapeDims, rel: &dyn Fn(&Path) -> PathBuf) -> Checked<Shape> {
    let shape = match c.shape {
        ColliderShape::Sphere => Shape::Sphere {
            radius: dim(e.at("radius"), c.radius, "a sphere")?,
        },
        ColliderShape::Box => Shape::Box {
            half: half_extents(e.at("half"), c.half)?,
        },
        ColliderShape::Capsule => Shape::Capsule {
            radius: dim(e.at("radius"), c.radius, "a capsule")?,
            half_length: dim(e.at("length"), c.length, "a capsule")?,
        },
        ColliderShape::Torus => {
            let major = dim(e.at("radius"), c.radius, "a torus")?;
            let minor = dim(e.at("length"), c.length, "a torus")?;
            if minor >= major {
                return fail(
                    e.at("length"),
                    format!("tube radius {minor} m must be less than the ring radius {major} m"),
                );
            }
            Shape::Torus { major, minor }
        }
        ColliderShape::Mesh => match c.mesh {
            Some(p) => Shape::Mesh(std::sync::Arc::new(ColliderMesh::from_obj(&rel(p)).at(e.at("mesh"))?)),
            None => return fail(e.at("mesh"), "missing for a mesh (an OBJ file)"),
        },
    };
    shape.mesh().at(e.at("shape"))?;
    Ok(shape)
}

/// A `[min, max]` range inside `bounds`, min <= max.
fn ranged_pair(at: At, v: [f32; 2], bounds: std::ops::RangeInclusive<f32>, unit: &str) -> Checked<(f32, f32)> {
    let [a, b] = ranged_n(at.clone(), v, bounds, unit)?;
    if a > b {
        return fail(at, format!("{v:?}: the first value is the lower bound, {a} > {b}"));
    }
    Ok((a, b))
}

fn herd(
    h: &HerdSection,
    index: usize,
    terrain: &Terrain,
    rel: &dyn Fn(&Path) -> PathBuf,
) -> Checked<crate::scene::herd::Herd> {
    let e = Entry {
        section: "herd",
        index,
        name: h.name.clone(),
    };
    if h.count == 0 {
        return fail(e.at("count"), "0: a herd needs at least one member");
    }
    let dims = ShapeDims {
        shape: h.shape,
        mesh: h.mesh.as_deref(),
        radius: h.radius,
        half: h.half,
        length: h.length,
    };
    let shape = collider_shape(&e, &dims, rel)?;
    let area = match h.area {
        Some([a, b]) => {
            let (a, b) = (ground(e.at("area"), a, terrain)?, ground(e.at("area"), b, terrain)?);
            if !(a.cmplt(b).all()) {
                return fail(
                    e.at("area"),
                    format!("[{a}, {b}]: the first corner must be below the second in x and z"),
                );
            }
            (a, b)
        }
        None => {
            let m = terrain.size * 0.05;
            (terrain.origin + m, terrain.origin + terrain.size - m)
        }
    };
    Ok(crate::scene::herd::Herd {
        name: entry_name(&h.name, "herd"),
        count: h.count,
        shape,
        scale: ranged_pair(e.at("scale"), h.scale, SCALE, "")?,
        speed: ranged_pair(e.at("speed"), h.speed, 0.01..=100.0, "m/s")?,
        area,
        duration: ranged(e.at("duration"), h.duration, 0.0..=1.0e5, "s")?,
        seed: h.seed,
        motion: h.motion,
        lift: ranged(e.at("lift"), h.lift, LIFT, "m")?,
    })
}

fn static_mesh(
    s: &StaticSection,
    index: usize,
    terrain: &Terrain,
    rest: &Terrain,
    rel: &dyn Fn(&Path) -> PathBuf,
) -> Checked<StaticMesh> {
    let e = Entry {
        section: "static",
        index,
        name: String::new(),
    };
    let mesh = match s.shape {
        StaticShape::Box => ColliderMesh::cuboid(half_extents(e.at("half"), s.half)?).at(e.at("half"))?,
        StaticShape::Sphere => {
            ColliderMesh::sphere(dim(e.at("radius"), s.radius, "a sphere")?, 12).at(e.at("radius"))?
        }
        StaticShape::Rock => {
            let radius = dim(e.at("radius"), s.radius, "a rock")?;
            let q = ranged_n(e.at("squash"), s.squash.unwrap_or([1.0; 3]), SQUASH, "")?;
            crate::scene::rock_mesh(s.seed, radius, Vec3::from(q)).at(e.at("squash"))?
        }
        StaticShape::Obj => match s.mesh.as_deref() {
            Some(p) => ColliderMesh::from_obj(&rel(p)).at(e.at("mesh"))?,
            None => return fail(e.at("mesh"), "missing for an obj"),
        },
    };
    Ok(StaticMesh {
        name: format!("static[{index}] {}", s.shape.name()),
        mesh,
        transform: placement(&e, s.position, s.lift, s.yaw, terrain, rest)?,
    })
}

/// An object's `position` on the ground (within `terrain`'s square), `lift`
/// above `rest` and `yaw` (degrees) as a rigid transform, each checked
/// against its range.
fn placement(
    e: &Entry,
    position: [f32; 2],
    lift: f32,
    yaw: f32,
    terrain: &Terrain,
    rest: &Terrain,
) -> Checked<RigidTransform> {
    let p = ground(e.at("position"), position, terrain)?;
    let lift = ranged(e.at("lift"), lift, LIFT, "m")?;
    let yaw = ranged(e.at("yaw"), yaw, YAW, "degrees")?;
    Ok(RigidTransform {
        rotation: Quat::from_rotation_y(yaw.to_radians()),
        translation: Vec3::new(p.x, rest.height(p) + lift, p.y),
        scale: 1.0,
    })
}

fn keep_out_volume(
    k: &KeepOutSection,
    index: usize,
    terrain: &Terrain,
    rest: &Terrain,
    rel: &dyn Fn(&Path) -> PathBuf,
) -> Checked<crate::scene::keep_out::KeepOut> {
    use crate::scene::keep_out::KeepOut;
    let e = Entry {
        section: "keep_out",
        index,
        name: String::new(),
    };
    let t = placement(&e, k.position, k.lift, k.yaw, terrain, rest)?;
    let (center, yaw) = (t.translation, t.rotation.to_euler(glam::EulerRot::YXZ).0);
    let volume = match k.shape {
        KeepOutShape::Box => KeepOut::Box {
            center,
            half_extents: half_extents(e.at("half"), k.half)?,
            yaw,
        },
        KeepOutShape::Capsule => {
            let radius = dim(e.at("radius"), k.radius, "a capsule")?;
            let half = dim(e.at("length"), k.length, "a capsule")?;
            let axis = Vec3::from(ranged_n(
                e.at("axis"),
                k.axis.unwrap_or([0.0, 1.0, 0.0]),
                -1e3..=1e3,
                "",
            )?);
            if axis.length() < 1e-6 {
                return fail(e.at("axis"), format!("{axis} has no direction"));
            }
            let d = Quat::from_rotation_y(yaw) * axis.normalize() * half;
            KeepOut::Capsule {
                a: center - d,
                b: center + d,
                radius,
            }
        }
        KeepOutShape::Obj => {
            let mesh = match k.mesh.as_deref() {
                Some(path) => ColliderMesh::from_obj(&rel(path)).at(e.at("mesh"))?,
                None => return fail(e.at("mesh"), "missing for an obj"),
            };
            KeepOut::mesh(&format!("keep_out[{index}] obj"), &mesh, &t).at(e.at("mesh"))?
        }
    };
    Ok(volume)
}
