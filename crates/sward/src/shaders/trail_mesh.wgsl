// The lasting trail a refined mesh leaves (pose.wgsl), shared by the
// collision and recover passes. Rust: field::trail::mesh_dir.
#import layout.wgsl
#import wind.wgsl
#import pose.wgsl
#import collision.wgsl

fn mesh_trail_dir(mesh: ptr<function, array<vec3<f32>, MAX_VERTS>>, c: Clump, rows: u32, cols: u32) -> u32 {
    let n = rows * cols;
    var bottom = vec3<f32>(0.0);
    var top = vec3<f32>(0.0);
    var free = vec3<f32>(0.0);
    for (var k = 0u; k < n; k++) {
        let v = (*mesh)[k];
        if k < cols {
            bottom += v;
        } else {
            free += v;
        }
        if k >= n - cols {
            top += v;
        }
    }
    let w = 1.0 / f32(cols);
    let height = unpack2x16float(c.size).y;
    return refined_trail_dir(bottom * w, top * w, free / f32(n - cols), clump_up(c), height);
}
