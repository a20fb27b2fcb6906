//! Resident memory of a long `sward render` run stops growing after warm-up.
//!
//! The binary renders the default scene (collisions, lighting volumes, GPU
//! culling, 4x MSAA) at 64x36 without saving frames; the test samples the
//! child's resident set (`VmRSS`) at every frame line it prints. A leak of
//! 100 kB per frame fails the bound below. Linux only (`/proc`).

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};

const FRAMES: u32 = 320;
/// Frames before the first sample counted: pipelines, caches and the
/// driver's pools fill up first.
const WARMUP: u32 = 80;
/// Frames whose peak resident set is compared, at each end of the counted
/// frames (their ends lie 180 frames apart).
const WINDOW: usize = 60;
/// Growth allowed between the two windows' peaks: 8 MiB over 180 frames is
/// about 45 kB per frame, so a 100 kB/frame leak (18 MiB) fails (allocator
/// noise of the peaks seen on lavapipe: < 2 MiB).
const BOUND_KIB: u64 = 8 * 1024;

fn rss_kib(pid: u32) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

#[test]
fn resident_memory_stops_growing_after_warm_up() {
    if !std::path::Path::new("/proc/self/status").exists() {
        eprintln!("skipping: no /proc on this system");
        return;
    }
    let mut child = Command::new(env!("CARGO_BIN_EXE_sward"))
        .args(["render", "--size", "64x36", "--fps", "60", "--no-save", "--frames"])
        .arg(FRAMES.to_string())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starting sward render");
    let pid = child.id();
    let stdout = BufReader::new(child.stdout.take().unwrap());
    let mut samples = Vec::new();
    let mut adapter = String::new();
    for line in stdout.lines() {
        let line = line.unwrap();
        if let Some(a) = line.strip_prefix("adapter: ") {
            adapter = a.to_string();
        }
        if let Some(rest) = line.strip_prefix("frame ") {
            let n: u32 = rest.split(':').next().unwrap().parse().unwrap();
            if let Some(kib) = rss_kib(pid) {
                samples.push((n, kib));
            }
        }
    }
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    if !out.status.success() {
        if stderr.contains("no GPU adapter") && std::env::var("SWARD_REQUIRE_GPU").as_deref() != Ok("1") {
            eprintln!("skipping: {stderr}");
            return;
        }
        panic!("sward render failed: {stderr}");
    }
    let counted: Vec<_> = samples.iter().filter(|(n, _)| *n >= WARMUP).collect();
    assert!(counted.len() > 2 * WINDOW, "too few samples: {}", counted.len());
    let (first, last) = (counted[0], counted[counted.len() - 1]);
    // The resident set swings by tens of MiB from frame to frame where the
    // driver maps and unmaps a large transient block (lavapipe at 80k
    // clumps: 27 MiB), so one sample against another says nothing; a leak
    // raises the peak of the last frames over the peak of the first.
    let peak = |w: &[&(u32, u64)]| w.iter().map(|s| s.1).max().unwrap();
    let (early, late) = (peak(&counted[..WINDOW]), peak(&counted[counted.len() - WINDOW..]));
    let growth = late.saturating_sub(early);
    eprintln!(
        "rss on {adapter}: frames {}-{} peak {early} KiB, frames {}-{} peak {late} KiB \
         (growth {growth} KiB, bound {BOUND_KIB} KiB)",
        first.0,
        counted[WINDOW - 1].0,
        counted[counted.len() - WINDOW].0,
        last.0
    );
    assert!(
        growth <= BOUND_KIB,
        "resident memory grew by {growth} KiB from frame {} to frame {} (bound {BOUND_KIB} KiB) on {adapter}. \
         Note: lavapipe of Mesa 22.x leaks about 1-3 MB per frame in its own queue thread; \
         use Mesa >= 25 (Debian 12: bookworm-backports), as .ci/run does.",
        first.0,
        last.0
    );
}
