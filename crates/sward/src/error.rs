//! The library's error type. Each variant names the input that caused it.

use std::path::PathBuf;

/// Result alias for sward.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Reads a text file; a failure is [`Error::Io`] naming it.
pub(crate) fn read_text(path: &std::path::Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|reason| Error::Io {
        path: path.to_path_buf(),
        reason,
    })
}

/// Everything that can go wrong in sward.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// No GPU adapter matched the request (backends from `WGPU_BACKEND`,
    /// fallback from `WGPU_FORCE_FALLBACK_ADAPTER`).
    #[error("no GPU adapter found for backends {backends} (fallback adapter forced: {forced_fallback}); on a machine without a GPU install Mesa's lavapipe (Debian: mesa-vulkan-drivers)")]
    NoAdapter {
        /// The backends that were searched.
        backends: String,
        /// Whether `WGPU_FORCE_FALLBACK_ADAPTER` asked for a software adapter.
        forced_fallback: bool,
    },
    /// `WGPU_ADAPTER_NAME` named an adapter that does not exist.
    #[error("WGPU_ADAPTER_NAME={name:?} matches none of the adapters: {available:?}")]
    AdapterNotFound {
        /// The requested name (a case-insensitive substring).
        name: String,
        /// Names of the adapters that exist.
        available: Vec<String>,
    },
    /// The adapter refused to create a device.
    #[error("the adapter {adapter:?} could not create a device: {reason}")]
    RequestDevice {
        /// Adapter name.
        adapter: String,
        /// wgpu's reason (in the message, so not also a `source()`:
        /// error reporters would print it twice).
        reason: wgpu::RequestDeviceError,
    },
    /// A file could not be read.
    #[error("cannot read {path}: {reason}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error (in the message, so not also a `source()`).
        reason: std::io::Error,
    },
    /// A file could not be written (an output PNG, APNG, cache or report).
    #[error("cannot write {path}: {reason}")]
    Write {
        /// The file or folder.
        path: PathBuf,
        /// The OS error (in the message, so not also a `source()`).
        reason: std::io::Error,
    },
    /// The GPU had no memory left for an allocation.
    #[error("the GPU is out of memory for {what} ({requested})")]
    OutOfMemory {
        /// What was being allocated.
        what: String,
        /// The size asked for (with unit).
        requested: String,
    },
    /// A PNG file could not be decoded or has a layout sward does not accept.
    #[error("{path}: {reason}")]
    Image {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// A parameter is out of its valid range (NaN, negative, zero where a size is needed…).
    #[error("invalid {name}: {reason}")]
    InvalidParameter {
        /// The parameter, as the API or the CLI names it.
        name: &'static str,
        /// Why it is rejected.
        reason: String,
    },
    /// The adapter cannot render with the requested MSAA sample count.
    #[error("MSAA with {requested} samples is not supported by adapter {adapter:?} for {format:?}; supported: {supported:?}")]
    UnsupportedSampleCount {
        /// The requested sample count.
        requested: u32,
        /// Sample counts the adapter offers.
        supported: Vec<u32>,
        /// The render target format.
        format: wgpu::TextureFormat,
        /// Adapter name.
        adapter: String,
    },
    /// A host's render target cannot be used by the grass layer: a format
    /// that is not renderable or not a depth format, or a depth view the
    /// layer cannot read.
    #[error("target {format:?} ({role}): {reason}")]
    UnsupportedTarget {
        /// The format the host gave.
        format: wgpu::TextureFormat,
        /// Which target: "colour", "depth" or "depth view".
        role: &'static str,
        /// Why it cannot be used.
        reason: String,
    },
    /// A collider mesh cannot be used (no triangles, NaN vertices, degenerate, open, OBJ syntax).
    #[error("collider mesh {mesh}: {reason}")]
    InvalidMesh {
        /// The mesh (file path or built-in name).
        mesh: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A ground mesh (`[terrain] mesh`) cannot be grown on: no triangles, degenerate or non-finite triangles, no texture coordinates for `mapping = "uv"`, OBJ syntax.
    #[error("ground mesh {mesh}: {reason}")]
    InvalidGroundMesh {
        /// The mesh (file path or built-in name).
        mesh: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The lighting cache file cannot be used (corrupt, other version or other inputs).
    #[error("lighting cache {path}: {reason}")]
    Cache {
        /// The cache file.
        path: PathBuf,
        /// Why it is not used.
        reason: String,
    },
    /// A scene file is malformed: syntax, an unknown field or a bad value.
    #[error("scene file {path}{}: {message}", line.map(|l| format!(":{l}")).unwrap_or_default())]
    SceneFile {
        /// The file (or `<embedded default scene>` for the built-in default).
        path: String,
        /// The 1-based line of the value (or of its entry or section), where known.
        line: Option<usize>,
        /// The value, as `section.field` or `collider[2] "ball".radius`, for value errors.
        field: Option<String>,
        /// What is wrong (the field first, for value errors).
        message: String,
    },
    /// A buffer or texture would exceed what the device can hold.
    #[error("{what} needs {requested} but the device allows at most {limit}")]
    TooLarge {
        /// What was being allocated.
        what: String,
        /// The size asked for (with unit).
        requested: String,
        /// The device limit (with unit).
        limit: String,
    },
    /// A streamed field's pool of tile slots cannot hold the tiles near
    /// the eye (with those kept while they recover).
    #[error("the stream pool of {slots} slots cannot hold {what}: {needed} tiles are needed; use at least {suggest} slots (StreamConfig::slots, or stream_slots in the scene's [terrain])")]
    StreamPoolTooSmall {
        /// The tiles asked for.
        what: String,
        /// Slots in the pool.
        slots: u32,
        /// Tiles that had to be resident at once.
        needed: u64,
        /// A pool size that would hold them.
        suggest: u64,
    },
    /// A [`crate::GrassLayer`] frame call out of order: each frame is
    /// `prepare`, `record_compute`, `record_culling`, `draw` (in the
    /// host's pass), `end_frame`.
    #[error("GrassLayer::{call} out of order: {expected}")]
    FrameOrder {
        /// The call.
        call: &'static str,
        /// What it needs first.
        expected: &'static str,
    },
    /// The GPU reported a validation or out-of-memory error for an operation.
    #[error("GPU error during {during}: {message}")]
    Gpu {
        /// The operation.
        during: String,
        /// wgpu's message.
        message: String,
    },
}

impl Error {
    pub(crate) fn invalid(name: &'static str, reason: impl Into<String>) -> Self {
        Error::InvalidParameter {
            name,
            reason: reason.into(),
        }
    }
}

/// Checks that `value` is finite and inside `range`, naming the parameter
/// and the bound (with `unit`) in the error.
pub(crate) fn check_range(
    name: &'static str,
    value: f32,
    range: std::ops::RangeInclusive<f32>,
    unit: &str,
) -> Result<()> {
    if value.is_finite() && range.contains(&value) {
        return Ok(());
    }
    let unit = if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    };
    Err(Error::invalid(
        name,
        format!("{value}{unit} is outside {}..={}{unit}", range.start(), range.end()),
    ))
}
