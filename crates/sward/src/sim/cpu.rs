//! CPU ports of the collision kernels (`shaders/collide.wgsl`,
//! `shaders/recover.wgsl`): the same equations on the same data, the
//! reference for the GPU-versus-CPU tests.

use crate::field::clump::{Clump, NO_SLOT};
use crate::field::trail::Trail;
use crate::sim::cubemap::cpu::CubeMap;
use crate::sim::gpu_types::{ColliderGpu, SimParams};
use crate::sim::ground::ClumpGround;
use crate::sim::volume::cpu::DistanceVolume;
use crate::sim::ColliderModel;
use glam::{Mat4, Vec3};

/// Colliders tested against one clump (the first ones by index whose sphere
/// meets the clump's). Mirrors `MAX_TOUCHING` in `shaders/collide.wgsl`.
pub const MAX_TOUCHING: usize = crate::shaders::constants::MAX_TOUCHING as usize;

/// A collider as the kernels see it: its record, its cube map and its
/// distance volume.
#[derive(Clone, Debug)]
pub struct CpuCollider {
    /// The GPU record (transforms, sphere, cube).
    pub record: ColliderGpu,
    /// The distance cube map.
    pub map: CubeMap,
    /// The distance volume (needed by [`ColliderModel::DistanceVolume`] only).
    pub volume: Option<DistanceVolume>,
    /// What blades are pushed out of.
    pub model: ColliderModel,
}

/// The refined mesh of a deformed clump: current vertices and the pose at
/// the last contact, `rows * cols` each, row 0 on the ground.
#[derive(Clone, Debug, PartialEq)]
pub struct RefinedMesh {
    /// Current vertices.
    pub vertices: Vec<Vec3>,
    /// Vertices at the last contact (the frame-rate independent recovery blends from these).
    pub contact: Vec<Vec3>,
    /// Frame of the last contact.
    pub last_hit: u32,
    /// Recover time left in [0, 1].
    pub recover: f32,
}

/// The wind pose of the refined grid (bilinear in the posed quad).
pub fn wind_grid(q: &[Vec3; 4], rows: u32, cols: u32) -> Vec<Vec3> {
    let mut out = Vec::with_capacity((rows * cols) as usize);
    for r in 0..rows {
        for c in 0..cols {
            let u = c as f32 / (cols - 1) as f32;
            let v = r as f32 / (rows - 1) as f32;
            out.push(q[0].lerp(q[1], u).lerp(q[2].lerp(q[3], u), v));
        }
    }
    out
}

/// Eq. (1)-(5) for one vertex and one collider: pushed-out position, or `None` outside.
pub fn push_out(p: Vec3, col: &CpuCollider) -> Option<Vec3> {
    let o = Mat4::from_cols_array_2d(&col.record.object_from_world).transform_point3(p);
    let world_from_object = Mat4::from_cols_array_2d(&col.record.world_from_object);
    match col.model {
        ColliderModel::BoundingSphere => {
            let (c, r) = (Vec3::from_slice(&col.record.sphere[..3]), col.record.sphere[3]);
            let d = p.distance(c);
            return (d < r && d >= 1e-6).then(|| c + (p - c) * ((r + SPHERE_SKIN) / d));
        }
        ColliderModel::DistanceVolume => {
            let volume = col
                .volume
                .as_ref()
                .expect("the volume model needs the collider's volume");
            let skin = crate::sim::volume::VOLUME_SKIN / world_from_object.x_axis.truncate().length();
            return volume.push_out(o, skin).map(|o| world_from_object.transform_point3(o));
        }
        ColliderModel::DistanceCubeMap => {}
    }
    let (d, n) = col.map.inside(o)?;
    // d is measured in object space (the map); the uniform scale makes it metres.
    let scale = world_from_object.x_axis.truncate().length();
    let n = world_from_object.transform_vector3(n.normalize()).normalize();
    Some(eq4_5_push_out(p, d, scale, n))
}

/// Metres outside the bounding sphere a vertex lands (`SPHERE_SKIN`).
pub use crate::shaders::constants::SPHERE_SKIN;

/// Metres the free vertices stay above the ground (the heightfield under
/// them, or the plane through the clump's root: [`crate::sim::ground`]).
pub use crate::shaders::constants::GROUND_CLEARANCE;

/// Pushes the free vertices out of the colliders; a pushed vertex stays
/// `GROUND_CLEARANCE` above the ground ([`ClumpGround::lift`]), and one
/// the ground holds inside a distance volume slides along the ground out
/// of it where it can ([`slide_out_of_volume`]).
fn push_out_all(mesh: &mut [Vec3], cols: u32, colliders: &[&CpuCollider], ground: &ClumpGround) -> bool {
    let mut hit = false;
    for v in mesh.iter_mut().skip(cols as usize) {
        for c in colliders {
            if let Some(p) = push_out(*v, c) {
                let (lifted, below) = ground.lift(p);
                *v = lifted;
                if below > 0.0 && c.model == ColliderModel::DistanceVolume {
                    *v = slide_out_of_volume(*v, c, ground.up);
                }
                hit = true;
            }
        }
    }
    hit
}

/// A vertex the ground held inside collider `col`'s distance volume moved
/// along the ground (perpendicular to `up`) out of it, or left where it is
/// when there is no way out along the ground. Mirrors `slide_out_of_volume`.
pub fn slide_out_of_volume(p: Vec3, col: &CpuCollider, up: Vec3) -> Vec3 {
    let Some(volume) = col.volume.as_ref() else { return p };
    let object_from_world = Mat4::from_cols_array_2d(&col.record.object_from_world);
    let world_from_object = Mat4::from_cols_array_2d(&col.record.world_from_object);
    let axis = object_from_world.transform_vector3(up);
    let l = axis.length();
    let axis = if l > 0.0 { axis / l } else { Vec3::Y };
    let skin = crate::sim::volume::VOLUME_SKIN / world_from_object.x_axis.truncate().length();
    let mut o = object_from_world.transform_point3(p);
    let Some(mut s) = volume.sample(o) else { return p };
    for _ in 0..crate::sim::volume::VOLUME_STEPS {
        if s.0 >= 0.5 * skin {
            break;
        }
        let g = s.1 - axis * s.1.dot(axis);
        let g2 = g.dot(g);
        if g2 < 0.01 {
            return p;
        }
        o -= g * ((s.0 - skin) / g2);
        s = volume.sample(o).unwrap_or((1e30, Vec3::ZERO));
    }
    if s.0 < 0.0 {
        return p;
    }
    world_from_object.transform_point3(o)
}

/// Lifts every free vertex to at least `GROUND_CLEARANCE` above the
/// ground: the springs may have pulled one that no collider touched under
/// it (a blade pressed flat drags its middle down). Mirrors
/// `keep_above_ground` in `shaders/collide.wgsl`.
fn keep_above_ground(mesh: &mut [Vec3], cols: u32, ground: &ClumpGround) {
    for v in mesh.iter_mut().skip(cols as usize) {
        *v = ground.lift(*v).0;
    }
}

/// Eq. (6)-(7) for one spring; ground vertices (index < `cols`) are fixed.
fn eq6_7_spring(mesh: &mut [Vec3], a: usize, b: usize, l0: f32, k: f32, cols: usize) {
    let (fixed_a, fixed_b) = (a < cols, b < cols);
    if fixed_a && fixed_b {
        return;
    }
    let l = mesh[a] - mesh[b];
    let len = l.length();
    if len < 1e-8 {
        return;
    }
    let f = k * (len - l0) * l / len;
    let r1 = if fixed_a {
        0.0
    } else if fixed_b {
        1.0
    } else {
        0.5
    };
    mesh[a] -= r1 * f;
    mesh[b] += (1.0 - r1) * f;
}

/// §5.4: structural and shear springs with rest lengths from the rest quad.
pub fn preserve_shape(mesh: &mut [Vec3], rest: &[Vec3; 4], p: &SimParams) {
    let (rows, cols) = (p.rows as usize, p.cols as usize);
    let across = (rest[1] - rest[0]) / (cols - 1) as f32;
    let up = (rest[2] - rest[0]) / (rows - 1) as f32;
    let (lh, lv, ld, la) = (
        across.length(),
        up.length(),
        (across + up).length(),
        (up - across).length(),
    );
    for _ in 0..p.spring_iterations {
        for r in 0..rows {
            for c in 0..cols {
                let k = r * cols + c;
                if c + 1 < cols {
                    eq6_7_spring(mesh, k, k + 1, lh, p.stiffness, cols);
                }
                if r + 1 < rows {
                    eq6_7_spring(mesh, k, k + cols, lv, p.stiffness, cols);
                    if c + 1 < cols {
                        eq6_7_spring(mesh, k, k + cols + 1, ld, p.stiffness, cols);
                        eq6_7_spring(mesh, k + 1, k + cols, la, p.stiffness, cols);
                    }
                }
            }
        }
    }
}

/// The recover duration lasting trails fade over (0 without them).
pub fn trail_duration(p: &SimParams) -> f32 {
    if p.lasting_trails == 1 {
        p.recover_duration
    } else {
        0.0
    }
}

/// The lasting trail a refined mesh of `clump` leaves at this step's clock.
pub fn trail_of(p: &SimParams, clump: &Clump, vertices: &[Vec3]) -> Trail {
    let (dir, share) = crate::field::trail::mesh_dir(vertices, (p.rows, p.cols), clump.up(), clump.size().y);
    Trail::new(dir, share, p.clock)
}

/// The collision pass for one clump. `mesh` is its refined mesh if it has
/// one, else it starts from its card as drawn (bent by `trail`). Returns
/// the new mesh on contact (the caller allocates a slot if there was none;
/// with lasting trails one that gets none keeps [`trail_of`] it, and a
/// slot clears the trail), or `None` when nothing touched it. `ground`: the
/// heightfield the simulation keeps vertices above ([`crate::sim::ground`];
/// `p.ground` says whether there is one), `None` for the plane through the
/// clump's root.
pub fn collide_clump(
    p: &SimParams,
    clump: &Clump,
    mesh: Option<&RefinedMesh>,
    trail: Trail,
    colliders: &[CpuCollider],
    ground: Option<&crate::Terrain>,
) -> Option<RefinedMesh> {
    let q = clump.posed_corners(&p.wind, trail, p.clock, trail_duration(p));
    let centre = (q[0] + q[1] + q[2] + q[3]) * 0.25;
    let radius = q.iter().map(|v| v.distance(centre)).fold(0.0, f32::max);
    let touching: Vec<&CpuCollider> = colliders
        .iter()
        .filter(|c| centre.distance(Vec3::from_slice(&c.record.sphere[..3])) < radius + c.record.sphere[3])
        .take(MAX_TOUCHING)
        .collect();
    if touching.is_empty() {
        return None;
    }
    let mut v = match mesh {
        Some(m) => m.vertices.clone(),
        None => wind_grid(&q, p.rows, p.cols),
    };
    let ground = ClumpGround {
        root: clump.root(),
        up: clump.up(),
        heights: ground.filter(|_| p.ground == 1),
    };
    if !push_out_all(&mut v, p.cols, &touching, &ground) {
        return None;
    }
    preserve_shape(&mut v, &clump.rest_corners(), p);
    push_out_all(&mut v, p.cols, &touching, &ground);
    keep_above_ground(&mut v, p.cols, &ground);
    // Lifted above the ground, a vertex may be inside a collider again.
    if p.collider_model == 2 {
        push_out_all(&mut v, p.cols, &touching, &ground);
    }
    Some(RefinedMesh {
        contact: v.clone(),
        vertices: v,
        last_hit: p.frame,
        recover: 1.0,
    })
}

/// Eq. (8): v <- (1 - t^3) w + t^3 v, from the pose `v` toward the wind
/// pose `w` as the recover time `t` falls from 1 to 0.
pub fn eq8_recover(w: Vec3, v: Vec3, t: f32) -> Vec3 {
    w.lerp(v, t * t * t)
}

/// Eq. (4)-(5): `p` moved out along the world normal `n` by |d(v)|, `d`
/// measured in object space and scaled to world metres by `scale`.
pub fn eq4_5_push_out(p: Vec3, d: f32, scale: f32, n: Vec3) -> Vec3 {
    p - d * scale * n
}

/// What the recover pass did to a deformed clump.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Recovered {
    /// It keeps its slot (in contact, or recovering by eq. (8)).
    Kept,
    /// Its recover time is spent: the slot is freed, it is a card again.
    Spent,
    /// Lasting trails: it left contact, the slot is freed, and it keeps
    /// this trail.
    Trail(Trail),
}

/// The recover pass for one deformed clump: with lasting trails, one that
/// left contact becomes a trail; else eq. (8).
pub fn recover_clump(p: &SimParams, clump: &Clump, mesh: &mut RefinedMesh) -> Recovered {
    if mesh.last_hit == p.frame {
        return Recovered::Kept;
    }
    if p.lasting_trails == 1 {
        return Recovered::Trail(trail_of(p, clump, &mesh.vertices));
    }
    let t = (mesh.recover - p.dt / p.recover_duration).max(0.0);
    mesh.recover = t;
    let w = wind_grid(&clump.wind_corners(&p.wind), p.rows, p.cols);
    for (k, wk) in w.iter().enumerate() {
        let from = if p.recover_mode == 1 {
            mesh.vertices[k]
        } else {
            mesh.contact[k]
        };
        mesh.vertices[k] = eq8_recover(*wk, from, t);
    }
    if t > 0.0 {
        Recovered::Kept
    } else {
        Recovered::Spent
    }
}

/// Whether a clump has a refined mesh.
pub fn is_deformed(c: &Clump) -> bool {
    c.slot != NO_SLOT
}
