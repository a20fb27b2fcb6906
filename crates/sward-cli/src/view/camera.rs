//! Fly camera: position plus yaw and pitch, moved by WASD/QE and turned by
//! the mouse; turned into a `sward::Camera` each frame.

use glam::{Vec2, Vec3, Vec4};
use sward::Camera;
use sward::Terrain;

/// Radians of turn per pixel of mouse motion.
const LOOK_PER_PIXEL: f32 = 0.004;
/// Pitch limit: below the 0.999 vertical cut-off where `Camera::view_proj`
/// switches its up vector, so the view never flips.
const MAX_PITCH: f32 = 1.52;
/// Lowest eye height above the terrain, metres.
const MIN_CLEARANCE: f32 = 0.15;

/// A free-flying camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlyCamera {
    /// Eye position.
    pub eye: Vec3,
    /// Heading about the up axis, radians (0 looks along +x).
    pub yaw: f32,
    /// Elevation, radians (positive looks up).
    pub pitch: f32,
    /// Flying speed, m/s.
    pub speed: f32,
    fov_y: f32,
    near: f32,
    far: f32,
}

impl FlyCamera {
    /// Starts where `c` is, looking where it looks.
    pub fn from_camera(c: &Camera) -> Self {
        let d = (c.target - c.eye).normalize_or(Vec3::X);
        Self {
            eye: c.eye,
            yaw: d.z.atan2(d.x),
            pitch: d.y.clamp(-1.0, 1.0).asin().clamp(-MAX_PITCH, MAX_PITCH),
            speed: 4.0,
            fov_y: c.fov_y,
            near: c.near,
            far: c.far,
        }
    }

    /// Unit view direction.
    pub fn forward(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        Vec3::new(cp * cy, sp, cp * sy)
    }

    /// The forward direction on the ground plane, unit.
    pub fn ground_forward(&self) -> Vec2 {
        Vec2::from_angle(self.yaw)
    }

    /// The sward camera for this frame.
    pub fn camera(&self) -> Camera {
        Camera {
            eye: self.eye,
            target: self.eye + self.forward(),
            fov_y: self.fov_y,
            near: self.near,
            far: self.far,
        }
    }

    /// Moves by `axes` (x right, y up, z forward, each -1..1) for `dt`
    /// seconds, 4x faster with `fast`, and keeps the eye above `terrain`.
    pub fn fly(&mut self, axes: Vec3, fast: bool, dt: f32, terrain: &Terrain) {
        let forward = self.forward();
        let right = forward.cross(Vec3::Y).normalize_or(Vec3::Z);
        let v = right * axes.x + Vec3::Y * axes.y + forward * axes.z;
        let speed = self.speed * if fast { 4.0 } else { 1.0 };
        self.eye += v.normalize_or_zero() * speed * dt;
        let ground = terrain.height(Vec2::new(self.eye.x, self.eye.z));
        self.eye.y = self.eye.y.max(ground + MIN_CLEARANCE);
    }

    /// Turns by a mouse motion of `dx`, `dy` pixels (right, down).
    pub fn look(&mut self, dx: f32, dy: f32) {
        self.turn(dx * LOOK_PER_PIXEL, -dy * LOOK_PER_PIXEL);
    }

    /// Turns by `yaw` and `pitch` radians (pitch positive = up).
    pub fn turn(&mut self, yaw: f32, pitch: f32) {
        self.yaw = (self.yaw + yaw).rem_euclid(std::f32::consts::TAU);
        self.pitch = (self.pitch + pitch).clamp(-MAX_PITCH, MAX_PITCH);
    }

    /// Scales the speed by 1.25 per scroll line (up = faster), 0.25 to 200 m/s.
    pub fn scroll(&mut self, lines: f32) {
        self.speed = (self.speed * 1.25f32.powf(lines)).clamp(0.25, 200.0);
    }

    /// World ray (origin, unit direction) through a pixel at `ndc` (x right,
    /// y up, -1..1) of a view with `aspect` = width / height.
    pub fn ray(&self, ndc: Vec2, aspect: f32) -> (Vec3, Vec3) {
        let inv = self.camera().view_proj(aspect).inverse();
        let unproject = |z: f32| {
            let p = inv * Vec4::new(ndc.x, ndc.y, z, 1.0);
            p.truncate() / p.w
        };
        let near = unproject(0.0);
        let far = unproject(1.0);
        (near, (far - near).normalize_or(self.forward()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_the_preset_view_and_its_centre_ray() {
        let c = Camera::look_at(Vec3::new(-20.0, 2.2, 14.0), Vec3::new(4.0, 0.0, -2.0));
        let f = FlyCamera::from_camera(&c);
        let want = (c.target - c.eye).normalize();
        assert!(f.forward().distance(want) < 1e-5, "{:?} vs {want:?}", f.forward());
        let (o, d) = f.ray(Vec2::ZERO, 16.0 / 9.0);
        assert!(d.distance(want) < 1e-3, "centre ray {d:?}");
        assert!(o.distance(c.eye) < 0.2, "ray origin {o:?} is on the near plane");
        // A ray through the right edge points to the right of the view.
        let (_, r) = f.ray(Vec2::new(1.0, 0.0), 16.0 / 9.0);
        let right = want.cross(Vec3::Y);
        assert!(r.dot(right) > 0.3, "{r:?}");
    }

    #[test]
    fn pitch_is_limited_and_flying_stays_above_ground() {
        let terrain = Terrain::flat(Vec2::splat(20.0)).unwrap();
        let mut f = FlyCamera::from_camera(&Camera::look_at(Vec3::new(0.0, 1.0, 0.0), Vec3::new(1.0, 1.0, 0.0)));
        f.look(0.0, -1e6);
        assert!(f.pitch <= MAX_PITCH && f.camera().validate().is_ok());
        f.pitch = -1.0;
        f.fly(Vec3::Z, true, 10.0, &terrain);
        assert!(f.eye.y >= MIN_CLEARANCE - 1e-6, "{:?}", f.eye);
        let before = f.eye;
        f.pitch = 0.0;
        f.fly(Vec3::X, false, 0.5, &terrain);
        assert!((f.eye.distance(before) - f.speed * 0.5).abs() < 1e-4);
    }
}
