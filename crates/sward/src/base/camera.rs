//! Cameras and view frusta.

use crate::base::geom::Aabb;
use glam::{Mat4, Vec3, Vec4};

/// A perspective camera, y up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Eye position.
    pub eye: Vec3,
    /// Point looked at.
    pub target: Vec3,
    /// Vertical field of view, radians.
    pub fov_y: f32,
    /// Near plane distance.
    pub near: f32,
    /// Far plane distance.
    pub far: f32,
}

impl Camera {
    /// A camera at `eye` looking at `target` with a 50° field of view.
    pub fn look_at(eye: Vec3, target: Vec3) -> Self {
        Self {
            eye,
            target,
            fov_y: 50f32.to_radians(),
            near: 0.1,
            far: 400.0,
        }
    }

    /// Checks that the camera is usable (finite, eye != target, near < far).
    pub fn validate(&self) -> crate::Result<()> {
        let ok = self.eye.is_finite()
            && self.target.is_finite()
            && self.eye.distance_squared(self.target) > 1e-10
            && self.fov_y > 0.0
            && self.fov_y < std::f32::consts::PI
            && self.near > 0.0
            && self.far > self.near;
        if ok {
            Ok(())
        } else {
            Err(crate::Error::invalid("camera", format!("{self:?}")))
        }
    }

    /// View matrix (right-handed, y up; z up when looking straight down).
    pub fn view(&self) -> Mat4 {
        let up = if (self.target - self.eye).normalize().y.abs() > 0.999 {
            Vec3::Z
        } else {
            Vec3::Y
        };
        glam::camera::rh::view::look_at_mat4(self.eye, self.target, up)
    }

    /// Projection for `aspect` = width / height, depth 0 (near) to 1 (far).
    pub fn proj(&self, aspect: f32) -> Mat4 {
        glam::camera::rh::proj::directx::perspective(self.fov_y, aspect, self.near, self.far)
    }

    /// View-projection matrix for `aspect` = width / height (depth 0..1).
    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        self.proj(aspect) * self.view()
    }
}

/// Six planes (inward normals) of a view frustum.
#[derive(Clone, Copy, Debug)]
pub struct Frustum {
    planes: [Vec4; 6],
}

impl Frustum {
    /// Planes of the clip volume of `view_proj` (Gribb & Hartmann), depth 0..1.
    ///
    /// Works for both depth conventions (standard and reverse-Z: the pair
    /// z >= 0, z <= w is the same planes in either order) and for infinite
    /// far planes, whose degenerate plane (zero normal) becomes one that
    /// every point passes.
    pub fn from_view_proj(m: Mat4) -> Self {
        let r = [m.row(0), m.row(1), m.row(2), m.row(3)];
        let planes = [r[3] + r[0], r[3] - r[0], r[3] + r[1], r[3] - r[1], r[2], r[3] - r[2]].map(|p| {
            let len = p.truncate().length();
            if len > 1e-6 * p.w.abs().max(1.0) {
                p / len
            } else {
                // At infinity: w > 0 in front of the eye, so always inside.
                Vec4::new(0.0, 0.0, 0.0, 1.0)
            }
        });
        Self { planes }
    }

    /// The planes: inward unit normal (xyz) and offset (w).
    pub fn planes(&self) -> [Vec4; 6] {
        self.planes
    }

    /// The frustum grown by `margin` metres on every side.
    pub fn expanded(&self, margin: f32) -> Self {
        Self {
            planes: self.planes.map(|p| p + Vec4::new(0.0, 0.0, 0.0, margin)),
        }
    }

    /// Whether the box is at least partly inside (conservative).
    pub fn intersects(&self, b: &Aabb) -> bool {
        self.planes.iter().all(|p| {
            let n = p.truncate();
            let positive = Vec3::select(n.cmpge(Vec3::ZERO), b.max, b.min);
            n.dot(positive) + p.w >= 0.0
        })
    }

    /// Whether the box is entirely inside.
    pub fn contains(&self, b: &Aabb) -> bool {
        self.planes.iter().all(|p| {
            let n = p.truncate();
            let negative = Vec3::select(n.cmpge(Vec3::ZERO), b.min, b.max);
            n.dot(negative) + p.w >= 0.0
        })
    }
}
