//! Frame statistics of the viewer: the last frame's numbers for the HUD and
//! `stats FILE.json`, and the history the medians come from.

use crate::summary::median;
use serde::Serialize;
use std::collections::BTreeMap;
use sward::{FrameStats, SimStats};

/// Frames left out of the medians: the first ones compile pipelines and
/// render the cube maps.
const WARMUP: usize = 2;

/// What `stats FILE.json` writes.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Record {
    /// Frames rendered so far (the last one's number + 1).
    pub frame: u64,
    /// Simulation time, seconds.
    pub time: f32,
    /// Frames per second over the last second of wall time (or fewer frames).
    pub fps: f64,
    /// CPU milliseconds of the last frame: simulation step, render, blit, HUD, present.
    pub cpu_frame_ms: f64,
    /// Median CPU frame milliseconds over the frames after the first two.
    pub cpu_frame_ms_median: f64,
    /// Frames the medians are taken over.
    pub median_frames: usize,
    /// Clumps in the field.
    pub clumps: u32,
    /// Clumps in the drawn ranges.
    pub drawn_clumps: u32,
    /// Tiles that passed view culling.
    pub visible_tiles: u32,
    /// Whether a collision system runs.
    pub collisions: bool,
    /// Possibly colliding tiles.
    pub colliding_tiles: u32,
    /// Recovering tiles.
    pub recovering_tiles: u32,
    /// Clumps the collision pass tested.
    pub clumps_tested: u32,
    /// Clumps in contact in the last step.
    pub contacts: u32,
    /// Clumps with a refined mesh.
    pub deformed_clumps: u32,
    /// Slots of the pool.
    pub pool_capacity: u32,
    /// `deformed_clumps / pool_capacity`.
    pub pool_occupancy: f64,
    /// Contacts that found the pool full in the last step.
    pub pool_overflow: u32,
    /// GPU milliseconds per pass of the last frame (render and simulation).
    pub gpu_ms: BTreeMap<String, f64>,
    /// Median GPU milliseconds per pass over the frames after the first two.
    pub gpu_ms_median: BTreeMap<String, f64>,
    /// MSAA samples.
    pub msaa: u32,
    /// Whether alpha-to-coverage is in effect.
    pub alpha_to_coverage: bool,
    /// The present mode, e.g. "Fifo".
    pub present_mode: String,
    /// Simulation paused.
    pub paused: bool,
    /// Simulation seconds per real second (scripted: per 1/60 s frame).
    pub time_scale: f32,
    /// Window size in pixels.
    pub window: [u32; 2],
    /// Size of the rendered frame in pixels.
    pub frame_size: [u32; 2],
    /// Centre of the driven ball, if there is one.
    pub ball: Option<[f32; 3]>,
}

/// Statistics gathered over the run.
#[derive(Default)]
pub struct History {
    cpu_ms: Vec<f64>,
    gpu_ms: BTreeMap<&'static str, Vec<f64>>,
    frame_ends: std::collections::VecDeque<std::time::Instant>,
    /// The latest record.
    pub last: Record,
}

impl History {
    /// Adds a frame: its CPU time and the render and simulation stats.
    /// `sim` is `None` for frames without a simulation step (paused).
    pub fn push(&mut self, cpu_ms: f64, frame: &FrameStats, sim: Option<&SimStats>) {
        let now = std::time::Instant::now();
        self.frame_ends.push_back(now);
        while self.frame_ends.len() > 2 && now - self.frame_ends[0] > std::time::Duration::from_secs(1) {
            self.frame_ends.pop_front();
        }
        let counted = self.cpu_ms.len() >= WARMUP;
        self.cpu_ms.push(cpu_ms);
        let r = &mut self.last;
        r.frame += 1;
        r.cpu_frame_ms = cpu_ms;
        r.fps = match (self.frame_ends.front(), self.frame_ends.len()) {
            (Some(first), n) if n > 1 => (n - 1) as f64 / (now - *first).as_secs_f64().max(1e-9),
            _ => 1e3 / cpu_ms.max(1e-6),
        };
        r.clumps = frame.clumps;
        r.drawn_clumps = frame.drawn_clumps;
        r.visible_tiles = frame.visible_tiles;
        r.gpu_ms.clear();
        let passes = frame.passes.iter().chain(sim.iter().flat_map(|s| s.passes.iter()));
        for p in passes {
            r.gpu_ms.insert(p.pass.to_string(), p.ms);
            if counted {
                self.gpu_ms.entry(p.pass).or_default().push(p.ms);
            }
        }
        if let Some(s) = sim {
            r.colliding_tiles = s.colliding_tiles;
            r.recovering_tiles = s.recovering_tiles;
            r.clumps_tested = s.clumps_tested;
            r.contacts = s.contacts;
            r.deformed_clumps = s.deformed;
            r.pool_capacity = s.pool_capacity;
            r.pool_occupancy = s.deformed as f64 / s.pool_capacity.max(1) as f64;
            r.pool_overflow = s.pool_overflow;
        }
        let warm = &self.cpu_ms[WARMUP.min(self.cpu_ms.len() - 1)..];
        r.median_frames = warm.len();
        r.cpu_frame_ms_median = median(warm);
        r.gpu_ms_median = self.gpu_ms.iter().map(|(k, v)| (k.to_string(), median(v))).collect();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sward::gpu::PassTime;

    #[test]
    fn medians_leave_out_the_warm_up_frames() {
        let mut h = History::default();
        for (i, ms) in [100.0, 50.0, 10.0, 12.0, 11.0].into_iter().enumerate() {
            let frame = FrameStats {
                passes: vec![PassTime {
                    pass: "grass quads",
                    ms: ms / 10.0,
                }],
                ..Default::default()
            };
            let sim = SimStats {
                deformed: i as u32,
                pool_capacity: 8,
                ..Default::default()
            };
            h.push(ms, &frame, Some(&sim));
        }
        let r = &h.last;
        assert_eq!((r.frame, r.median_frames), (5, 3));
        assert_eq!(r.cpu_frame_ms_median, 11.0);
        assert_eq!(r.gpu_ms_median["grass quads"], 1.1);
        assert_eq!(r.gpu_ms["grass quads"], 1.1);
        assert_eq!((r.deformed_clumps, r.pool_occupancy), (4, 0.5));
    }
}
