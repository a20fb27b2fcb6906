//! Headless device creation that honours wgpu's environment variables.

use crate::{Error, Result};

/// The device sward works on: either created headless, or handed in by an
/// engine that already owns one.
#[derive(Clone, Debug)]
pub struct GpuContext {
    /// The wgpu device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// What the adapter is (logged on creation, shown by the CLI).
    pub adapter_info: wgpu::AdapterInfo,
    /// Adapter, kept to query format features (MSAA sample counts). `None`
    /// when the context came from an engine's device.
    pub adapter: Option<wgpu::Adapter>,
}

/// `WGPU_BACKEND` if set, else the primary backends (Vulkan, Metal, DX12);
/// GL is tried only when none of those has an adapter.
fn backends_from_env() -> wgpu::Backends {
    wgpu::Backends::from_env().unwrap_or(wgpu::Backends::PRIMARY)
}

fn forced_fallback() -> bool {
    std::env::var("WGPU_FORCE_FALLBACK_ADAPTER")
        .map(|v| v == "1" || v.eq_ignore_ascii_case("true"))
        .unwrap_or(false)
}

fn new_instance(backends: wgpu::Backends) -> wgpu::Instance {
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
    desc.backends = backends;
    wgpu::Instance::new(desc)
}

/// Every adapter the instance sees on the backends of `WGPU_BACKEND`.
pub fn list_adapters() -> Vec<wgpu::AdapterInfo> {
    let backends = wgpu::Backends::from_env().unwrap_or(wgpu::Backends::all());
    let instance = new_instance(backends);
    pollster::block_on(instance.enumerate_adapters(backends))
        .iter()
        .map(|a| a.get_info())
        .collect()
}

async fn choose_adapter(backends: wgpu::Backends) -> Result<wgpu::Adapter> {
    pick_adapter(&new_instance(backends), backends, None).await
}

/// The adapter of `instance` that `WGPU_ADAPTER_NAME`, `WGPU_POWER_PREF` and
/// `WGPU_FORCE_FALLBACK_ADAPTER` ask for, and that can present to `surface`
/// when one is given.
async fn pick_adapter(
    instance: &wgpu::Instance,
    backends: wgpu::Backends,
    surface: Option<&wgpu::Surface<'_>>,
) -> Result<wgpu::Adapter> {
    if let Ok(name) = std::env::var("WGPU_ADAPTER_NAME") {
        let wanted = name.to_lowercase();
        let adapters = instance.enumerate_adapters(backends).await;
        let available: Vec<String> = adapters.iter().map(|a| a.get_info().name).collect();
        return adapters
            .into_iter()
            .filter(|a| surface.is_none_or(|s| a.is_surface_supported(s)))
            .find(|a| a.get_info().name.to_lowercase().contains(&wanted))
            .ok_or(Error::AdapterNotFound { name, available });
    }
    let forced = forced_fallback();
    instance
        .request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::from_env().unwrap_or(wgpu::PowerPreference::HighPerformance),
            force_fallback_adapter: forced,
            compatible_surface: surface,
            ..Default::default()
        })
        .await
        .map_err(|_| Error::NoAdapter {
            backends: format!("{backends:?}"),
            forced_fallback: forced,
        })
}

impl GpuContext {
    /// Creates a device without a window. Honours `WGPU_BACKEND`,
    /// `WGPU_ADAPTER_NAME`, `WGPU_POWER_PREF` and `WGPU_FORCE_FALLBACK_ADAPTER`,
    /// and logs the adapter it picked. Timestamp queries are enabled when the
    /// adapter has them.
    pub fn new_headless() -> Result<Self> {
        pollster::block_on(Self::new_headless_async())
    }

    /// Async form of [`GpuContext::new_headless`].
    pub async fn new_headless_async() -> Result<Self> {
        let mut adapter = choose_adapter(backends_from_env()).await;
        if matches!(adapter, Err(Error::NoAdapter { .. })) && wgpu::Backends::from_env().is_none() {
            adapter = choose_adapter(wgpu::Backends::all()).await;
        }
        Self::with_adapter(adapter?).await
    }

    /// A device on one of `backends`, whatever `WGPU_BACKEND` says (tests
    /// that compare backends); the other variables are honoured as in
    /// [`GpuContext::new_headless`].
    pub fn new_headless_on(backends: wgpu::Backends) -> Result<Self> {
        pollster::block_on(async { Self::with_adapter(choose_adapter(backends).await?).await })
    }

    /// A device on an adapter of `instance` that can present to `surface`
    /// (a window's, made by the same instance): for a viewer. Honours
    /// `WGPU_ADAPTER_NAME`, `WGPU_POWER_PREF` and
    /// `WGPU_FORCE_FALLBACK_ADAPTER` like [`GpuContext::new_headless`];
    /// the backends are the instance's.
    pub fn for_surface(instance: &wgpu::Instance, surface: &wgpu::Surface<'_>) -> Result<Self> {
        pollster::block_on(async {
            let backends = wgpu::Backends::from_env().unwrap_or(wgpu::Backends::all());
            let adapter = pick_adapter(instance, backends, Some(surface)).await?;
            Self::with_adapter(adapter).await
        })
    }

    /// Logs the adapter and creates its device, with timestamp queries when
    /// the adapter has them.
    async fn with_adapter(adapter: wgpu::Adapter) -> Result<Self> {
        let info = adapter.get_info();
        log::info!(
            "adapter: {} ({:?}, {:?}, driver {} {})",
            info.name,
            info.backend,
            info.device_type,
            info.driver,
            info.driver_info
        );
        // Adapter-specific format features unlock 2x and 8x MSAA where the
        // hardware has them (WebGPU guarantees only 1x and 4x).
        let optional = wgpu::Features::TIMESTAMP_QUERY | wgpu::Features::TEXTURE_ADAPTER_SPECIFIC_FORMAT_FEATURES;
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("sward device"),
                required_features: adapter.features() & optional,
                required_limits: adapter.limits(),
                ..Default::default()
            })
            .await
            .map_err(|source| Error::RequestDevice {
                adapter: info.name.clone(),
                reason: source,
            })?;
        Ok(Self {
            device,
            queue,
            adapter_info: info,
            adapter: Some(adapter),
        })
    }

    /// Wraps a device an engine already owns. sward uses only the features the
    /// device has; GPU timers are off unless it has `TIMESTAMP_QUERY`.
    pub fn from_device(device: wgpu::Device, queue: wgpu::Queue, adapter_info: wgpu::AdapterInfo) -> Self {
        Self {
            device,
            queue,
            adapter_info,
            adapter: None,
        }
    }

    /// Wraps a host's device and queue, with its adapter when it has one
    /// (format features, the adapter's name in errors and logs).
    pub fn from_host(device: &wgpu::Device, queue: &wgpu::Queue, adapter: Option<&wgpu::Adapter>) -> Self {
        let adapter_info = match adapter {
            Some(a) => a.get_info(),
            None => wgpu::AdapterInfo {
                name: "host device".into(),
                vendor: 0,
                device: 0,
                device_type: wgpu::DeviceType::Other,
                device_pci_bus_id: String::new(),
                driver: String::new(),
                driver_info: String::new(),
                backend: wgpu::Backend::Noop,
                subgroup_min_size: 0,
                subgroup_max_size: 0,
                transient_saves_memory: None,
                limit_bucket: None,
            },
        };
        Self {
            device: device.clone(),
            queue: queue.clone(),
            adapter_info,
            adapter: adapter.cloned(),
        }
    }

    /// One line naming the adapter, for logs and the CLI.
    pub fn describe(&self) -> String {
        let i = &self.adapter_info;
        format!(
            "{} ({:?}, {:?}, {} {})",
            i.name, i.backend, i.device_type, i.driver, i.driver_info
        )
    }

    /// Whether per-pass GPU timing is available.
    pub fn has_timestamps(&self) -> bool {
        self.device.features().contains(wgpu::Features::TIMESTAMP_QUERY)
    }

    /// Runs `f` inside a validation + out-of-memory error scope and turns a
    /// captured error into [`Error::Gpu`] (or [`Error::OutOfMemory`]) naming `during`.
    pub fn checked<T>(&self, during: &str, f: impl FnOnce() -> T) -> Result<T> {
        self.scoped(f).map_err(|(oom, message)| match oom {
            true => Error::OutOfMemory {
                what: during.to_string(),
                requested: message,
            },
            false => Error::Gpu {
                during: during.to_string(),
                message,
            },
        })
    }

    /// `f` inside out-of-memory, validation and internal-error scopes (a
    /// shader the backend cannot translate is an internal error): the error
    /// as (out of memory?, message).
    fn scoped<T>(&self, f: impl FnOnce() -> T) -> std::result::Result<T, (bool, String)> {
        let oom = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let internal = self.device.push_error_scope(wgpu::ErrorFilter::Internal);
        let validation = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let value = f();
        let v = pollster::block_on(validation.pop());
        let i = pollster::block_on(internal.pop());
        let o = pollster::block_on(oom.pop());
        match (o, v.or(i)) {
            (Some(e), _) => Err((true, error_chain(&e))),
            (None, Some(e)) => Err((false, error_chain(&e))),
            (None, None) => Ok(value),
        }
    }

    /// Runs `f`, which creates GPU resources for `what` of `bytes` bytes in
    /// all, inside error scopes: out of memory comes back as
    /// [`Error::OutOfMemory`] with the size asked for, a validation error
    /// (a size over a limit) as [`Error::Gpu`]. Never a panic.
    pub fn allocate<T>(&self, what: &str, bytes: u64, f: impl FnOnce() -> T) -> Result<T> {
        self.scoped(f).map_err(|(oom, message)| match oom {
            true => Error::OutOfMemory {
                what: what.to_string(),
                requested: format!("{bytes} bytes"),
            },
            false => Error::Gpu {
                during: format!("allocating {what} ({bytes} bytes)"),
                message,
            },
        })
    }

    /// Checks that a storage buffer of `bytes` fits the device's limits.
    pub fn check_buffer_size(&self, what: &str, bytes: u64) -> Result<()> {
        let limits = self.device.limits();
        let limit = limits.max_storage_buffer_binding_size.min(limits.max_buffer_size);
        if bytes > limit {
            return Err(Error::TooLarge {
                what: what.to_string(),
                requested: format!("{bytes} bytes"),
                limit: format!("{limit} bytes"),
            });
        }
        Ok(())
    }

    /// Blocks until the queue is idle.
    pub fn wait_idle(&self) -> Result<()> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map(|_| ())
            .map_err(|e| Error::Gpu {
                during: "waiting for the GPU".into(),
                message: e.to_string(),
            })
    }
}

/// An error and its sources on one line ("a: b: c").
fn error_chain(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut cur = e.source();
    while let Some(c) = cur {
        let t = c.to_string();
        if !t.is_empty() && !s.contains(&t) {
            s.push_str(": ");
            s.push_str(&t);
        }
        cur = c.source();
    }
    s
}

#[cfg(test)]
mod tests {
    #[test]
    fn missing_named_adapter_is_a_clear_error() {
        // Env vars are process-wide; this test only reads the error text path.
        let e = crate::Error::AdapterNotFound {
            name: "nope".into(),
            available: vec!["llvmpipe".into()],
        };
        let s = e.to_string();
        assert!(s.contains("nope") && s.contains("llvmpipe"), "{s}");
    }
}
