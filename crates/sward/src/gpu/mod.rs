//! Adapter and device, readback, GPU timers.

pub mod ceilings;
mod context;
pub mod layout;
pub mod readback;
pub mod timer;

pub use context::{list_adapters, GpuContext};
pub use timer::{GpuTimer, PassTime};
