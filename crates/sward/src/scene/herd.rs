//! Herds: many colliders of one shape wandering over a ground rectangle on
//! seeded random walks (a crowd, a flock, an army). Every member shares the
//! shape, so the simulation holds one distance cube map for the herd.

use super::motion::{Motion, ScriptedCollider, Shape};
use crate::base::rng::{pcg, rand01};
use glam::Vec2;

/// A herd (`[[herd]]` in a scene file).
#[derive(Clone, Debug, PartialEq)]
pub struct Herd {
    /// Name of the members, for logs (`"herd 12"`).
    pub name: String,
    /// Members.
    pub count: u32,
    /// Their shape (at scale 1).
    pub shape: Shape,
    /// Uniform scale of each member, drawn in this range.
    pub scale: (f32, f32),
    /// Walking speed (m/s) of each member, drawn in this range.
    pub speed: (f32, f32),
    /// Ground rectangle (x, z) the walks stay in: lower and upper corner.
    pub area: (Vec2, Vec2),
    /// Seconds of walking; members stand still after.
    pub duration: f32,
    /// Seed of the starts, the speeds and the walks.
    pub seed: u32,
    /// Rolling or sliding.
    pub motion: Motion,
    /// Height over the resting height.
    pub lift: f32,
}

/// Legs of a walk: 2-8 m, turning up to 70 degrees between legs.
const LEG: (f32, f32) = (2.0, 8.0);
const MAX_TURN: f32 = 70.0 * std::f32::consts::PI / 180.0;

impl Herd {
    /// The members as scripted colliders, deterministic for the seed.
    pub fn members(&self) -> Vec<ScriptedCollider> {
        let mut h = pcg(self.seed ^ 0x4e7d);
        let mut r = move || {
            h = pcg(h);
            rand01(h)
        };
        let (lo, hi) = self.area;
        let mix = |(a, b): (f32, f32), t: f32| a + (b - a) * t;
        (0..self.count)
            .map(|i| {
                let start = lo + (hi - lo) * Vec2::new(r(), r());
                let speed = mix(self.speed, r());
                let mut heading = r() * std::f32::consts::TAU;
                let mut keys = vec![(0.0, start)];
                let (mut t, mut p) = (0.0f32, start);
                while t < self.duration {
                    heading += (r() * 2.0 - 1.0) * MAX_TURN;
                    let mut dir = Vec2::from_angle(heading);
                    let leg = mix(LEG, r());
                    // Turn back from the edges: mirror the leg's direction
                    // along each axis it would leave the rectangle on.
                    let end = p + dir * leg;
                    if end.x < lo.x || end.x > hi.x {
                        dir.x = -dir.x;
                    }
                    if end.y < lo.y || end.y > hi.y {
                        dir.y = -dir.y;
                    }
                    heading = dir.to_angle();
                    let end = (p + dir * leg).clamp(lo, hi);
                    let dt = (end.distance(p) / speed).max(0.05);
                    t += dt;
                    p = end;
                    keys.push((t, p));
                }
                ScriptedCollider {
                    name: format!("{} {i}", self.name),
                    shape: self.shape.clone(),
                    motion: self.motion,
                    keys,
                    lift: self.lift,
                    scale: mix(self.scale, r()),
                }
            })
            .collect()
    }
}
