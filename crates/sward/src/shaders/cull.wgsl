// Shared structs of the GPU visibility passes: tile records,
// cull parameters and counters, indirect draw arguments.
// Rust mirrors: sward::visibility::gpu_types.

// One tile (an octree leaf): its bounds and its clump range.
struct TileRecord {
    bounds_min: vec3<f32>,
    first: u32,
    bounds_max: vec3<f32>,
    count: u32,
}


struct CullParams {
    // Frustum planes, inward normals (xyz) and offsets (w).
    planes: array<vec4<f32>, 6>,
    // Level-0 size of the hierarchical depth pyramid, in pixels.
    hiz_size: vec2<u32>,
    hiz_levels: u32,
    tile_count: u32,
    // CULL_* bits of the stages that run.
    stages: u32,
    // |cos| between a quad's normal and the view ray below which it is edge-on.
    edge_cos: f32,
    // Metres added to every bounding sphere (float slack, refined-mesh deformation).
    margin: f32,
    // Slots of the refined-mesh pool.
    capacity: u32,
    // 1: the host's depth is reverse-Z (1 near, 0 far). The pyramid is
    // always stored standard (0 near, 1 far); clip depths are flipped to match.
    reverse_z: u32,
    // Pixels a refined mesh's segment may span (refined_lod.wgsl; 0: the full level).
    refined_segment_px: f32,
    // Refined grid: rows (bits 0..7), columns (8..15), patch samples (16..23).
    refined_grid: u32,
    // Frame height in pixels.
    viewport_height: f32,
}

// What the visibility passes culled, for the statistics.
struct CullCounters {
    tiles_visible: atomic<u32>,
    tiles_frustum: atomic<u32>,
    tiles_occluded: atomic<u32>,
    clumps_tested: atomic<u32>,
    clumps_deformed: atomic<u32>,
    clumps_distance: atomic<u32>,
    clumps_frustum: atomic<u32>,
    clumps_edge_on: atomic<u32>,
    clumps_drawn: atomic<u32>,
    refined_tested: atomic<u32>,
    refined_culled: atomic<u32>,
    refined_drawn: atomic<u32>,
}

// wgpu's DrawIndexedIndirectArgs (one per refined-mesh level of detail);
// the instance count is appended to atomically.
struct IndexedArgs {
    index_count: u32,
    instance_count: atomic<u32>,
    first_index: u32,
    base_vertex: u32,
    first_instance: u32,
}

// wgpu's DrawIndirectArgs; the instance count is appended to atomically.
struct DrawArgs {
    vertex_count: u32,
    instance_count: atomic<u32>,
    first_vertex: u32,
    first_instance: u32,
}


fn sphere_in_planes(planes: array<vec4<f32>, 6>, c: vec3<f32>, r: f32) -> bool {
    for (var i = 0u; i < 6u; i++) {
        if dot(planes[i].xyz, c) + planes[i].w < -r {
            return false;
        }
    }
    return true;
}

fn box_in_planes(planes: array<vec4<f32>, 6>, lo: vec3<f32>, hi: vec3<f32>) -> bool {
    for (var i = 0u; i < 6u; i++) {
        let n = planes[i].xyz;
        let p = select(lo, hi, n >= vec3<f32>(0.0));
        if dot(n, p) + planes[i].w < 0.0 {
            return false;
        }
    }
    return true;
}
