// Level 0 of the hierarchical depth pyramid (occlusion culling):
// the farthest depth of each pixel's samples after the occluders (terrain,
// static meshes, colliders) are drawn. For one sample per pixel the loader
// swaps the texture type for texture_2d<f32> (then the third argument of
// textureLoad is the mip level, 0). Rust mirror: visibility::hiz::cpu.
// The depth target is bound as an unfilterable float texture, not a depth
// texture: GLSL has no texelFetch of depth textures, so wgpu's GL backend
// rejects textureLoad on texture_depth_*.

override SAMPLES: u32 = 4u;
// 1: the depth target is reverse-Z (1 near, 0 far). The pyramid is stored
// in the standard convention (0 near, 1 far), so the cull kernel and the
// reduction need no second form.
override REVERSE_Z: u32 = 0u;

@group(0) @binding(0) var depth: texture_multisampled_2d<f32>;
@group(0) @binding(1) var level0: texture_storage_2d<r32float, write>;

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(level0);
    if id.x >= size.x || id.y >= size.y {
        return;
    }
    var z = 0.0;
    for (var s = 0u; s < SAMPLES; s++) {
        let d = textureLoad(depth, vec2<i32>(id.xy), i32(s)).x;
        z = max(z, select(d, 1.0 - d, REVERSE_Z != 0u));
    }
    textureStore(level0, vec2<i32>(id.xy), vec4<f32>(z, 0.0, 0.0, 0.0));
}
