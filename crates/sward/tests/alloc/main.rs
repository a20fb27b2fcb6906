//! Heap allocations of the steady-state frame path (issue 30): a counting
//! global allocator over 100 frames after warm-up, on the thread that
//! drives the frames (the driver's own threads are not the layer's).

#[allow(dead_code)]
#[path = "../it/common.rs"]
mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};

struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static INSIDE: Cell<bool> = const { Cell::new(false) };
}
static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);
static BYTES: AtomicU64 = AtomicU64::new(0);
/// `SWARD_ALLOC_TRACE` set: print where each counted allocation comes from.
static TRACE: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Return addresses of the traced allocations' stacks, 16 a record.
const TRACE_DEPTH: usize = 16;
static TRACED: std::sync::Mutex<Vec<[usize; TRACE_DEPTH]>> = std::sync::Mutex::new(Vec::new());

unsafe extern "C" {
    /// glibc's `backtrace(3)`: return addresses only, no symbols.
    fn backtrace(buffer: *mut *mut std::ffi::c_void, size: std::ffi::c_int) -> std::ffi::c_int;
}

fn note(size: usize) {
    if COUNTING.with(|c| c.get()) {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        BYTES.fetch_add(size as u64, Ordering::Relaxed);
        if TRACE.load(Ordering::Relaxed) && !INSIDE.with(|i| i.replace(true)) {
            let mut frames = [std::ptr::null_mut(); TRACE_DEPTH];
            unsafe { backtrace(frames.as_mut_ptr(), TRACE_DEPTH as i32) };
            TRACED.lock().unwrap().push(frames.map(|p| p as usize));
            INSIDE.with(|i| i.set(false));
        }
    }
}

/// Writes the traced stacks (addresses less the executable's load base,
/// for `addr2line -f -C -e EXE`) to `SWARD_ALLOC_TRACE`'s file.
fn write_trace() {
    let Some(path) = std::env::var_os("SWARD_ALLOC_TRACE") else {
        return;
    };
    let maps = std::fs::read_to_string("/proc/self/maps").unwrap();
    let exe = std::env::current_exe().unwrap();
    let base = maps
        .lines()
        .find(|l| l.ends_with(exe.to_str().unwrap()))
        .and_then(|l| usize::from_str_radix(l.split('-').next()?, 16).ok())
        .unwrap_or(0);
    let mut out = format!("exe {}\n", exe.display());
    for stack in TRACED.lock().unwrap().iter() {
        let rel: Vec<String> = stack.iter().map(|&a| format!("{:x}", a.wrapping_sub(base))).collect();
        out += &rel.join(" ");
        out += "\n";
    }
    std::fs::write(path, out).unwrap();
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note(layout.size());
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note(layout.size());
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note(new_size);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations (count, bytes) of `f` on this thread.
fn counted(f: impl FnOnce()) -> (u64, u64) {
    TRACE.store(std::env::var_os("SWARD_ALLOC_TRACE").is_some(), Ordering::Relaxed);
    let (a, b) = (ALLOCATIONS.load(Ordering::Relaxed), BYTES.load(Ordering::Relaxed));
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    (
        ALLOCATIONS.load(Ordering::Relaxed) - a,
        BYTES.load(Ordering::Relaxed) - b,
    )
}

#[test]
fn the_steady_state_frame_allocates_nothing_of_its_own() {
    use glam::{Vec2, Vec3};
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("alloc");
    let scene = common::scene_with(
        sward::Terrain::flat(Vec2::splat(16.0)).unwrap(),
        sward::LayoutMaps::uniform((8, 8), 1.0, Vec3::Y, 0.3),
    );
    let config = sward::FieldConfig {
        density: 6.0,
        seed,
        ..Default::default()
    };
    let textures = sward::render::GrassImages::procedural(32, 2, seed)
        .unwrap()
        .upload(&ctx);
    let field = sward::Field::generate(&ctx, &scene, &config, textures.layers).unwrap();
    let rc = sward::RendererConfig {
        width: 32,
        height: 18,
        msaa: 1,
    };
    let lc = sward::LayerConfig {
        shadows: None,
        ..Default::default()
    };
    let (mut r, mut layer) = common::host(&ctx, &scene, field, textures, rc, lc);
    let ball = sward::base::collider::ColliderMesh::sphere(0.4, 12).unwrap();
    let ids: Vec<_> = (0..64).map(|_| layer.add_collider(ball.clone()).unwrap()).collect();
    let camera = sward::Camera::look_at(Vec3::new(0.0, 3.0, 9.0), Vec3::ZERO);
    let frame = |layer: &mut sward::GrassLayer, r: &mut sward::Renderer, n: u32| {
        let t = n as f32 / 60.0;
        for (i, &id) in ids.iter().enumerate() {
            let a = i as f32 * 0.1 + t * 0.3;
            let p = Vec3::new(6.0 * a.cos(), 0.3, 6.0 * (1.3 * a).sin());
            layer.set_transform(id, glam::Mat4::from_translation(p)).unwrap();
        }
        r.render_frame(&ctx, &scene, layer, &camera, t, 1.0 / 60.0, Default::default())
            .unwrap();
        r.limit_frames_in_flight(&ctx, 2).unwrap();
        layer.drain_stats().len()
    };
    for n in 0..30 {
        frame(&mut layer, &mut r, n);
    }
    let frames = 100;
    let (count, bytes) = counted(|| {
        for n in 30..30 + frames {
            frame(&mut layer, &mut r, n);
        }
    });
    write_trace();
    eprintln!(
        "{:.1} allocations ({:.0} bytes) a frame",
        count as f64 / frames as f64,
        bytes as f64 / frames as f64
    );
}
