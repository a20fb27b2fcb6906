// Shared data layouts and helpers, included by every pass.
// Rust mirrors: field::clump::Clump, base::wind::Wind, render::frame::FrameUniform.
#import constants.wgsl

const TAU: f32 = 6.28318530718;

// One grass clump (32 bytes). Rust: sward::field::Clump.
struct Clump {
    // Root on the terrain, metres.
    position: vec3<f32>,
    // Up vector (octahedral, bits 0..19) and yaw about it (bits 20..31):
    // pack_orientation / clump_up / clump_yaw.
    orientation: u32,
    // pack2x16float(width, height), metres.
    size: u32,
    // pack2x16float(lean x, lean z): horizontal offset of the top per metre of height.
    lean: u32,
    // bits 0..7 texture layer, 8..15 wind phase (unorm8 of a turn),
    // 16..31 recover time left (unorm16, paper §5.5).
    info: u32,
    // Refined-mesh slot of a deformed clump, NO_SLOT while undeformed (§5.2).
    slot: u32,
}

// Wind state of one frame (§5). Rust: sward::base::wind::WindUniform.
struct Wind {
    direction: vec2<f32>,
    strength: f32,
    time: f32,
}

// Per-frame constants of the render passes. Rust: sward::render::frame::FrameUniform.
struct Frame {
    view_proj: mat4x4<f32>,
    inv_view_proj: mat4x4<f32>,
    camera_pos: vec4<f32>,
    // xyz: unit vector toward the sun; w unused.
    sun_dir: vec4<f32>,
    sun_color: vec4<f32>,
    ambient: vec4<f32>,
    sky_zenith: vec4<f32>,
    sky_horizon: vec4<f32>,
    // Fog density per metre.
    fog_density: f32,
    // Simulation clock (s) of the last step, and the seconds a lasting
    // trail takes to recover (0: none drawn); pose.wgsl.
    sim_clock: f32,
    trail_duration: f32,
    _pad_fog: f32,
    wind: Wind,
    // Lighting volumes: world corner, 1 / size.
    volume_min: vec4<f32>,
    volume_inv_size: vec4<f32>,
    // 1 with volumes (else the constant ambient).
    volumes_on: f32,
    // Strength of the darkening toward the clump base.
    self_occlusion: f32,
    // Share of light through a blade from behind.
    translucency: f32,
    _pad_light: f32,
    // Alpha-to-coverage: 1 sharpened, 2 plain (the texels' alpha), 0 off
    // (the alpha test at one half).
    alpha_to_coverage: u32,
    // Layers of the grass texture array.
    texture_layers: u32,
    // 1 when the refined-mesh pass draws the deformed clumps.
    refined_drawn: u32,
    // Refined-mesh patch samples per grid cell side.
    refined_samples: u32,
    // Distance LOD (lod.wgsl): x fade start, y fade end, z density beyond, w cut-off (metres).
    lod: vec4<f32>,
    // 1 when the quads' instances go through the GPU-culled list.
    culled_list: u32,
    // 1 when the distance LOD is on.
    lod_on: u32,
    // 1 draws the refined meshes as wireframe.
    wireframe: u32,
    // Lighting view: 0 shaded, 1 light only, 2 AO only.
    lighting_view: u32,
    // 1 when the target stores its bytes as they are (Rgba8Unorm and other
    // non-sRGB 8-bit formats): the grass passes then encode sRGB themselves;
    // 0 for sRGB and float targets (linear radiance out).
    encode_srgb: u32,
    // 1: the bare-ground debug view (visible terrain painted magenta).
    bare_ground: u32,
    // Crossed quads (grass.wgsl): quads per clump within crossed_distance metres.
    crossed_quads: u32,
    crossed_distance: f32,
    // Look (look.wgsl). Linear albedo of the grass floor; w 1 when the
    // ground is shaded from the layout.
    floor_color: vec4<f32>,
    // Linear albedo of bare soil.
    soil_color: vec4<f32>,
    // x metres per colour patch (0: none), y dryness, z hue jitter, w brightness jitter.
    variety: vec4<f32>,
    // Frame size in pixels (0: unknown, no trimmed billboards).
    viewport: vec2<f32>,
    // 1: trimmed billboards (grass.wgsl).
    trim: u32,
    // 1: sky light = baked AO x the environment's irradiance (§6.1).
    ambient_model: u32,
    // Sun shadow map (render::shadow): map clip from world.
    shadow_view_proj: mat4x4<f32>,
    // x 1 with a shadow map, y one texel (PCF step), z depth bias, w contact spheres set.
    shadow: vec4<f32>,
    // Colliders' bounding spheres (centre, radius), darkening the sky light under them.
    contacts: array<vec4<f32>, 8>,
    // The unoccluded environment's L1 SH, red, green, blue.
    environment_sh: array<vec4<f32>, 3>,
    // xyz the centre of a sky around a ground mesh, w 1 then (0: world up).
    sky_centre: vec4<f32>,
}

// PCG hash (Jarzynski & Olano 2020). Rust: field::generate::pcg.
fn pcg(v: u32) -> u32 {
    let state = v * 747796405u + 2891336453u;
    let word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

// Uniform float in [0, 1) from the top 24 bits of a hash.
fn rand01(h: u32) -> f32 {
    return f32(h >> 8u) * (1.0 / 16777216.0);
}

// Octahedral code of a unit vector about +y, 10 bits an axis with an exact
// centre (+y is stored exactly), and the yaw in 12 bits of a turn.
// Rust: field::clump::pack_orientation (same arithmetic); OCT_HALF and
// YAW_STEPS come from constants.wgsl.

fn sign_not_zero(v: vec2<f32>) -> vec2<f32> {
    return select(vec2<f32>(-1.0), vec2<f32>(1.0), v >= vec2<f32>(0.0));
}

fn pack_orientation(up: vec3<f32>, yaw: f32) -> u32 {
    var p = up.xz / (abs(up.x) + abs(up.y) + abs(up.z));
    if up.y < 0.0 {
        p = (1.0 - abs(p.yx)) * sign_not_zero(p);
    }
    let q = vec2<u32>(floor(clamp(p, vec2<f32>(-1.0), vec2<f32>(1.0)) * OCT_HALF + OCT_HALF + 0.5));
    let turn = yaw / TAU;
    let steps = u32(floor((turn - floor(turn)) * YAW_STEPS + 0.5)) & 0xfffu;
    return q.x | (q.y << 10u) | (steps << 20u);
}

// The unit vector a clump stands along (the surface normal at its root).
fn clump_up(c: Clump) -> vec3<f32> {
    let q = vec2<u32>(c.orientation & 0x3ffu, (c.orientation >> 10u) & 0x3ffu);
    let p = (vec2<f32>(q) - OCT_HALF) / OCT_HALF;
    let y = 1.0 - abs(p.x) - abs(p.y);
    var xz = p;
    if y < 0.0 {
        xz = (1.0 - abs(p.yx)) * sign_not_zero(p);
    }
    return normalize(vec3<f32>(xz.x, y, xz.y));
}

// Rotation of the billboard about its up vector, radians in [0, TAU).
fn clump_yaw(c: Clump) -> f32 {
    return f32(c.orientation >> 20u) * (TAU / YAW_STEPS);
}

// The surface's tangent t for an up vector: world x projected onto the
// tangent plane (world z where up is near x); with b = cross(t, up) the
// frame (t, up, b) is (x, y, z) for up = +y, so on a heightfield the lean
// and the direction map keep their world axes.
fn surface_tangent(up: vec3<f32>) -> vec3<f32> {
    let axis = select(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 0.0, 1.0), abs(up.x) > 0.9);
    return normalize(axis - up * dot(axis, up));
}

fn clump_texture(c: Clump) -> u32 {
    return c.info & 0xffu;
}

fn clump_phase(c: Clump) -> f32 {
    return f32((c.info >> 8u) & 0xffu) * (TAU / 256.0);
}
