// Paper §5.2 [KLRS04]: one face of a collider's distance cube map. The mesh
// is projected orthographically onto the face of its bounding cube; each
// texel keeps, for the nearest surface, the distance from the cube plane
// along the face's axis and the object-space normal there.
// CPU port (ray casting): sward::sim::cubemap::cpu::render_face.
#import layout.wgsl
#import collision.wgsl

// Rust: sward::sim::cubemap::FaceUniform.
struct FaceUniform {
    cube: vec4<f32>,
    face: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

@group(0) @binding(0) var<uniform> face: FaceUniform;

struct VsIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
}

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) distance: f32,
    @location(1) normal: vec3<f32>,
}

@vertex
fn vs_main(v: VsIn) -> VsOut {
    let f = eq1_to_face(face.face, v.position, face.cube);
    var out: VsOut;
    out.clip = vec4<f32>(f.x, f.y, f.z / (2.0 * face.cube.w), 1.0);
    out.distance = f.z;
    out.normal = v.normal;
    return out;
}

@fragment
// The target is Rgba32Uint holding the floats' bits (GL cannot render Rgba32Float).
fn fs_main(in: VsOut) -> @location(0) vec4<u32> {
    return bitcast<vec4<u32>>(vec4<f32>(in.distance, normalize(in.normal)));
}
