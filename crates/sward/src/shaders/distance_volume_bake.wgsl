// Issue 31: the signed distance volume of one collider shape, one voxel per
// invocation: the distance from the voxel's centre to the nearest triangle,
// negative where the mesh winds about it (|winding number| > 1/2, so a mesh
// with small holes or either winding still has an inside). Baked once per
// shape (a rigid collider's never changes), again when an animated
// collider's vertices change. It writes a buffer the simulation copies into
// the shape's slot of the volumes' 3D texture (wgpu's GL backend binds one
// depth slice of a 3D storage texture). CPU port: sward::sim::volume::cpu::bake.
#import distance_volume.wgsl

// Rust: sward::sim::volume::BakeParams.
struct BakeParams {
    // Object-space bounding cube: centre, half edge.
    cube: vec4<f32>,
    // Voxels per side.
    res: u32,
    // Floats per row of the output (rows padded to 256 bytes for the copy).
    row: u32,
    triangles: u32,
    _pad: u32,
}

@group(0) @binding(0) var<uniform> params: BakeParams;
// The collider vertex buffer (position xyz, normal xyz) as floats.
@group(0) @binding(1) var<storage, read> vertices: array<f32>;
@group(0) @binding(2) var<storage, read> indices: array<u32>;
@group(0) @binding(3) var<storage, read_write> volume: array<f32>;

fn corner(i: u32) -> vec3<f32> {
    let k = indices[i] * 6u;
    return vec3<f32>(vertices[k], vertices[k + 1u], vertices[k + 2u]);
}

@compute @workgroup_size(4, 4, 4)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let res = params.res;
    if any(id >= vec3<u32>(res)) {
        return;
    }
    let p = voxel_centre(id, params.cube, res);
    var nearest = 3.4e38;
    var winding = 0.0;
    for (var t = 0u; t < params.triangles; t++) {
        let a = corner(3u * t);
        let b = corner(3u * t + 1u);
        let c = corner(3u * t + 2u);
        let q = closest_on_triangle(p, a, b, c) - p;
        nearest = min(nearest, dot(q, q));
        winding += solid_angle(p, a, b, c);
    }
    // |winding| / (4 pi) > 1/2.
    let inside = abs(winding) > 6.2831853;
    let d = select(sqrt(nearest), -sqrt(nearest), inside);
    volume[(id.z * res + id.y) * params.row + id.x] = d;
}
