//! Getting a device: the one place that picks a graphics adapter.
//!
//! Rendering itself only ever takes a `&wgpu::Device` and a `&wgpu::Queue`
//! ([`Renderer::new`](super::Renderer::new)), so that tests, benchmarks and users can choose
//! the adapter. [`request_device`] honours wgpu's environment variables:
//!
//! - `WGPU_BACKEND` — a comma list of backends (`vulkan`, `gl`, `metal`, `dx12`); default: the
//!   primary backends (Vulkan, Metal, DX12). On a machine without a GPU, Mesa's lavapipe is a
//!   Vulkan adapter of type CPU.
//! - `WGPU_ADAPTER_NAME` — a case-insensitive substring of the adapter's name (e.g. `llvmpipe`);
//!   if it matches nothing the error lists the adapters that exist. (wgpu's own
//!   `util::initialize_adapter_from_env` panics in that case, hence the few lines here.)
//! - `WGPU_POWER_PREF` is not needed: without a name, the adapter is chosen by type, discrete GPU
//!   first, then integrated, virtual, CPU; ties keep wgpu's enumeration order.

use super::error::RenderError;

/// A device and its queue, with what the adapter says about itself.
#[derive(Debug, Clone)]
pub struct Gpu {
    /// The logical device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// The adapter the device came from (name, backend, driver).
    pub info: wgpu::AdapterInfo,
}

/// Picks an adapter (see the module docs) and opens a device on it.
///
/// Fails with [`RenderError::NoAdapter`] ("no graphics adapter found; on Debian/Ubuntu install
/// mesa-vulkan-drivers") when none exists.
pub fn request_device() -> Result<Gpu, RenderError> {
    let backends = wgpu::Backends::from_env().unwrap_or(wgpu::Backends::PRIMARY);
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
    desc.backends = backends;
    let instance = wgpu::Instance::new(desc);
    let adapters = pollster::block_on(instance.enumerate_adapters(backends));
    let wanted = std::env::var("WGPU_ADAPTER_NAME").ok();
    let adapter = choose_adapter(adapters, wanted.as_deref(), backends)?;
    let info = adapter.get_info();
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("aibo-nav render"),
        required_features: wgpu::Features::empty(),
        required_limits: wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits()),
        ..Default::default()
    }))
    .map_err(|e| RenderError::Device {
        adapter: info.name.clone(),
        message: e.to_string(),
    })?;
    Ok(Gpu {
        device,
        queue,
        info,
    })
}

/// The backends of a set, by name ("vulkan, gl"), or "none".
fn backend_names(backends: wgpu::Backends) -> String {
    let names: Vec<String> = backends
        .iter_names()
        .map(|(name, _)| name.to_lowercase())
        .collect();
    if names.is_empty() {
        "none".to_string()
    } else {
        names.join(", ")
    }
}

fn choose_adapter(
    adapters: Vec<wgpu::Adapter>,
    wanted: Option<&str>,
    backends: wgpu::Backends,
) -> Result<wgpu::Adapter, RenderError> {
    if adapters.is_empty() {
        return Err(RenderError::NoAdapter {
            backends: backend_names(backends),
        });
    }
    if let Some(wanted) = wanted.filter(|w| !w.is_empty()) {
        let needle = wanted.to_lowercase();
        let names: Vec<String> = adapters
            .iter()
            .map(|a| {
                let i = a.get_info();
                format!("{} ({:?})", i.name, i.backend)
            })
            .collect();
        return adapters
            .into_iter()
            .find(|a| a.get_info().name.to_lowercase().contains(&needle))
            .ok_or(RenderError::NoMatchingAdapter {
                wanted: wanted.to_string(),
                available: names,
            });
    }
    let rank = |t: wgpu::DeviceType| match t {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Cpu => 3,
        wgpu::DeviceType::Other => 4,
    };
    // `min_by_key` keeps the first of equal keys: ties follow wgpu's order.
    adapters
        .into_iter()
        .min_by_key(|a| rank(a.get_info().device_type))
        .ok_or(RenderError::NoAdapter {
            backends: backend_names(backends),
        })
}
