//! Rust mirrors of the visibility passes' GPU structs (`shaders/cull.wgsl`).

/// Mirrors `struct TileRecord` in `shaders/cull.wgsl`: one octree leaf.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct TileRecord {
    /// Lower corner of the tile's bounds.
    pub bounds_min: [f32; 3],
    /// First clump of the tile.
    pub first: u32,
    /// Upper corner of the tile's bounds.
    pub bounds_max: [f32; 3],
    /// Clumps in the tile.
    pub count: u32,
}

pub use crate::shaders::constants::stage;

/// Mirrors `struct CullParams` in `shaders/cull.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct CullParams {
    /// Frustum planes (inward normal, offset).
    pub planes: [[f32; 4]; 6],
    /// Level-0 size of the depth pyramid.
    pub hiz_size: [u32; 2],
    /// Levels of the depth pyramid.
    pub hiz_levels: u32,
    /// Tiles in the tile buffer.
    pub tile_count: u32,
    /// [`stage`] bits.
    pub stages: u32,
    /// Edge-on threshold on |cos(normal, view ray)|.
    pub edge_cos: f32,
    /// Metres added to every bounding sphere.
    pub margin: f32,
    /// Slots of the refined-mesh pool.
    pub capacity: u32,
    /// 1 when the host's depth is reverse-Z (1 near, 0 far); the pyramid is
    /// stored standard either way.
    pub reverse_z: u32,
    /// Pixels a refined mesh's segment may span (`refined_lod.wgsl`; 0:
    /// every refined mesh at its full level).
    pub refined_segment_px: f32,
    /// The refined grid: rows (bits 0..7), columns (8..15) and the full
    /// level's patch samples per cell side (16..23).
    pub refined_grid: u32,
    /// The frame's height in pixels.
    pub viewport_height: f32,
}

/// Mirrors `struct CullCounters` in `shaders/cull.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct CullCounters {
    /// Tiles that passed the tile tests.
    pub tiles_visible: u32,
    /// Tiles outside the frustum.
    pub tiles_frustum: u32,
    /// Tiles behind the occluders.
    pub tiles_occluded: u32,
    /// Clumps of the visible tiles.
    pub clumps_tested: u32,
    /// Of those, deformed (drawn as refined meshes).
    pub clumps_deformed: u32,
    /// Faded out by the distance LOD.
    pub clumps_distance: u32,
    /// Outside the frustum.
    pub clumps_frustum: u32,
    /// Seen edge-on.
    pub clumps_edge_on: u32,
    /// Drawn as quads.
    pub clumps_drawn: u32,
    /// Used pool slots tested.
    pub refined_tested: u32,
    /// Refined meshes outside the frustum.
    pub refined_culled: u32,
    /// Refined meshes drawn.
    pub refined_drawn: u32,
}

/// Mirrors `struct DrawArgs` in `shaders/cull.wgsl` (wgpu's `DrawIndirectArgs`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct DrawArgs {
    /// Vertices per instance.
    pub vertex_count: u32,
    /// Instances, appended to by the cull kernel.
    pub instance_count: u32,
    /// First vertex.
    pub first_vertex: u32,
    /// First instance.
    pub first_instance: u32,
}

pub use crate::shaders::constants::tile_state;
