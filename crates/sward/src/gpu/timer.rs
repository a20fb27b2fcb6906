//! Per-pass GPU time from timestamp queries.
//!
//! Each pass asks for a pair of timestamps (begin, end). The timer resolves
//! them after the frame and reports milliseconds per pass. On adapters
//! without `TIMESTAMP_QUERY` every method is a no-op and `read` returns an
//! empty list, so callers need no special case.

use crate::{gpu::readback, GpuContext, Result};

/// GPU time of one pass.
#[derive(Clone, Debug, PartialEq)]
pub struct PassTime {
    /// Pass label ("terrain", "grass", …).
    pub pass: &'static str,
    /// Milliseconds between the pass's begin and end timestamps.
    pub ms: f64,
}

/// Timestamp pairs for up to `capacity` passes per frame.
pub struct GpuTimer {
    queries: Option<(wgpu::QuerySet, wgpu::Buffer)>,
    capacity: u32,
    used: Vec<&'static str>,
    period_ns: f64,
}

impl GpuTimer {
    /// A timer for `capacity` passes; inert when the device lacks timestamps.
    pub fn new(ctx: &GpuContext, capacity: u32) -> Self {
        let queries = ctx.has_timestamps().then(|| {
            let set = ctx.device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("sward pass timestamps"),
                ty: wgpu::QueryType::Timestamp,
                count: capacity * 2,
            });
            let resolve = ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("sward timestamp resolve"),
                size: capacity as u64 * 16,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            (set, resolve)
        });
        Self {
            queries,
            capacity,
            used: Vec::new(),
            period_ns: ctx.queue.get_timestamp_period() as f64,
        }
    }

    /// A timer that records nothing.
    pub fn inert() -> Self {
        Self {
            queries: None,
            capacity: 0,
            used: Vec::new(),
            period_ns: 1.0,
        }
    }

    /// Whether timestamps are recorded.
    pub fn enabled(&self) -> bool {
        self.queries.is_some()
    }

    /// Forgets the passes of the previous frame.
    pub fn begin_frame(&mut self) {
        self.used.clear();
    }

    fn next_pair(&mut self, pass: &'static str) -> Option<(&wgpu::QuerySet, u32)> {
        let (set, _) = self.queries.as_ref()?;
        if self.used.len() as u32 >= self.capacity {
            log::warn!("GPU timer full: pass {pass} is not timed");
            return None;
        }
        let i = self.used.len() as u32;
        self.used.push(pass);
        Some((set, i * 2))
    }

    /// A begin/end pair for work spread over several passes (e.g. the six
    /// faces of every cube map): the first pass writes index `i`, the last `i + 1`.
    pub fn span(&mut self, pass: &'static str) -> Option<(wgpu::QuerySet, u32)> {
        self.next_pair(pass).map(|(set, i)| (set.clone(), i))
    }

    /// Timestamp writes for a render pass named `pass`.
    pub fn render_pass(&mut self, pass: &'static str) -> Option<wgpu::RenderPassTimestampWrites<'_>> {
        self.next_pair(pass)
            .map(|(query_set, i)| wgpu::RenderPassTimestampWrites {
                query_set,
                beginning_of_pass_write_index: Some(i),
                end_of_pass_write_index: Some(i + 1),
            })
    }

    /// Timestamp writes for a compute pass named `pass`.
    pub fn compute_pass(&mut self, pass: &'static str) -> Option<wgpu::ComputePassTimestampWrites<'_>> {
        self.next_pair(pass)
            .map(|(query_set, i)| wgpu::ComputePassTimestampWrites {
                query_set,
                beginning_of_pass_write_index: Some(i),
                end_of_pass_write_index: Some(i + 1),
            })
    }

    /// Records the resolve of this frame's queries into `encoder`.
    pub fn resolve(&self, encoder: &mut wgpu::CommandEncoder) {
        if let Some((set, buf)) = &self.queries {
            if !self.used.is_empty() {
                encoder.resolve_query_set(set, 0..self.used.len() as u32 * 2, buf, 0);
            }
        }
    }

    /// Reads back the resolved times (after the frame was submitted; waits
    /// for the GPU: tests and tools. A frame loop copies
    /// [`GpuTimer::resolved`] into a readback ring instead).
    pub fn read(&self, ctx: &GpuContext) -> Result<Vec<PassTime>> {
        let Some((buf, bytes)) = self.resolved() else {
            return Ok(Vec::new());
        };
        let ticks: Vec<u64> = readback::read_pod(ctx, buf, bytes as usize / 8)?;
        Ok(self.times(&self.used, &ticks))
    }

    /// The resolve buffer and the bytes this frame's queries fill (after
    /// [`GpuTimer::resolve`]); `None` when nothing was timed.
    pub fn resolved(&self) -> Option<(&wgpu::Buffer, u64)> {
        let (_, buf) = self.queries.as_ref()?;
        (!self.used.is_empty()).then_some((buf, self.used.len() as u64 * 16))
    }

    /// This frame's timed passes, in query order.
    pub fn passes(&self) -> &[&'static str] {
        &self.used
    }

    /// [`GpuTimer::times`] from the resolved ticks' bytes (u64s, in any
    /// alignment) into `out` (cleared first; its allocation reused).
    pub fn times_from_bytes(&self, passes: &[&'static str], ticks: &[u8], out: &mut Vec<PassTime>) {
        let tick = |k: usize| -> u64 { bytemuck::pod_read_unaligned(&ticks[8 * k..8 * k + 8]) };
        let n = ticks.len() / 8;
        out.clear();
        out.extend(
            passes
                .iter()
                .enumerate()
                .filter(|(i, _)| 2 * i + 1 < n)
                .map(|(i, &pass)| PassTime {
                    pass,
                    ms: tick(2 * i + 1).saturating_sub(tick(2 * i)) as f64 * self.period_ns * 1e-6,
                }),
        );
    }

    /// Milliseconds per pass from resolved ticks (begin, end per pass).
    pub fn times(&self, passes: &[&'static str], ticks: &[u64]) -> Vec<PassTime> {
        let mut out = Vec::new();
        self.times_from_bytes(passes, bytemuck::cast_slice(ticks), &mut out);
        out
    }
}
