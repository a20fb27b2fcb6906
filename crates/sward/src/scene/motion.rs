//! Scripted colliders of a scene: a built-in shape or any mesh moved along
//! a keyframed ground path, rolling or sliding.

use crate::base::collider::{ColliderMesh, RigidTransform};
use crate::scene::Terrain;
use crate::Result;
use glam::{Quat, Vec2, Vec3};

/// A collider shape: built in, or any triangle mesh (paper §5: arbitrary
/// objects), in object space.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// Sphere of a radius.
    Sphere {
        /// Radius (m).
        radius: f32,
    },
    /// Box of half extents.
    Box {
        /// Half extents (m).
        half: Vec3,
    },
    /// Capsule along y.
    Capsule {
        /// Radius (m).
        radius: f32,
        /// Half the length of the straight part (m).
        half_length: f32,
    },
    /// Torus lying flat: ring and tube radius.
    Torus {
        /// Ring radius (m).
        major: f32,
        /// Tube radius (m).
        minor: f32,
    },
    /// A mesh, e.g. from an OBJ file (shared, not copied, between clones).
    Mesh(std::sync::Arc<ColliderMesh>),
}

impl Shape {
    /// The triangle mesh.
    pub fn mesh(&self) -> Result<ColliderMesh> {
        match self {
            &Shape::Sphere { radius } => ColliderMesh::sphere(radius, 16),
            &Shape::Box { half } => ColliderMesh::cuboid(half),
            &Shape::Capsule { radius, half_length } => ColliderMesh::capsule(radius, half_length, 12),
            &Shape::Torus { major, minor } => ColliderMesh::torus(major, minor, 16),
            Shape::Mesh(mesh) => Ok(mesh.as_ref().clone()),
        }
    }

    /// Signed distance (m) of object-space point `p` to the exact shape,
    /// negative inside; the benchmarks measure penetration with it.
    pub fn signed_distance(&self, p: Vec3) -> f32 {
        match *self {
            Shape::Mesh(ref mesh) => mesh.signed_distance(p),
            Shape::Sphere { radius } => p.length() - radius,
            Shape::Box { half } => {
                let q = p.abs() - half;
                q.max(Vec3::ZERO).length() + q.max_element().min(0.0)
            }
            Shape::Capsule { radius, half_length } => {
                let y = p.y.clamp(-half_length, half_length);
                (p - Vec3::new(0.0, y, 0.0)).length() - radius
            }
            Shape::Torus { major, minor } => {
                let ring = Vec2::new(p.x, p.z).length() - major;
                Vec2::new(ring, p.y).length() - minor
            }
        }
    }

    /// Height of the centre above the ground when resting on it.
    pub fn rest_height(&self) -> f32 {
        match *self {
            // The lowest vertex rests on the ground.
            Shape::Mesh(ref mesh) => -mesh.positions.iter().map(|p| p.y).fold(f32::INFINITY, f32::min),
            Shape::Sphere { radius } => radius,
            Shape::Box { half } => half.y,
            Shape::Capsule { radius, half_length } => radius + half_length,
            Shape::Torus { minor, .. } => minor,
        }
    }
}

/// How a collider moves along its path (`motion = "roll"` or `"slide"` in
/// a scene file).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Motion {
    /// Rolls without slipping (a ball): rotation follows the distance travelled.
    #[default]
    Roll,
    /// Slides, turned to face along the path (dragged).
    Slide,
}

/// A collider that follows ground keyframes `(time s, x, z)`, resting on the terrain.
#[derive(Clone, Debug, PartialEq)]
pub struct ScriptedCollider {
    /// Name, for logs.
    pub name: String,
    /// The shape.
    pub shape: Shape,
    /// Rolling or sliding.
    pub motion: Motion,
    /// Keyframes, increasing in time.
    pub keys: Vec<(f32, Vec2)>,
    /// Extra height of the centre over its resting height (negative sinks it into the ground).
    pub lift: f32,
    /// Uniform scale of the shape.
    pub scale: f32,
}

impl ScriptedCollider {
    fn ground(&self, t: f32) -> Vec2 {
        let k = &self.keys;
        if t <= k[0].0 {
            return k[0].1;
        }
        for w in k.windows(2) {
            if t <= w[1].0 {
                let f = (t - w[0].0) / (w[1].0 - w[0].0).max(1e-6);
                return w[0].1.lerp(w[1].1, f);
            }
        }
        k[k.len() - 1].1
    }

    /// Ground distance travelled by time `t`: the path is straight between
    /// keys, so the lengths of the segments passed and of the current
    /// one's part (exact, and O(keys) for a herd of thousands).
    fn travelled(&self, t: f32) -> f32 {
        let mut d = 0.0;
        for w in self.keys.windows(2) {
            if t <= w[0].0 {
                break;
            }
            let end = if t < w[1].0 { self.ground(t) } else { w[1].1 };
            d += w[0].1.distance(end);
        }
        d
    }

    /// The transform at time `t` on `terrain`.
    pub fn transform(&self, terrain: &Terrain, t: f32) -> RigidTransform {
        let p = self.ground(t);
        let ahead = self.ground(t + 0.05) - self.ground((t - 0.05).max(0.0));
        let dir = ahead.try_normalize().unwrap_or(Vec2::X);
        let rest = self.shape.rest_height() * self.scale;
        let y = terrain.height(p) + rest + self.lift;
        let rotation = match self.motion {
            Motion::Roll => {
                let r = rest.max(1e-3);
                let axis = Vec3::Y.cross(Vec3::new(dir.x, 0.0, dir.y)).normalize_or(Vec3::Z);
                Quat::from_axis_angle(axis, self.travelled(t) / r)
            }
            Motion::Slide => Quat::from_rotation_y(-dir.y.atan2(dir.x)),
        };
        RigidTransform {
            rotation,
            translation: Vec3::new(p.x, y, p.y),
            scale: self.scale,
        }
    }
}
