//! Keep-out volumes (issue 18): boxes, capsules and closed meshes inside
//! which no grass is generated. The scene's static meshes are keep-out
//! volumes too, so one mechanism serves rocks, walls and buildings: over a
//! heightfield the extent map is cleared wherever a point just above the
//! ground lies inside a volume ([`super::Scene::apply_keep_out`], or at run
//! time an erase edit of the volume); on a ground mesh the volumes' surfaces
//! block the generator's sky test.

use crate::base::collider::{ColliderMesh, RigidTransform};
use crate::base::geom::{hits_meshes, Aabb, Occluders};
use crate::{Error, Result};
use glam::{Quat, Vec3};

/// Height above the ground at which a texel is tested against the volumes:
/// low enough that a rock resting on the ground keeps grass out from under
/// its rim, high enough that a volume merely touching the ground does not.
pub const TEST_HEIGHT: f32 = 0.15;

/// How far a clump's root may lie from the centre of the map texel its
/// candidate cell reads: half the texel's diagonal plus the cell's (a cell
/// reads the texel under its lower corner; its root lies in the cell).
/// Boxes and capsules grown by it keep every root out.
pub fn root_reach(texel: glam::Vec2, cell: glam::Vec2) -> f32 {
    0.5 * texel.length() + cell.length()
}

/// A volume no grass grows in.
#[derive(Clone, Debug, PartialEq)]
pub enum KeepOut {
    /// A box turned by `yaw` radians about +y.
    Box {
        /// Centre, world metres.
        center: Vec3,
        /// Half its size along its own axes.
        half_extents: Vec3,
        /// Rotation about +y, radians.
        yaw: f32,
    },
    /// The points within `radius` of the segment from `a` to `b`.
    Capsule {
        /// One end of the axis.
        a: Vec3,
        /// The other end.
        b: Vec3,
        /// Radius, metres.
        radius: f32,
    },
    /// A closed triangle mesh, placed in the world (made by [`KeepOut::mesh`]).
    Mesh(MeshVolume),
}

/// A closed mesh as a keep-out volume: its world triangles and bounds.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshVolume {
    /// Name, for errors and logs.
    pub name: String,
    occluders: Occluders,
    bounds: Aabb,
}

impl KeepOut {
    /// The closed mesh `name` placed by `transform`.
    pub fn mesh(name: &str, mesh: &ColliderMesh, transform: &RigidTransform) -> Result<Self> {
        transform.validate()?;
        let m = transform.matrix();
        let triangles: Vec<Vec3> = mesh
            .indices
            .iter()
            .map(|&i| m.transform_point3(mesh.positions[i as usize]))
            .collect();
        let (c, r) = mesh.bounding_sphere();
        let occluders = Occluders {
            spheres: vec![(m.transform_point3(c), r * transform.scale + 1e-3)],
            ranges: vec![(0, triangles.len() as u32 / 3)],
            triangles,
        };
        let bounds = Aabb::of_points(&occluders.triangles);
        Ok(Self::Mesh(MeshVolume {
            name: name.to_string(),
            occluders,
            bounds,
        }))
    }

    /// The volume grown by `margin` metres on every side (boxes and
    /// capsules; a mesh stays as it is: its texels are tested at their
    /// centres).
    pub fn grown(&self, margin: f32) -> KeepOut {
        match self {
            KeepOut::Box {
                center,
                half_extents,
                yaw,
            } => KeepOut::Box {
                center: *center,
                half_extents: *half_extents + margin,
                yaw: *yaw,
            },
            KeepOut::Capsule { a, b, radius } => KeepOut::Capsule {
                a: *a,
                b: *b,
                radius: radius + margin,
            },
            KeepOut::Mesh(m) => KeepOut::Mesh(m.clone()),
        }
    }

    /// Rejects non-finite numbers and sizes that are not positive.
    pub fn validate(&self) -> Result<()> {
        let bad = |why: String| Err(Error::invalid("keep-out volume", why));
        match self {
            KeepOut::Box {
                center,
                half_extents,
                yaw,
            } => {
                if !(center.is_finite() && yaw.is_finite()) {
                    return bad(format!("box at {center} (yaw {yaw}) is not finite"));
                }
                if !(half_extents.is_finite() && half_extents.min_element() > 0.0) {
                    return bad(format!("box half extents {half_extents} must be finite and > 0"));
                }
            }
            KeepOut::Capsule { a, b, radius } => {
                if !(a.is_finite() && b.is_finite()) {
                    return bad(format!("capsule axis {a} to {b} is not finite"));
                }
                if !(radius.is_finite() && *radius > 0.0) {
                    return bad(format!("capsule radius {radius} must be finite and > 0"));
                }
            }
            KeepOut::Mesh(m) => {
                if m.occluders.triangles.is_empty() {
                    return bad(format!("mesh {} has no triangles", m.name));
                }
            }
        }
        Ok(())
    }

    /// World bounds.
    pub fn bounds(&self) -> Aabb {
        match self {
            KeepOut::Box {
                center,
                half_extents,
                yaw,
            } => {
                let r = Quat::from_rotation_y(*yaw);
                let e = (r * Vec3::new(half_extents.x, 0.0, 0.0)).abs()
                    + Vec3::new(0.0, half_extents.y, 0.0)
                    + (r * Vec3::new(0.0, 0.0, half_extents.z)).abs();
                Aabb {
                    min: *center - e,
                    max: *center + e,
                }
            }
            KeepOut::Capsule { a, b, radius } => Aabb {
                min: a.min(*b) - *radius,
                max: a.max(*b) + *radius,
            },
            KeepOut::Mesh(m) => m.bounds,
        }
    }

    /// Whether `p` lies inside the volume.
    pub fn contains(&self, p: Vec3) -> bool {
        match self {
            KeepOut::Box {
                center,
                half_extents,
                yaw,
            } => {
                let local = Quat::from_rotation_y(-*yaw) * (p - *center);
                local.abs().cmple(*half_extents).all()
            }
            KeepOut::Capsule { a, b, radius } => {
                let ab = *b - *a;
                let t = if ab.length_squared() > 0.0 {
                    ((p - *a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                p.distance_squared(*a + ab * t) <= radius * radius
            }
            KeepOut::Mesh(m) => {
                // Inside a closed mesh every direction hits it; test a few.
                m.bounds.contains_point(p)
                    && [Vec3::X, Vec3::NEG_X, Vec3::Z, Vec3::NEG_Z, Vec3::Y]
                        .iter()
                        .all(|&d| hits_meshes(&m.occluders, p, d))
            }
        }
    }

    /// Its surface as world triangles (three corners each), for the sky
    /// test of a ground mesh's generator.
    pub fn triangles(&self) -> Result<Vec<Vec3>> {
        let (mesh, m) = match self {
            KeepOut::Box {
                center,
                half_extents,
                yaw,
            } => (
                ColliderMesh::cuboid(*half_extents)?,
                glam::Mat4::from_rotation_translation(Quat::from_rotation_y(*yaw), *center),
            ),
            KeepOut::Capsule { a, b, radius } => {
                let axis = *b - *a;
                let half = 0.5 * axis.length();
                // The capsule mesh's axis is +y.
                let r = Quat::from_rotation_arc(Vec3::Y, axis.normalize_or(Vec3::Y));
                (
                    ColliderMesh::capsule(*radius, half, 16)?,
                    glam::Mat4::from_rotation_translation(r, (*a + *b) * 0.5),
                )
            }
            KeepOut::Mesh(v) => return Ok(v.occluders.triangles.clone()),
        };
        Ok(mesh
            .indices
            .iter()
            .map(|&i| m.transform_point3(mesh.positions[i as usize]))
            .collect())
    }
}
