// Levels of detail of a deformed clump's refined mesh (issue 30): the patch
// through its rows x cols grid is drawn with fewer segments the fewer pixels
// the clump covers, so a distant trampled clump costs about what a card does.
// Rust mirror: sward::render::refined_lod.

// Segments (along the rows, along the columns) of level `level`: 0 the
// full patch (`samples` per grid cell side), 1 two samples a cell, 2 the
// grid itself (the paper's faceted mesh), 3 every other grid line (a bent
// strip), 4 one quad from the root to the top.
fn refined_level_grid(level: u32, rows: u32, cols: u32, samples: u32) -> vec2<u32> {
    let cells = vec2<u32>(rows - 1u, cols - 1u);
    switch level {
        case 0u: { return cells * samples; }
        case 1u: { return cells * min(samples, 2u); }
        case 2u: { return cells; }
        case 3u: { return max(cells / 2u, vec2<u32>(1u)); }
        default: { return vec2<u32>(1u); }
    }
}

// The coarsest level whose segments along the clump's height span at most
// `segment_px` pixels, for a clump `pixels` tall on screen; level 0 when
// none does or the size is unknown (pixels <= 0 or segment_px <= 0).
fn refined_level(pixels: f32, segment_px: f32, rows: u32, cols: u32, samples: u32) -> u32 {
    if !(pixels > 0.0) || !(segment_px > 0.0) {
        return 0u;
    }
    for (var l = REFINED_LEVELS - 1u; l > 0u; l--) {
        let segments = refined_level_grid(l, rows, cols, samples).x;
        if pixels <= segment_px * f32(segments) {
            return l;
        }
    }
    return 0u;
}

// Height in pixels on a screen `viewport_h` tall of a clump `height` metres
// tall at `p`: the view-projection's y row scales metres at unit depth, its
// w row gives the depth. 0 (unknown) behind or at the eye.
fn refined_pixels(view_proj: mat4x4<f32>, p: vec3<f32>, height: f32, viewport_h: f32) -> f32 {
    let w = dot(vec4<f32>(view_proj[0].w, view_proj[1].w, view_proj[2].w, view_proj[3].w), vec4<f32>(p, 1.0));
    let scale = length(vec3<f32>(view_proj[0].y, view_proj[1].y, view_proj[2].y));
    if !(w > 1e-3) {
        return 0.0;
    }
    return height * scale * 0.5 * viewport_h / w;
}
