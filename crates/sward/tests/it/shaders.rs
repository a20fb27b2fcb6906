//! Every WGSL kernel validates with naga, and the Rust mirrors of the GPU
//! structs have the sizes and member offsets that naga computes for WGSL.

use std::mem::{offset_of, size_of};
use sward::base::wind::WindUniform;
use sward::field::generate::GenParams;
use sward::field::mesh::MeshTriangle;
use sward::render::FrameUniform;
use sward::shaders;
use sward::Clump;

fn parse(kernel: &shaders::Kernel) -> naga::Module {
    let src = kernel.source();
    naga::front::wgsl::parse_str(&src).unwrap_or_else(|e| panic!("{}: {}", kernel.name, e.emit_to_string(&src)))
}

/// Clumps pack sizes with `pack2x16float`, which needs f16 conversion in
/// f32 shaders (wgpu's downlevel flag `SHADER_F16_IN_F32`: every Vulkan,
/// Metal and DX12 device). Nothing else beyond core WGSL is allowed.
#[test]
fn every_kernel_validates() {
    for k in shaders::ALL {
        let module = parse(k);
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::SHADER_FLOAT16_IN_FLOAT32,
        )
        .validate(&module)
        .unwrap_or_else(|e| panic!("{}: {}", k.name, e.emit_to_string(&k.source())));
    }
}

/// Kernels are found, not listed: every `.wgsl` file of `src/shaders` is a
/// kernel in `shaders::ALL` (and so validated above) or a shared module.
#[test]
fn every_wgsl_file_is_a_validated_kernel_or_a_module() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src/shaders");
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".wgsl"))
        .collect();
    files.sort();
    assert!(files.len() > 20, "{files:?}");
    for f in &files {
        let kernel = shaders::ALL.iter().any(|k| k.name == *f);
        let module = shaders::MODULES.iter().any(|(n, _)| n == f);
        assert!(
            kernel ^ module,
            "{f}: {} (add it to shaders::ALL or shaders::MODULES)",
            if kernel {
                "both a kernel and a module"
            } else {
                "neither a kernel nor a module"
            }
        );
    }
    for (name, text) in shaders::MODULES {
        let on_disk = std::fs::read_to_string(dir.join(name)).unwrap();
        assert_eq!(on_disk, *text, "shaders::MODULES names {name} for another file's text");
    }
}

/// The value of WGSL `const name` in `kernel`, as f64.
fn wgsl_const(kernel: &shaders::Kernel, name: &str) -> f64 {
    let module = parse(kernel);
    let (_, c) = module
        .constants
        .iter()
        .find(|(_, c)| c.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("{}: no const {name}", kernel.name));
    match module.global_expressions[c.init] {
        naga::Expression::Literal(l) => match l {
            naga::Literal::U32(v) => v as f64,
            naga::Literal::I32(v) => v as f64,
            naga::Literal::F32(v) => v as f64,
            naga::Literal::AbstractInt(v) => v as f64,
            naga::Literal::AbstractFloat(v) => v,
            other => panic!("{}: const {name} is {other:?}", kernel.name),
        },
        ref other => panic!("{}: const {name} is not a literal: {other:?}", kernel.name),
    }
}

/// Constants written in WGSL and in Rust agree (naga reads the WGSL side).
#[test]
fn shared_constants_agree_with_rust() {
    use sward::sim::cpu;
    use sward::visibility::gpu_types::{stage, tile_state};
    let checks: &[(&shaders::Kernel, &str, f64)] = &[
        (&shaders::COLLIDE, "MAX_TOUCHING", cpu::MAX_TOUCHING as f64),
        (&shaders::COLLIDE, "SPHERE_SKIN", cpu::SPHERE_SKIN as f64),
        (&shaders::COLLIDE, "GROUND_CLEARANCE", cpu::GROUND_CLEARANCE as f64),
        (
            &shaders::COLLIDE,
            "EMPTY_TEXEL",
            sward::sim::cubemap::EMPTY_TEXEL as f64,
        ),
        (&shaders::COLLIDE, "NO_SLOT", sward::field::clump::NO_SLOT as f64),
        (&shaders::CULL_CLUMPS, "CULL_TILE_FRUSTUM", stage::TILE_FRUSTUM as f64),
        (&shaders::CULL_CLUMPS, "CULL_OCCLUSION", stage::OCCLUSION as f64),
        (&shaders::CULL_CLUMPS, "CULL_CLUMP_FRUSTUM", stage::CLUMP_FRUSTUM as f64),
        (&shaders::CULL_CLUMPS, "CULL_EDGE_ON", stage::EDGE_ON as f64),
        (&shaders::CULL_CLUMPS, "CULL_LOD", stage::LOD as f64),
        (
            &shaders::CULL_CLUMPS,
            "TILE_CULLED_FRUSTUM",
            tile_state::CULLED_FRUSTUM as f64,
        ),
        (&shaders::CULL_CLUMPS, "TILE_OCCLUDED", tile_state::OCCLUDED as f64),
        (&shaders::CULL_CLUMPS, "TILE_VISIBLE", tile_state::VISIBLE as f64),
        (
            &shaders::CULL_CLUMPS,
            "LOD_FADE_BAND",
            sward::visibility::lod::FADE_BAND as f64,
        ),
    ];
    for (kernel, name, rust) in checks {
        let wgsl = wgsl_const(kernel, name);
        assert!(
            (wgsl - rust).abs() <= rust.abs() * 1e-7,
            "{} const {name} = {wgsl}, Rust has {rust}",
            kernel.name
        );
    }
}

/// (size, member offsets) of WGSL struct `name`.
fn wgsl_layout(module: &naga::Module, name: &str) -> (u32, Vec<(String, u32)>) {
    let ty = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no struct {name}"))
        .1;
    match &ty.inner {
        naga::TypeInner::Struct { members, span } => (
            *span,
            members
                .iter()
                .map(|m| (m.name.clone().unwrap_or_default(), m.offset))
                .collect(),
        ),
        other => panic!("{name} is not a struct: {other:?}"),
    }
}

fn check(module: &naga::Module, name: &str, size: usize, offsets: &[(&str, usize)]) {
    let (span, members) = wgsl_layout(module, name);
    assert_eq!(span as usize, size, "size of {name}");
    assert_eq!(members.len(), offsets.len(), "member count of {name}");
    for ((wname, woff), (rname, roff)) in members.iter().zip(offsets) {
        assert_eq!(wname, rname, "member order of {name}");
        assert_eq!(*woff as usize, *roff, "offset of {name}.{wname}");
    }
}

#[test]
fn rust_mirrors_match_wgsl_layouts() {
    let grass = parse(&shaders::GRASS);
    check(
        &grass,
        "Clump",
        size_of::<Clump>(),
        &[
            ("position", offset_of!(Clump, position)),
            ("orientation", offset_of!(Clump, orientation)),
            ("size", offset_of!(Clump, size)),
            ("lean", offset_of!(Clump, lean)),
            ("info", offset_of!(Clump, info)),
            ("slot", offset_of!(Clump, slot)),
        ],
    );
    check(
        &grass,
        "Wind",
        size_of::<WindUniform>(),
        &[
            ("direction", offset_of!(WindUniform, direction)),
            ("strength", offset_of!(WindUniform, strength)),
            ("time", offset_of!(WindUniform, time)),
        ],
    );
    check(
        &grass,
        "Frame",
        size_of::<FrameUniform>(),
        &[
            ("view_proj", offset_of!(FrameUniform, view_proj)),
            ("inv_view_proj", offset_of!(FrameUniform, inv_view_proj)),
            ("camera_pos", offset_of!(FrameUniform, camera_pos)),
            ("sun_dir", offset_of!(FrameUniform, sun_dir)),
            ("sun_color", offset_of!(FrameUniform, sun_color)),
            ("ambient", offset_of!(FrameUniform, ambient)),
            ("sky_zenith", offset_of!(FrameUniform, sky_zenith)),
            ("sky_horizon", offset_of!(FrameUniform, sky_horizon)),
            ("fog_density", offset_of!(FrameUniform, fog_density)),
            ("sim_clock", offset_of!(FrameUniform, sim_clock)),
            ("trail_duration", offset_of!(FrameUniform, trail_duration)),
            ("_pad_fog", offset_of!(FrameUniform, _pad_fog)),
            ("wind", offset_of!(FrameUniform, wind)),
            ("volume_min", offset_of!(FrameUniform, volume_min)),
            ("volume_inv_size", offset_of!(FrameUniform, volume_inv_size)),
            ("volumes_on", offset_of!(FrameUniform, volumes_on)),
            ("self_occlusion", offset_of!(FrameUniform, self_occlusion)),
            ("translucency", offset_of!(FrameUniform, translucency)),
            ("_pad_light", offset_of!(FrameUniform, _pad_light)),
            ("alpha_to_coverage", offset_of!(FrameUniform, alpha_to_coverage)),
            ("texture_layers", offset_of!(FrameUniform, texture_layers)),
            ("refined_drawn", offset_of!(FrameUniform, refined_drawn)),
            ("refined_samples", offset_of!(FrameUniform, refined_samples)),
            ("lod", offset_of!(FrameUniform, lod)),
            ("culled_list", offset_of!(FrameUniform, culled_list)),
            ("lod_on", offset_of!(FrameUniform, lod_on)),
            ("wireframe", offset_of!(FrameUniform, wireframe)),
            ("lighting_view", offset_of!(FrameUniform, lighting_view)),
            ("encode_srgb", offset_of!(FrameUniform, encode_srgb)),
            ("bare_ground", offset_of!(FrameUniform, bare_ground)),
            ("crossed_quads", offset_of!(FrameUniform, crossed_quads)),
            ("crossed_distance", offset_of!(FrameUniform, crossed_distance)),
            ("floor_color", offset_of!(FrameUniform, floor_color)),
            ("soil_color", offset_of!(FrameUniform, soil_color)),
            ("variety", offset_of!(FrameUniform, variety)),
            ("viewport", offset_of!(FrameUniform, viewport)),
            ("trim", offset_of!(FrameUniform, trim)),
            ("ambient_model", offset_of!(FrameUniform, ambient_model)),
            ("shadow_view_proj", offset_of!(FrameUniform, shadow_view_proj)),
            ("shadow", offset_of!(FrameUniform, shadow)),
            ("contacts", offset_of!(FrameUniform, contacts)),
            ("environment_sh", offset_of!(FrameUniform, environment_sh)),
            ("sky_centre", offset_of!(FrameUniform, sky_centre)),
        ],
    );
    let generate = parse(&shaders::GENERATE);
    check(
        &generate,
        "GenParams",
        size_of::<GenParams>(),
        &[
            ("world_min", offset_of!(GenParams, world_min)),
            ("world_size", offset_of!(GenParams, world_size)),
            ("tiles", offset_of!(GenParams, tiles)),
            ("height_res", offset_of!(GenParams, height_res)),
            ("layout_res", offset_of!(GenParams, layout_res)),
            ("cells", offset_of!(GenParams, cells)),
            ("clump_size", offset_of!(GenParams, clump_size)),
            ("seed", offset_of!(GenParams, seed)),
            ("max_lean", offset_of!(GenParams, max_lean)),
            ("texture_count", offset_of!(GenParams, texture_count)),
            ("mode", offset_of!(GenParams, mode)),
            ("slot_base", offset_of!(GenParams, slot_base)),
            ("map_repeat", offset_of!(GenParams, map_repeat)),
        ],
    );
    let map = offset_of!(MeshTriangle, map);
    check(
        &parse(&shaders::GENERATE_MESH),
        "MeshTriangle",
        size_of::<MeshTriangle>(),
        &[
            ("a", offset_of!(MeshTriangle, a)),
            ("first", offset_of!(MeshTriangle, first)),
            ("b", offset_of!(MeshTriangle, b)),
            ("count", offset_of!(MeshTriangle, count)),
            ("c", offset_of!(MeshTriangle, c)),
            ("tile_first", offset_of!(MeshTriangle, tile_first)),
            ("normal_a", offset_of!(MeshTriangle, normal_a)),
            ("covered", offset_of!(MeshTriangle, covered)),
            ("normal_b", offset_of!(MeshTriangle, normal_b)),
            ("_pad0", offset_of!(MeshTriangle, _pad0)),
            ("normal_c", offset_of!(MeshTriangle, normal_c)),
            ("_pad1", offset_of!(MeshTriangle, _pad1)),
            ("tangent", offset_of!(MeshTriangle, tangent)),
            ("_pad2", offset_of!(MeshTriangle, _pad2)),
            ("map_a", map),
            ("map_b", map + 8),
            ("map_c", map + 16),
            ("_pad3", offset_of!(MeshTriangle, _pad3)),
        ],
    );
}

#[test]
fn distance_volume_bake_params_match_wgsl() {
    use sward::sim::volume::BakeParams;
    check(
        &parse(&shaders::DISTANCE_VOLUME_BAKE),
        "BakeParams",
        size_of::<BakeParams>(),
        &[
            ("cube", offset_of!(BakeParams, cube)),
            ("res", offset_of!(BakeParams, res)),
            ("row", offset_of!(BakeParams, row)),
            ("triangles", offset_of!(BakeParams, triangles)),
            ("_pad", offset_of!(BakeParams, _pad)),
        ],
    );
}

#[test]
fn collision_mirrors_match_wgsl_layouts() {
    use sward::sim::cubemap::FaceUniform;
    use sward::sim::gpu_types::{ColliderGpu, PoolCounters, SimParams, SlotInfo};
    let collide = parse(&shaders::COLLIDE);
    check(
        &collide,
        "Collider",
        size_of::<ColliderGpu>(),
        &[
            ("world_from_object", offset_of!(ColliderGpu, world_from_object)),
            ("object_from_world", offset_of!(ColliderGpu, object_from_world)),
            ("sphere", offset_of!(ColliderGpu, sphere)),
            ("cube", offset_of!(ColliderGpu, cube)),
            ("map", offset_of!(ColliderGpu, map)),
            ("fine_volume", offset_of!(ColliderGpu, fine_volume)),
            ("volume_resolution", offset_of!(ColliderGpu, volume_resolution)),
            ("_pad0", offset_of!(ColliderGpu, _pad)),
        ],
    );
    check(
        &collide,
        "SimParams",
        size_of::<SimParams>(),
        &[
            ("wind", offset_of!(SimParams, wind)),
            ("rows", offset_of!(SimParams, rows)),
            ("cols", offset_of!(SimParams, cols)),
            ("spring_iterations", offset_of!(SimParams, spring_iterations)),
            ("frame", offset_of!(SimParams, frame)),
            ("stiffness", offset_of!(SimParams, stiffness)),
            ("dt", offset_of!(SimParams, dt)),
            ("recover_duration", offset_of!(SimParams, recover_duration)),
            ("recover_mode", offset_of!(SimParams, recover_mode)),
            ("collider_count", offset_of!(SimParams, collider_count)),
            ("cube_resolution", offset_of!(SimParams, cube_resolution)),
            ("capacity", offset_of!(SimParams, capacity)),
            ("chunk_count", offset_of!(SimParams, chunk_count)),
            ("collider_model", offset_of!(SimParams, collider_model)),
            ("clock", offset_of!(SimParams, clock)),
            ("lasting_trails", offset_of!(SimParams, lasting_trails)),
            ("volume_resolution", offset_of!(SimParams, volume_resolution)),
            ("ground_min", offset_of!(SimParams, ground_min)),
            ("ground_size", offset_of!(SimParams, ground_size)),
            ("ground_res", offset_of!(SimParams, ground_res)),
            ("ground", offset_of!(SimParams, ground)),
            ("_pad_ground", offset_of!(SimParams, _pad_ground)),
        ],
    );
    check(
        &collide,
        "SlotInfo",
        size_of::<SlotInfo>(),
        &[
            ("clump", offset_of!(SlotInfo, clump)),
            ("last_hit", offset_of!(SlotInfo, last_hit)),
            ("recover", offset_of!(SlotInfo, recover)),
            ("_pad", offset_of!(SlotInfo, _pad)),
        ],
    );
    check(
        &collide,
        "PoolCounters",
        size_of::<PoolCounters>(),
        &[
            ("free_count", offset_of!(PoolCounters, free_count)),
            ("overflow", offset_of!(PoolCounters, overflow)),
            ("high_water", offset_of!(PoolCounters, high_water)),
            ("contacts", offset_of!(PoolCounters, contacts)),
        ],
    );
    check(
        &parse(&shaders::CUBEMAP),
        "FaceUniform",
        size_of::<FaceUniform>(),
        &[
            ("cube", offset_of!(FaceUniform, cube)),
            ("face", offset_of!(FaceUniform, face)),
            ("_pad0", offset_of!(FaceUniform, _pad0)),
            ("_pad1", offset_of!(FaceUniform, _pad1)),
            ("_pad2", offset_of!(FaceUniform, _pad2)),
        ],
    );
}

#[test]
fn lighting_mirrors_match_wgsl_layouts() {
    use sward::lighting::BakeParams;
    use sward::render::colliders::MeshInstance;
    check(
        &parse(&shaders::BAKE),
        "BakeParams",
        size_of::<BakeParams>(),
        &[
            ("volume_min", offset_of!(BakeParams, volume_min)),
            ("volume_size", offset_of!(BakeParams, volume_size)),
            ("res", offset_of!(BakeParams, res)),
            ("terrain_origin", offset_of!(BakeParams, terrain_origin)),
            ("terrain_size", offset_of!(BakeParams, terrain_size)),
            ("height_res", offset_of!(BakeParams, height_res)),
            ("env_res", offset_of!(BakeParams, env_res)),
            ("mesh_count", offset_of!(BakeParams, mesh_count)),
            ("row_texels", offset_of!(BakeParams, row_texels)),
            ("max_distance", offset_of!(BakeParams, max_distance)),
            ("surface_offset", offset_of!(BakeParams, surface_offset)),
            ("sun_dir", offset_of!(BakeParams, sun_dir)),
            ("sky_centre", offset_of!(BakeParams, sky_centre)),
            ("ground_meshes", offset_of!(BakeParams, ground_meshes)),
        ],
    );
    check(
        &parse(&shaders::COLLIDER),
        "MeshInstance",
        size_of::<MeshInstance>(),
        &[
            ("world_from_object", offset_of!(MeshInstance, world_from_object)),
            ("color", offset_of!(MeshInstance, color)),
        ],
    );
}

#[test]
fn visibility_mirrors_match_wgsl_layouts() {
    use sward::visibility::gpu_types::{CullCounters, CullParams, DrawArgs, TileRecord};
    let cull = parse(&shaders::CULL_CLUMPS);
    check(
        &cull,
        "TileRecord",
        size_of::<TileRecord>(),
        &[
            ("bounds_min", offset_of!(TileRecord, bounds_min)),
            ("first", offset_of!(TileRecord, first)),
            ("bounds_max", offset_of!(TileRecord, bounds_max)),
            ("count", offset_of!(TileRecord, count)),
        ],
    );
    check(
        &cull,
        "CullParams",
        size_of::<CullParams>(),
        &[
            ("planes", offset_of!(CullParams, planes)),
            ("hiz_size", offset_of!(CullParams, hiz_size)),
            ("hiz_levels", offset_of!(CullParams, hiz_levels)),
            ("tile_count", offset_of!(CullParams, tile_count)),
            ("stages", offset_of!(CullParams, stages)),
            ("edge_cos", offset_of!(CullParams, edge_cos)),
            ("margin", offset_of!(CullParams, margin)),
            ("capacity", offset_of!(CullParams, capacity)),
            ("reverse_z", offset_of!(CullParams, reverse_z)),
            ("refined_segment_px", offset_of!(CullParams, refined_segment_px)),
            ("refined_grid", offset_of!(CullParams, refined_grid)),
            ("viewport_height", offset_of!(CullParams, viewport_height)),
        ],
    );
    check(
        &cull,
        "CullCounters",
        size_of::<CullCounters>(),
        &[
            ("tiles_visible", offset_of!(CullCounters, tiles_visible)),
            ("tiles_frustum", offset_of!(CullCounters, tiles_frustum)),
            ("tiles_occluded", offset_of!(CullCounters, tiles_occluded)),
            ("clumps_tested", offset_of!(CullCounters, clumps_tested)),
            ("clumps_deformed", offset_of!(CullCounters, clumps_deformed)),
            ("clumps_distance", offset_of!(CullCounters, clumps_distance)),
            ("clumps_frustum", offset_of!(CullCounters, clumps_frustum)),
            ("clumps_edge_on", offset_of!(CullCounters, clumps_edge_on)),
            ("clumps_drawn", offset_of!(CullCounters, clumps_drawn)),
            ("refined_tested", offset_of!(CullCounters, refined_tested)),
            ("refined_culled", offset_of!(CullCounters, refined_culled)),
            ("refined_drawn", offset_of!(CullCounters, refined_drawn)),
        ],
    );
    check(
        &cull,
        "DrawArgs",
        size_of::<DrawArgs>(),
        &[
            ("vertex_count", offset_of!(DrawArgs, vertex_count)),
            ("instance_count", offset_of!(DrawArgs, instance_count)),
            ("first_vertex", offset_of!(DrawArgs, first_vertex)),
            ("first_instance", offset_of!(DrawArgs, first_instance)),
        ],
    );
    // wgpu reads the indirect buffer as its own DrawIndirectArgs.
    assert_eq!(size_of::<DrawArgs>(), size_of::<wgpu::util::DrawIndirectArgs>());
}

#[test]
fn clump_is_at_most_32_bytes() {
    assert_eq!(size_of::<Clump>(), 32);
}

/// `#import` puts each module in once, its own imports first; an unknown
/// module is an error naming it.
#[test]
fn imports_resolve_once_in_order() {
    let lookup = |name: &str| match name {
        "a.wgsl" => Some("#import b.wgsl\nA".to_string()),
        "b.wgsl" => Some("B".to_string()),
        _ => None,
    };
    let src = shaders::resolve_imports("// kernel\n#import a.wgsl\n#import b.wgsl\nK", &lookup).unwrap();
    assert_eq!(src, "B\nA\n// kernel\nK\n");
    let e = shaders::resolve_imports("#import nope.wgsl\n", &lookup).unwrap_err();
    assert!(e.contains("nope.wgsl"), "{e}");
    // Every kernel's imports exist, and no shared constant is defined twice.
    for k in shaders::ALL {
        let src = k.source();
        for (name, _) in shaders::constants::all() {
            let defs = src.matches(&format!("const {name}:")).count();
            assert!(defs <= 1, "{}: {name} defined {defs} times", k.name);
        }
    }
}
