//! Colliders: any entity with a [`Mesh3d`] and a [`GrassCollider`] pushes
//! the grass. Its mesh becomes a sward collider mesh once (welded, checked
//! closed), its [`GlobalTransform`] moves it every frame, and removing the
//! component or despawning the entity removes it.

use bevy::math::I64Vec3;
use bevy::mesh::{Indices, PrimitiveTopology, VertexAttributeValues};
use bevy::prelude::*;
use bevy::transform::TransformSystems;
use std::collections::{HashMap, HashSet};
use std::sync::Arc;
use sward::base::collider::ColliderMesh;

/// Makes the entity's [`Mesh3d`] a collider of the grass. The mesh must be
/// a closed triangle mesh (Bevy's primitive solids are); the transform must
/// be rigid with one uniform scale. An entity whose mesh is not is skipped
/// with a warning naming it.
#[derive(Component, Clone, Copy, Debug, Default)]
pub struct GrassCollider;

/// This frame's collider changes, extracted to the render world.
#[derive(Resource, Default, Clone)]
pub(crate) struct ColliderFrame {
    /// Colliders whose mesh became ready this frame, with their names for logs.
    pub added: Vec<(Entity, String, Arc<ColliderMesh>)>,
    /// World from object of every live collider.
    pub transforms: Vec<(Entity, Mat4)>,
    /// Colliders removed or despawned this frame.
    pub removed: Vec<Entity>,
}

/// What the main world knows of the colliders it has seen.
#[derive(Resource, Default)]
struct ColliderBook {
    live: HashSet<Entity>,
    skipped: HashSet<Entity>,
}

pub(crate) fn build(app: &mut App) {
    app.init_resource::<ColliderFrame>()
        .init_resource::<ColliderBook>()
        .add_systems(PostUpdate, track_colliders.after(TransformSystems::Propagate));
}

fn track_colliders(
    mut frame: ResMut<ColliderFrame>,
    mut book: ResMut<ColliderBook>,
    meshes: Res<Assets<Mesh>>,
    colliders: Query<(Entity, Option<&Mesh3d>, &GlobalTransform, Option<&Name>), With<GrassCollider>>,
    mut removed: RemovedComponents<GrassCollider>,
) {
    let ColliderFrame {
        added,
        transforms,
        removed: gone,
    } = &mut *frame;
    added.clear();
    transforms.clear();
    gone.clear();
    for e in removed.read() {
        if book.live.remove(&e) {
            gone.push(e);
        }
        book.skipped.remove(&e);
    }
    for (e, mesh3d, transform, name) in &colliders {
        if book.skipped.contains(&e) {
            continue;
        }
        if !book.live.contains(&e) {
            let label = entity_label(e, name);
            let mesh = match mesh3d {
                Some(m) => match meshes.get(&m.0) {
                    Some(mesh) => collider_mesh(&label, mesh),
                    None => continue, // not loaded yet
                },
                None => Err("is missing: the entity has no Mesh3d".to_string()),
            };
            match mesh {
                Ok(mesh) => {
                    book.live.insert(e);
                    added.push((e, label, Arc::new(mesh)));
                }
                Err(reason) => {
                    warn!("sward: GrassCollider on {label} is skipped: its mesh {reason}");
                    book.skipped.insert(e);
                    continue;
                }
            }
        }
        transforms.push((e, transform.to_matrix()));
    }
}

fn entity_label(e: Entity, name: Option<&Name>) -> String {
    match name {
        Some(n) => format!("entity {e} \"{n}\""),
        None => format!("entity {e}"),
    }
}

/// A Bevy mesh as a sward collider mesh: its triangles with vertices at
/// equal positions welded (Bevy's solids split them at UV seams), checked
/// closed. The error says what is wrong ("has no positions", "is open:
/// ...").
pub fn collider_mesh(name: &str, mesh: &Mesh) -> Result<ColliderMesh, String> {
    if mesh.primitive_topology() != PrimitiveTopology::TriangleList {
        return Err(format!(
            "is a {:?} mesh, not a triangle list",
            mesh.primitive_topology()
        ));
    }
    let positions = match mesh.try_attribute(Mesh::ATTRIBUTE_POSITION) {
        Ok(VertexAttributeValues::Float32x3(p)) if !p.is_empty() => p,
        Ok(_) => return Err("has no positions (or not as 3 floats)".into()),
        Err(e) => return Err(format!("has no positions: {e}")),
    };
    let indices: Vec<u32> = match mesh.try_indices() {
        Ok(Indices::U16(i)) => i.iter().map(|&i| i as u32).collect(),
        Ok(Indices::U32(i)) => i.clone(),
        Err(_) => (0..positions.len() as u32).collect(),
    };
    let (positions, indices) = weld(positions, &indices);
    // Triangles whose corners welded together have no area and no edges.
    let indices: Vec<u32> = indices
        .chunks_exact(3)
        .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
        .flatten()
        .copied()
        .collect();
    let mesh = ColliderMesh::new(name, positions, indices).map_err(|e| format!("is not a valid collider: {e}"))?;
    match mesh.open_edges() {
        0 => Ok(mesh),
        open => Err(format!("is not a closed triangle mesh: {open} edges border a hole")),
    }
}

/// Merges vertices closer than a hundred-thousandth of the mesh's size, so
/// that seams split for texture coordinates do not read as holes.
fn weld(positions: &[[f32; 3]], indices: &[u32]) -> (Vec<Vec3>, Vec<u32>) {
    let points: Vec<Vec3> = positions.iter().map(|&p| Vec3::from(p)).collect();
    let (lo, hi) = points
        .iter()
        .fold((Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)), |(lo, hi), &p| {
            (lo.min(p), hi.max(p))
        });
    let tolerance = ((hi - lo).max_element() * 1e-5).max(f32::MIN_POSITIVE);
    let cell_of = |p: Vec3| ((p - lo) / tolerance).floor().as_i64vec3();
    // Welded vertices by grid cell; a point is matched in its cell's 3x3x3 block.
    let mut grid: HashMap<I64Vec3, Vec<u32>> = HashMap::new();
    let mut welded: Vec<Vec3> = Vec::new();
    let mut remap = Vec::with_capacity(points.len());
    for &p in &points {
        let c = cell_of(p);
        let near = (-1..=1)
            .flat_map(|x| (-1..=1).flat_map(move |y| (-1..=1).map(move |z| c + I64Vec3::new(x, y, z))))
            .filter_map(|k| grid.get(&k))
            .flatten()
            .copied()
            .find(|&i| welded[i as usize].distance(p) <= tolerance);
        let index = near.unwrap_or_else(|| {
            welded.push(p);
            let i = welded.len() as u32 - 1;
            grid.entry(c).or_default().push(i);
            i
        });
        remap.push(index);
    }
    let indices = indices
        .iter()
        .map(|&i| remap.get(i as usize).copied().unwrap_or(u32::MAX))
        .collect();
    (welded, indices)
}
