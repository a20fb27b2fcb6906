// The sun shadow map: depth of the colliders and static meshes seen from
// the sun, orthographic, fitted to the near part of the view
// (render::shadow::ShadowMap::fit). Read by lighting.wgsl's sun_shadow.
// Depth only: no fragment stage.

@group(0) @binding(0) var<uniform> light_view_proj: mat4x4<f32>;
// World from object of each caster instance.
@group(0) @binding(1) var<storage, read> casters: array<mat4x4<f32>>;

@vertex
fn vs_main(@location(0) position: vec3<f32>, @builtin(instance_index) i: u32) -> @builtin(position) vec4<f32> {
    return light_view_proj * (casters[i] * vec4<f32>(position, 1.0));
}
