//! Constants shared by the kernels and their Rust ports, defined here once.
//! The kernels see them through the generated module `constants.wgsl`
//! ([`wgsl`]), which `layout.wgsl` imports.

/// Colliders tested against one clump (the first ones by index whose sphere
/// meets the clump's).
pub const MAX_TOUCHING: u32 = 8;
/// Metres outside the bounding sphere a vertex lands.
pub const SPHERE_SKIN: f32 = 1e-3;
/// Metres the free vertices stay above the ground (the heightfield under
/// them, or the plane through the clump's root: [`crate::sim::ground`]).
pub const GROUND_CLEARANCE: f32 = 0.01;
/// Metres outside a collider's surface (by its distance volume) a pushed
/// vertex lands.
pub const VOLUME_SKIN: f32 = 1e-3;
/// Newton steps onto a distance volume's surface a pushed vertex takes at most.
pub const VOLUME_STEPS: u32 = 4;
/// Fraction of a clump's height its quad reaches below the root, so the
/// card's lower edge is hidden in the ground on slopes too.
pub const ROOT_SINK: f32 = 0.12;
/// Finest mip levels a trimmed billboard's outline contains; the quad pass
/// draws the outline only where it estimates a finer level than this.
pub const TRIM_MAX_LOD: u32 = 3;
/// Vertices of a trimmed billboard's outline polygon.
pub const OUTLINE_VERTICES: u32 = 8;
/// Distance stored where a cube-map face sees no surface.
pub const EMPTY_TEXEL: f32 = 1e9;
/// Sentinel for "no refined mesh" in a clump's slot.
pub const NO_SLOT: u32 = u32::MAX;
/// `TileRecord::first` of a streamed field's vacant tile slot: the cull
/// kernel skips it (no state written, nothing counted).
pub const VACANT_TILE: u32 = u32::MAX;
/// Width of the distance LOD's dithered fade in threshold units.
pub const LOD_FADE_BAND: f32 = 0.15;
/// Half the levels of a clump's octahedral up-vector code per axis (an odd
/// number of levels, 2 * 511 + 1, so +y is exact).
pub const OCT_HALF: f32 = 511.0;
/// Steps of a clump's yaw in a turn (12 bits).
pub const YAW_STEPS: f32 = 4096.0;
/// Steps of a ground-mesh candidate's barycentric coordinates (12 bits).
pub const BARY_STEPS: u32 = 4096;
/// Sub-texel steps of a ground-mesh triangle's map coordinates.
pub const MAP_SUBTEXELS: u32 = 16;

/// Levels of detail of a refined mesh (`refined_lod.wgsl`).
pub const REFINED_LEVELS: u32 = 5;

/// Metres per step of a mow cap (the upper 16 bits of a layout word:
/// 0 not mowed, else a clump is at most `(code - 1) * MOW_STEP` tall).
pub const MOW_STEP: f32 = 0.01;

/// Stage bits of the cull kernel (`CullParams::stages`).
pub mod stage {
    /// Tiles outside the view frustum.
    pub const TILE_FRUSTUM: u32 = 1;
    /// Tiles behind the occluders (hierarchical depth).
    pub const OCCLUSION: u32 = 2;
    /// Clumps outside the view frustum.
    pub const CLUMP_FRUSTUM: u32 = 4;
    /// Quads seen edge-on.
    pub const EDGE_ON: u32 = 8;
    /// Distance LOD.
    pub const LOD: u32 = 16;
}

/// A tile's state after the cull kernel.
pub mod tile_state {
    /// Outside the frustum.
    pub const CULLED_FRUSTUM: u32 = 0;
    /// Behind the occluders.
    pub const OCCLUDED: u32 = 1;
    /// Drawn (its clumps tested).
    pub const VISIBLE: u32 = 2;
}

/// Every shared constant as (WGSL name, value).
pub fn all() -> Vec<(&'static str, Value)> {
    use Value::{F32, U32};
    vec![
        ("MAX_TOUCHING", U32(MAX_TOUCHING)),
        ("SPHERE_SKIN", F32(SPHERE_SKIN)),
        ("GROUND_CLEARANCE", F32(GROUND_CLEARANCE)),
        ("VOLUME_SKIN", F32(VOLUME_SKIN)),
        ("VOLUME_STEPS", U32(VOLUME_STEPS)),
        ("ROOT_SINK", F32(ROOT_SINK)),
        ("TRIM_MAX_LOD", U32(TRIM_MAX_LOD)),
        ("OUTLINE_VERTICES", U32(OUTLINE_VERTICES)),
        ("EMPTY_TEXEL", F32(EMPTY_TEXEL)),
        ("NO_SLOT", U32(NO_SLOT)),
        ("LOD_FADE_BAND", F32(LOD_FADE_BAND)),
        ("VACANT_TILE", U32(VACANT_TILE)),
        ("OCT_HALF", F32(OCT_HALF)),
        ("YAW_STEPS", F32(YAW_STEPS)),
        ("BARY_STEPS", U32(BARY_STEPS)),
        ("MAP_SUBTEXELS", U32(MAP_SUBTEXELS)),
        ("MOW_STEP", F32(MOW_STEP)),
        ("REFINED_LEVELS", U32(REFINED_LEVELS)),
        ("CULL_TILE_FRUSTUM", U32(stage::TILE_FRUSTUM)),
        ("CULL_OCCLUSION", U32(stage::OCCLUSION)),
        ("CULL_CLUMP_FRUSTUM", U32(stage::CLUMP_FRUSTUM)),
        ("CULL_EDGE_ON", U32(stage::EDGE_ON)),
        ("CULL_LOD", U32(stage::LOD)),
        ("TILE_CULLED_FRUSTUM", U32(tile_state::CULLED_FRUSTUM)),
        ("TILE_OCCLUDED", U32(tile_state::OCCLUDED)),
        ("TILE_VISIBLE", U32(tile_state::VISIBLE)),
    ]
}

/// A constant's value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    /// `u32`.
    U32(u32),
    /// `f32`.
    F32(f32),
}

/// The generated module `constants.wgsl`.
pub fn wgsl() -> String {
    let mut s = String::from("// Generated from sward::shaders::constants: edit the Rust side.\n");
    for (name, v) in all() {
        match v {
            Value::U32(x) => s.push_str(&format!("const {name}: u32 = {x}u;\n")),
            Value::F32(x) => s.push_str(&format!("const {name}: f32 = {x:e};\n")),
        }
    }
    s
}
