//! The user-driven collider: a ball that rests on the terrain and rolls
//! without slipping wherever the arrow keys or the mouse move it, plus the
//! mouse-ray / terrain intersection that places it.

use glam::{Quat, Vec2, Vec3};
use sward::base::collider::RigidTransform;
use sward::Terrain;

/// Rolling speed with an arrow key held, m/s.
const SPEED: f32 = 2.5;

/// A ball on the terrain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ball {
    /// Ground position (x, z) of its centre.
    pub ground: Vec2,
    /// Orientation, accumulated from the rolling.
    pub rotation: Quat,
    /// Radius, metres: the height of its centre above the ground (for a
    /// driven mesh, that of its origin).
    pub radius: f32,
    /// Whether it rolls (a ball) or slides upright (a driven mesh).
    pub rolls: bool,
}

impl Ball {
    /// A ball of `radius` at `ground`, kept on `terrain`.
    pub fn new(terrain: &Terrain, ground: Vec2, radius: f32) -> Self {
        let mut b = Self {
            ground,
            rotation: Quat::IDENTITY,
            radius,
            rolls: true,
        };
        b.ground = b.clamp(terrain, ground);
        b
    }

    /// A mesh that slides upright at `ground`, its origin `rest_height`
    /// above the terrain (its lowest vertex on it).
    pub fn sliding(terrain: &Terrain, ground: Vec2, rest_height: f32) -> Self {
        Self {
            rolls: false,
            ..Self::new(terrain, ground, rest_height)
        }
    }

    /// `p` moved inside the terrain, one radius from its edges.
    fn clamp(&self, terrain: &Terrain, p: Vec2) -> Vec2 {
        let lo = terrain.origin + self.radius;
        let hi = (terrain.origin + terrain.size - self.radius).max(lo);
        p.clamp(lo, hi)
    }

    /// Whether `p` lies on the terrain.
    pub fn on_terrain(terrain: &Terrain, p: Vec2) -> bool {
        p.cmpge(terrain.origin).all() && p.cmple(terrain.origin + terrain.size).all()
    }

    /// Rolls to `target` (clamped to the terrain): the rotation turns by the
    /// distance over the radius about the axis across the motion.
    pub fn roll_to(&mut self, terrain: &Terrain, target: Vec2) {
        let target = self.clamp(terrain, target);
        let step = target - self.ground;
        let dist = step.length();
        if dist > 1e-6 && self.rolls {
            let axis = Vec3::Y.cross(Vec3::new(step.x, 0.0, step.y) / dist);
            self.rotation = (Quat::from_axis_angle(axis, dist / self.radius.max(1e-3)) * self.rotation).normalize();
        }
        self.ground = target;
    }

    /// Rolls for `dt` seconds along `dir` (ground plane, any length up to 1
    /// is a fraction of full speed), 4x faster with `fast`.
    pub fn drive(&mut self, terrain: &Terrain, dir: Vec2, fast: bool, dt: f32) {
        let v = dir.clamp_length_max(1.0) * SPEED * if fast { 4.0 } else { 1.0 };
        self.roll_to(terrain, self.ground + v * dt);
    }

    /// Centre in the world: resting on the terrain.
    pub fn centre(&self, terrain: &Terrain) -> Vec3 {
        Vec3::new(self.ground.x, terrain.height(self.ground) + self.radius, self.ground.y)
    }

    /// The collider transform.
    pub fn transform(&self, terrain: &Terrain) -> RigidTransform {
        RigidTransform {
            rotation: self.rotation,
            translation: self.centre(terrain),
            scale: 1.0,
        }
    }
}

/// First point where the ray `origin + t dir` (t in 0..max_t) meets the
/// terrain's surface, or `None`: marched in steps of half a terrain cell,
/// then refined by bisection.
pub fn ray_terrain(terrain: &Terrain, origin: Vec3, dir: Vec3, max_t: f32) -> Option<Vec3> {
    let above = |t: f32| {
        let p = origin + dir * t;
        p.y - terrain.height(Vec2::new(p.x, p.z))
    };
    let step = (terrain.cell_size().min_element() * 0.5).max(0.01);
    let mut t0 = 0.0;
    if above(t0) < 0.0 {
        return None;
    }
    while t0 < max_t {
        let t1 = (t0 + step).min(max_t);
        if above(t1) < 0.0 {
            let (mut lo, mut hi) = (t0, t1);
            for _ in 0..24 {
                let mid = 0.5 * (lo + hi);
                if above(mid) < 0.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            let p = origin + dir * hi;
            return Ball::on_terrain(terrain, Vec2::new(p.x, p.z)).then_some(p);
        }
        t0 = t1;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hills() -> Terrain {
        Terrain::rolling_hills(Vec2::splat(40.0), 3.0, 65, 7).unwrap()
    }

    #[test]
    fn rolls_without_slipping_and_rests_on_the_ground() {
        let t = hills();
        let mut b = Ball::new(&t, Vec2::ZERO, 0.5);
        // Half a turn of the circumference along +x turns it by pi about -z.
        b.roll_to(&t, Vec2::new(std::f32::consts::PI * 0.5, 0.0));
        let top = b.rotation * Vec3::Y;
        assert!(top.distance(Vec3::NEG_Y) < 1e-3, "{top:?}");
        let (axis, _) = b.rotation.to_axis_angle();
        assert!(axis.distance(Vec3::NEG_Z) < 1e-3, "{axis:?}");
        let c = b.centre(&t);
        assert!((c.y - t.height(b.ground) - 0.5).abs() < 1e-5);
        assert!(b.transform(&t).validate().is_ok());
    }

    #[test]
    fn stays_on_the_terrain() {
        let t = hills();
        let mut b = Ball::new(&t, Vec2::new(100.0, -100.0), 0.5);
        assert_eq!(b.ground, Vec2::new(19.5, -19.5));
        b.drive(&t, Vec2::new(0.0, 1.0), true, 100.0);
        assert_eq!(b.ground, Vec2::new(19.5, 19.5));
    }

    #[test]
    fn mouse_ray_hits_the_terrain_where_it_is() {
        let t = hills();
        let target = Vec2::new(3.0, -4.0);
        let hit_point = Vec3::new(target.x, t.height(target), target.y);
        let origin = Vec3::new(-10.0, 15.0, 8.0);
        let dir = (hit_point - origin).normalize();
        let hit = ray_terrain(&t, origin, dir, 100.0).expect("the ray meets the ground");
        // The first hit is the target unless a hill is in the way, which is then nearer.
        assert!(hit.distance(origin) <= hit_point.distance(origin) + 1e-3);
        assert!((hit.y - t.height(Vec2::new(hit.x, hit.z))).abs() < 1e-3);
        assert!(ray_terrain(&t, origin, Vec3::Y, 100.0).is_none(), "a ray to the sky");
    }
}
