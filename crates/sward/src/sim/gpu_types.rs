//! Rust mirrors of the collision system's GPU structs (`shaders/collision.wgsl`).

use crate::base::wind::WindUniform;

/// Mirrors `struct Collider` in `shaders/collision.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ColliderGpu {
    /// World from object (rigid, optionally uniformly scaled).
    pub world_from_object: [[f32; 4]; 4],
    /// Object from world.
    pub object_from_world: [[f32; 4]; 4],
    /// World bounding sphere: centre, radius.
    pub sphere: [f32; 4],
    /// Object-space cube of the distance cube map: centre, half edge.
    pub cube: [f32; 4],
    /// Slot of its shape: the cube map is layers `6 * map .. 6 * map + 6`,
    /// the distance volume (unless fine) the volume texture's slot `map`.
    pub map: u32,
    /// 1 + its distance volume's slot in the fine volume texture; 0: none.
    pub fine_volume: u32,
    /// Voxels per side of its distance volume.
    pub volume_resolution: u32,
    /// Padding.
    pub _pad: u32,
}

impl ColliderGpu {
    /// The record of a removed collider: its sphere's radius is so negative
    /// that no clump's sphere meets it (`distance < r + radius` never holds).
    pub const REMOVED: ColliderGpu = ColliderGpu {
        world_from_object: IDENTITY,
        object_from_world: IDENTITY,
        sphere: [0.0, 0.0, 0.0, -f32::MAX],
        cube: [0.0, 0.0, 0.0, 1.0],
        map: 0,
        fine_volume: 0,
        volume_resolution: 8,
        _pad: 0,
    };
}

const IDENTITY: [[f32; 4]; 4] = [
    [1.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
    [0.0, 0.0, 0.0, 1.0],
];

/// Mirrors `struct SimParams` in `shaders/collision.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct SimParams {
    /// Wind of this frame.
    pub wind: WindUniform,
    /// Refined mesh rows (along the height).
    pub rows: u32,
    /// Refined mesh columns (along the width).
    pub cols: u32,
    /// Spring sweeps per frame (§5.4).
    pub spring_iterations: u32,
    /// Frame number.
    pub frame: u32,
    /// Spring stiffness k in [0, 1], eq. (6).
    pub stiffness: f32,
    /// Time step of this frame, seconds.
    pub dt: f32,
    /// Seconds from the last contact to full recovery.
    pub recover_duration: f32,
    /// 0 = frame-rate independent, 1 = eq. (8) as published.
    pub recover_mode: u32,
    /// Colliders in the collider buffer.
    pub collider_count: u32,
    /// Texels per cube-map face side.
    pub cube_resolution: u32,
    /// Slots in the pool.
    pub capacity: u32,
    /// Work chunks of this dispatch.
    pub chunk_count: u32,
    /// 0 = distance cube maps (the paper), 1 = bounding spheres (baseline),
    /// 2 = distance volumes.
    pub collider_model: u32,
    /// The simulation clock (s, the sum of the steps' dt): lasting trails' time.
    pub clock: f32,
    /// 1: a clump leaving contact (or getting no slot) keeps a lasting trail
    /// instead of recovering in its slot ([`crate::field::trail`]).
    pub lasting_trails: u32,
    /// Voxels per side of the distance volumes.
    pub volume_resolution: u32,
    /// Lower corner (x, z) of the heightfield the collision keeps vertices
    /// above ([`crate::sim::ground`]).
    pub ground_min: [f32; 2],
    /// Its size in metres.
    pub ground_size: [f32; 2],
    /// Its samples per side.
    pub ground_res: [u32; 2],
    /// 1: that heightfield is the ground; 0: the plane through each clump's
    /// root across its up vector.
    pub ground: u32,
    /// Padding.
    pub _pad_ground: u32,
}

/// Mirrors `struct SlotInfo` in `shaders/collision.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct SlotInfo {
    /// Owning clump, or `NO_SLOT` when the slot is free.
    pub clump: u32,
    /// Frame of the last contact.
    pub last_hit: u32,
    /// Recover time left in [0, 1].
    pub recover: f32,
    /// Padding.
    pub _pad: u32,
}

/// Mirrors `struct PoolCounters` in `shaders/collision.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct PoolCounters {
    /// Free slots on the free stack.
    pub free_count: i32,
    /// Contacts that found the pool full, since the last reset.
    pub overflow: u32,
    /// One past the highest slot ever handed out.
    pub high_water: u32,
    /// Clumps in contact this frame.
    pub contacts: u32,
}
