//! Heap allocations of the steady-state frame path (issue 30): a counting
//! global allocator over 100 frames after warm-up, on the thread that
//! drives the frames (the driver's own threads are not the layer's).
//! `SWARD_ALLOC_DUMP=FILE` appends the traced allocations' stacks to FILE.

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
/// Set while the allocations' stacks are captured (a few frames only:
/// capturing is slow).
static TRACE: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);
/// Captured stacks, resolved after the counted frames.
static TRACED: std::sync::Mutex<Vec<std::backtrace::Backtrace>> = std::sync::Mutex::new(Vec::new());

fn note(size: usize) {
    if COUNTING.with(|c| c.get()) {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        BYTES.fetch_add(size as u64, Ordering::Relaxed);
        if TRACE.load(Ordering::Relaxed) && !INSIDE.with(|i| i.replace(true)) {
            let bt = std::backtrace::Backtrace::force_capture();
            TRACED.lock().unwrap().push(bt);
            INSIDE.with(|i| i.set(false));
        }
    }
}

/// Whose an allocation is, by the source file of the innermost frame
/// that is neither the standard library nor this test: `wgpu` (wgpu, its
/// HAL, naga and the crates they allocate through) or the sward function
/// and file:line.
fn owner(bt: &std::backtrace::Backtrace) -> String {
    let text = format!("{bt}");
    let mut symbol = "";
    for line in text.lines().map(str::trim) {
        let Some(at) = line.strip_prefix("at ") else {
            // "N: symbol" (line tables name functions without their paths).
            symbol = line.split_once(": ").map_or(line, |(_, s)| s);
            continue;
        };
        let library = [
            "library/std/",
            "library/alloc/",
            "library/core/",
            "/rustc/",
            "tests/alloc/",
        ];
        if library.iter().any(|l| at.contains(l)) {
            continue;
        }
        // The library's files, relative to its crate (as cargo builds it) or not.
        if let Some((_, file)) = at.split_once("crates/sward/src/").or(at.split_once("./src/")) {
            return format!("{symbol} ({file})");
        }
        return "wgpu".into();
    }
    "unknown".into()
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
fn counted(trace: bool, f: impl FnOnce()) -> (u64, u64) {
    TRACE.store(trace, Ordering::Relaxed);
    let (a, b) = (ALLOCATIONS.load(Ordering::Relaxed), BYTES.load(Ordering::Relaxed));
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    TRACE.store(false, Ordering::Relaxed);
    (
        ALLOCATIONS.load(Ordering::Relaxed) - a,
        BYTES.load(Ordering::Relaxed) - b,
    )
}

/// Allocations on the frame path with `colliders` balls circling the
/// field: the count and bytes over `frames` frames after a warm-up, and
/// the owners of those of the last few frames (traced), by count.
struct Counted {
    count: u64,
    bytes: u64,
    frames: u64,
    /// (owner, allocations) over the traced frames, most first.
    owners: Vec<(String, u64)>,
    traced_frames: u64,
}

fn frame_allocations(ctx: &sward::GpuContext, colliders: usize, frames: u32) -> Counted {
    use glam::{Vec2, Vec3};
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
    let textures = sward::render::GrassImages::procedural(32, 2, seed).unwrap().upload(ctx);
    let field = sward::Field::generate(ctx, &scene, &config, textures.layers).unwrap();
    let rc = sward::RendererConfig {
        width: 32,
        height: 18,
        msaa: 1,
    };
    let (mut r, mut layer) = common::host(ctx, &scene, field, textures, rc, Default::default());
    let ball = sward::base::collider::ColliderMesh::sphere(0.4, 12).unwrap();
    let ids: Vec<_> = (0..colliders)
        .map(|_| layer.add_collider(ball.clone()).unwrap())
        .collect();
    let camera = sward::Camera::look_at(Vec3::new(0.0, 3.0, 9.0), Vec3::ZERO);
    let mut frame = |n: u32| {
        let t = n as f32 / 60.0;
        for (i, &id) in ids.iter().enumerate() {
            let a = i as f32 * 0.1 + t * 0.3;
            let p = Vec3::new(6.0 * a.cos(), 0.3, 6.0 * (1.3 * a).sin());
            layer.set_transform(id, glam::Mat4::from_translation(p)).unwrap();
        }
        r.render_frame(ctx, &scene, &mut layer, &camera, t, 1.0 / 60.0, Default::default())
            .unwrap();
        r.limit_frames_in_flight(ctx, 2).unwrap();
    };
    let warm_up = 30;
    for n in 0..warm_up {
        frame(n);
    }
    let (count, bytes) = counted(false, || {
        (warm_up..warm_up + frames).for_each(|n| {
            frame(n);
        })
    });
    // Owners from a few more frames: capturing stacks is slow.
    let traced_frames = 3;
    counted(true, || {
        (0..traced_frames).for_each(|n| {
            frame(warm_up + frames + n);
        })
    });
    let mut owners: Vec<(String, u64)> = Vec::new();
    for bt in std::mem::take(&mut *TRACED.lock().unwrap()) {
        if let Some(p) = std::env::var_os("SWARD_ALLOC_DUMP") {
            use std::io::Write;
            let mut f = std::fs::OpenOptions::new().append(true).create(true).open(p).unwrap();
            writeln!(f, "=====\n{bt}").unwrap();
        }
        let o = owner(&bt);
        match owners.iter_mut().find(|e| e.0 == o) {
            Some(e) => e.1 += 1,
            None => owners.push((o, 1)),
        }
    }
    owners.sort_by_key(|o| std::cmp::Reverse(o.1));
    Counted {
        count,
        bytes,
        frames: frames as u64,
        owners,
        traced_frames: traced_frames as u64,
    }
}

impl Counted {
    fn per_frame(&self) -> f64 {
        self.count as f64 / self.frames as f64
    }

    /// Allocations a traced frame not made inside wgpu.
    fn own_per_frame(&self) -> f64 {
        let own: u64 = self.owners.iter().filter(|o| o.0 != "wgpu").map(|o| o.1).sum();
        own as f64 / self.traced_frames as f64
    }

    fn report(&self, label: &str) {
        eprintln!(
            "{label}: {:.1} allocations ({:.0} bytes) a frame; {:.1} a frame outside wgpu",
            self.per_frame(),
            self.bytes as f64 / self.frames as f64,
            self.own_per_frame()
        );
        for (o, n) in &self.owners {
            eprintln!("  {:>6.1}  {o}", *n as f64 / self.traced_frames as f64);
        }
    }
}

/// sward's own code allocates nothing in the steady-state frame (wgpu
/// does, in encoding and submitting; those are counted and bounded), and
/// the count does not grow with the colliders.
#[test]
fn the_steady_state_frame_allocates_nothing_of_its_own() {
    // wgpu-core's debug build captures a backtrace on every resource lock
    // when RUST_BACKTRACE is set (an allocation a user's release build
    // never makes), and a capture inside the traced allocator would wait
    // on the backtrace lock that capture holds. This binary's only test
    // clears it before any capture has read it.
    // SAFETY: no other thread of this process reads the environment yet.
    unsafe { std::env::remove_var("RUST_BACKTRACE") };
    let Some(ctx) = common::gpu() else { return };
    let few = frame_allocations(&ctx, 64, 100);
    few.report("64 colliders");
    let many = frame_allocations(&ctx, 256, 100);
    many.report("256 colliders");
    for c in [&few, &many] {
        assert_eq!(c.own_per_frame(), 0.0, "allocations outside wgpu: {:?}", c.owners);
    }
    // wgpu's: a few hundred small ones a frame, not one per collider.
    assert!(few.per_frame() < 1500.0, "{:.0} allocations a frame", few.per_frame());
    assert!(
        many.per_frame() < few.per_frame() * 1.2 + 20.0,
        "{:.0} allocations a frame at 256 colliders, {:.0} at 64",
        many.per_frame(),
        few.per_frame()
    );
}
