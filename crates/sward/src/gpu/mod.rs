//! Adapter and device, readback, GPU timers.

mod context;
pub mod layout;
pub mod pipeline;
pub mod readback;
pub mod ring;
pub(crate) mod timer;

pub use context::{list_adapters, GpuContext};
pub use timer::{GpuTimer, PassTime};

/// Layers to allocate for a 2D array texture of `layers` square layers
/// that is bound as `D2Array`: wgpu's GL backend fixes a texture's view
/// type at creation and takes one layer for `D2` and a multiple of six
/// square layers for a cube (array). One spare layer avoids both.
pub fn array_layers(layers: u32) -> u32 {
    if layers <= 1 || layers.is_multiple_of(6) {
        layers + 1
    } else {
        layers
    }
}
