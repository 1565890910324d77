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
//!
//! Headless, Mesa's implicit Vulkan layer `VK_LAYER_MESA_device_select` asks the windowing
//! systems (Wayland, then X) for their default GPU whenever the instance enables their surface
//! extensions, which wgpu always does where they exist; without a session libwayland prints
//! `error: XDG_RUNTIME_DIR is invalid or not set in the environment.` at every instance. The
//! adapter is chosen here, not by that layer, so [`quiet_device_selection_layer`] (called at the
//! top of `main`) turns it off through its own switch, `NODEVICE_SELECT=1`, unless the user set
//! that switch or the layer's own selection (`MESA_VK_DEVICE_SELECT`).

use super::error::RenderError;

/// Turns Mesa's device-selection layer off for this process (`NODEVICE_SELECT=1`; see the
/// module docs), unless `NODEVICE_SELECT` or `MESA_VK_DEVICE_SELECT` is already set. Harmless
/// where the layer is not installed or another driver is used.
///
/// # Safety
///
/// It sets an environment variable: call it before any other thread has started (at the top of
/// `main`), as [`std::env::set_var`] requires.
pub unsafe fn quiet_device_selection_layer() {
    if std::env::var_os("NODEVICE_SELECT").is_none()
        && std::env::var_os("MESA_VK_DEVICE_SELECT").is_none()
    {
        // SAFETY: the caller guarantees that no other thread runs yet.
        unsafe { std::env::set_var("NODEVICE_SELECT", "1") };
    }
}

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
