// Signed distance volumes of the collider shapes (issue 31): for each voxel
// of a shape's object-space bounding cube, one voxel wider on each side, the
// distance to its mesh, negative inside. Shared by the bake
// (distance_volume_bake.wgsl) and the collision pass (collide.wgsl).
// Rust: sward::sim::volume (the same arithmetic, the tests' reference).

// Half edge of a shape's volume: its bounding cube's and a voxel more.
fn volume_half(cube_half: f32, res: u32) -> f32 {
    return cube_half * f32(res) / f32(res - 2u);
}

// Object-space centre of voxel id.
fn voxel_centre(id: vec3<u32>, cube: vec4<f32>, res: u32) -> vec3<f32> {
    let h = volume_half(cube.w, res);
    return cube.xyz - vec3<f32>(h) + (vec3<f32>(id) + 0.5) * (2.0 * h / f32(res));
}

// Voxel coordinates of object point o (voxel centres at whole numbers).
fn volume_coords(o: vec3<f32>, cube: vec4<f32>, res: u32) -> vec3<f32> {
    let h = volume_half(cube.w, res);
    return (o - (cube.xyz - vec3<f32>(h))) * (f32(res) / (2.0 * h)) - 0.5;
}

// n / d, 0 where d is 0 (a degenerate triangle's edge).
fn safe_ratio(n: f32, d: f32) -> f32 {
    return select(n / d, 0.0, d == 0.0);
}

// The point of triangle abc nearest p (by the Voronoi regions of its
// corners, edges and face).
fn closest_on_triangle(p: vec3<f32>, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> vec3<f32> {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = dot(ab, ap);
    let d2 = dot(ac, ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let d3 = dot(ab, bp);
    let d4 = dot(ac, bp);
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * safe_ratio(d1, d1 - d3);
    }
    let cp = p - c;
    let d5 = dot(ab, cp);
    let d6 = dot(ac, cp);
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * safe_ratio(d2, d2 - d6);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        return b + (c - b) * safe_ratio(d4 - d3, (d4 - d3) + (d5 - d6));
    }
    let sum = va + vb + vc;
    return a + ab * safe_ratio(vb, sum) + ac * safe_ratio(vc, sum);
}

// Solid angle of triangle abc seen from p, signed by its winding (Van
// Oosterom and Strackee 1983): the winding number of a closed mesh about p
// is the sum over its triangles divided by 4 pi.
fn solid_angle(p: vec3<f32>, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> f32 {
    let x = a - p;
    let y = b - p;
    let z = c - p;
    let lx = length(x);
    let ly = length(y);
    let lz = length(z);
    let num = dot(x, cross(y, z));
    let den = lx * ly * lz + dot(x, y) * lz + dot(y, z) * lx + dot(z, x) * ly;
    return 2.0 * atan2(num, den);
}
