//! Collider shapes: the distinct meshes behind the colliders, each with one
//! distance cube map (6 layers of the array) and its GPU buffers. The map
//! lives in object space (eq. (1) moves the tested vertex there), so every
//! rigid collider of the same mesh — a herd of one capsule at several
//! scales — shares one map: the layer count grows with the shapes, not with
//! the colliders.

use crate::base::collider::ColliderMesh;
use glam::Vec3;
use std::collections::HashMap;

/// One distinct mesh, its cube map's slot (`index`) and its users.
pub struct ColliderShape {
    /// The object-space mesh.
    pub mesh: ColliderMesh,
    /// Object-space bounding cube of the map: centre, half edge.
    pub cube: (Vec3, f32),
    /// Object-space bounding sphere: centre, radius.
    pub sphere: (Vec3, f32),
    /// Vertex buffer (cube maps and drawing).
    pub vertices: wgpu::Buffer,
    /// Index buffer.
    pub indices: wgpu::Buffer,
    /// Where its distance volume lies.
    pub volume: ShapeVolume,
    /// The cube map must be rendered (new shape).
    pub dirty: bool,
    /// Colliders using the shape.
    users: u32,
    /// Key of the dedup table; `None` for a shape of its own (an animated
    /// collider's, never shared).
    key: Option<u64>,
}

/// A shape's distance volume: its voxels per side, and its slot in the
/// fine volume texture (`None`: the volume texture's slot of the shape's
/// own index, at the coarse resolution).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ShapeVolume {
    /// Voxels per side.
    pub resolution: u32,
    /// Slot in the fine volume texture.
    pub fine_slot: Option<u32>,
}

/// The volume textures' resolutions and the fine one's slots
/// (`SimConfig::{volume_resolution, fine_volume_resolution, max_fine_shapes}`).
#[derive(Clone, Copy, Debug)]
pub struct VolumePlan {
    /// Voxels per side of the volume texture's slots.
    pub coarse: u32,
    /// Of the fine volume texture's.
    pub fine: u32,
    /// Slots of the fine volume texture.
    pub fine_slots: u32,
}

/// The shapes by cube-map slot; a freed slot is reused.
#[derive(Default)]
pub struct ShapeTable {
    slots: Vec<Option<ColliderShape>>,
    /// Content hash -> slots holding a mesh of that hash.
    by_key: HashMap<u64, Vec<u32>>,
    /// Which fine volume slots are taken.
    fine_taken: Vec<bool>,
}

/// Hash of a mesh's exact bits (positions and triangles).
fn mesh_key(mesh: &ColliderMesh) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    for p in &mesh.positions {
        p.to_array().map(f32::to_bits).hash(&mut h);
    }
    mesh.indices.hash(&mut h);
    h.finish()
}

impl ShapeTable {
    /// Slot of a shape holding exactly `mesh`, shared, or of a new one
    /// (`None` when `limit` slots are taken). `shared: false` always makes
    /// a new, unshared shape (a collider whose vertices will change).
    /// Its distance volume gets voxels of about
    /// [`super::volume::VOXEL_TARGET`]: in a fine slot while one is free,
    /// else at the coarse resolution.
    pub fn acquire(
        &mut self,
        device: &wgpu::Device,
        mesh: ColliderMesh,
        (shared, limit): (bool, u32),
        plan: VolumePlan,
    ) -> Option<u32> {
        let key = shared.then(|| mesh_key(&mesh));
        if let Some(k) = key {
            let found = self
                .by_key
                .get(&k)
                .into_iter()
                .flatten()
                .copied()
                .find(|&s| self.slots[s as usize].as_ref().is_some_and(|sh| sh.mesh == mesh));
            if let Some(s) = found {
                self.slots[s as usize].as_mut().unwrap().users += 1;
                return Some(s);
            }
        }
        let free = self.slots.iter().position(Option::is_none);
        if free.is_none() && self.slots.len() as u32 >= limit {
            return None;
        }
        let (vertices, indices) = super::upload_mesh_buffers(device, &mesh);
        let cube = mesh.bounding_cube();
        let shape = ColliderShape {
            volume: self.place_volume(cube.1, plan),
            cube,
            sphere: mesh.bounding_sphere(),
            mesh,
            vertices,
            indices,
            dirty: true,
            users: 1,
            key,
        };
        let slot = match free {
            Some(i) => {
                self.slots[i] = Some(shape);
                i
            }
            None => {
                self.slots.push(Some(shape));
                self.slots.len() - 1
            }
        } as u32;
        if let Some(k) = key {
            self.by_key.entry(k).or_default().push(slot);
        }
        Some(slot)
    }

    /// A new shape's volume: a fine slot when it wants more voxels than the
    /// coarse resolution and one is free.
    fn place_volume(&mut self, cube_half: f32, plan: VolumePlan) -> ShapeVolume {
        let coarse = ShapeVolume {
            resolution: plan.coarse,
            fine_slot: None,
        };
        let res = super::volume::shape_resolution(cube_half, plan.coarse, plan.fine);
        if res <= plan.coarse {
            return coarse;
        }
        self.fine_taken.resize(plan.fine_slots as usize, false);
        let Some(free) = self.fine_taken.iter().position(|t| !t) else {
            log::warn!(
                "no fine distance volume slot left (SimConfig::max_fine_shapes = {}): a shape of {:.2} m gets {}³ voxels",
                plan.fine_slots,
                2.0 * cube_half,
                plan.coarse
            );
            return coarse;
        };
        self.fine_taken[free] = true;
        ShapeVolume {
            resolution: res,
            fine_slot: Some(free as u32),
        }
    }

    /// Drops one user of `slot`; the last one frees it.
    pub fn release(&mut self, slot: u32) {
        let Some(shape) = self.slots.get_mut(slot as usize).and_then(Option::as_mut) else {
            return;
        };
        shape.users -= 1;
        if shape.users > 0 {
            return;
        }
        if let Some(k) = shape.key {
            if let Some(v) = self.by_key.get_mut(&k) {
                v.retain(|&s| s != slot);
                if v.is_empty() {
                    self.by_key.remove(&k);
                }
            }
        }
        if let Some(f) = shape.volume.fine_slot {
            self.fine_taken[f as usize] = false;
        }
        self.slots[slot as usize] = None;
        while self.slots.last().is_some_and(Option::is_none) {
            self.slots.pop();
        }
    }

    /// The shape in `slot`.
    pub fn get(&self, slot: u32) -> &ColliderShape {
        self.slots[slot as usize].as_ref().expect("a collider's shape is alive")
    }

    /// Shapes in use.
    pub fn count(&self) -> usize {
        self.slots.iter().flatten().count()
    }

    /// Shapes whose cube map is to be rendered, with their slots.
    pub fn dirty_mut(&mut self) -> impl Iterator<Item = (u32, &mut ColliderShape)> {
        self.slots
            .iter_mut()
            .enumerate()
            .filter_map(|(i, s)| s.as_mut().filter(|s| s.dirty).map(|s| (i as u32, s)))
    }
}
