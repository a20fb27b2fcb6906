// One level of the hierarchical depth pyramid from the one below: the
// farthest of the 2x2 parent texels. Mip sizes round down, so the last
// texel of a row or column also takes an odd parent's last texel, and every
// parent texel has a child that bounds it. Rust mirror: visibility::hiz::cpu.
// The parent is read as a storage texture, not sampled: on wgpu's GL
// backend a sampled one-mip view of the pyramid being written reads zeros.

@group(0) @binding(0) var parent: texture_storage_2d<r32float, read>;
@group(0) @binding(1) var child: texture_storage_2d<r32float, write>;

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(child);
    if id.x >= size.x || id.y >= size.y {
        return;
    }
    let ps = textureDimensions(parent);
    let last = vec2<u32>(select(2u * id.x + 1u, ps.x - 1u, id.x == size.x - 1u),
                         select(2u * id.y + 1u, ps.y - 1u, id.y == size.y - 1u));
    var z = 0.0;
    for (var y = 2u * id.y; y <= last.y; y++) {
        for (var x = 2u * id.x; x <= last.x; x++) {
            z = max(z, textureLoad(parent, vec2<u32>(x, y)).x);
        }
    }
    textureStore(child, vec2<u32>(id.xy), vec4<f32>(z, 0.0, 0.0, 0.0));
}
