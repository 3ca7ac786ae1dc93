//! Finding a device: a hardware GPU first, then a CPU Vulkan device such as
//! Mesa's lavapipe, always saying which was picked.

use wgpu::{Adapter, Device, DeviceType, Queue};

/// An open device and what it is.
pub struct GpuContext {
    pub adapter: Adapter,
    pub device: Device,
    pub queue: Queue,
    pub info: wgpu::AdapterInfo,
    pub limits: wgpu::Limits,
}

impl GpuContext {
    /// "gpu" for hardware, "lavapipe" (or another CPU Vulkan driver) otherwise.
    pub fn backend_label(&self) -> String {
        if self.info.device_type == DeviceType::Cpu {
            "lavapipe".into()
        } else {
            "gpu".into()
        }
    }

    pub fn describe(&self) -> String {
        format!("{} ({:?}, {:?}, driver {})", self.info.name, self.info.device_type, self.info.backend, self.info.driver_info)
    }

    pub fn is_cpu(&self) -> bool {
        self.info.device_type == DeviceType::Cpu
    }
}

fn rank(t: DeviceType) -> u8 {
    match t {
        DeviceType::DiscreteGpu => 0,
        DeviceType::IntegratedGpu => 1,
        DeviceType::VirtualGpu => 2,
        DeviceType::Other => 3,
        DeviceType::Cpu => 4,
    }
}

/// Opens the best adapter: `BALLPASS_ADAPTER` (a substring of its name)
/// picks one by name; `allow_cpu` admits CPU Vulkan devices. None when no
/// adapter qualifies.
/// The name of a CPU Vulkan device (lavapipe) if one is there.
pub fn cpu_adapter_name() -> Option<String> {
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapters = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()));
    adapters.iter().map(|a| a.get_info()).find(|i| i.device_type == DeviceType::Cpu).map(|i| i.name)
}

pub fn open(allow_cpu: bool) -> Result<Option<GpuContext>, super::GpuError> {
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let mut adapters = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()));
    let want = std::env::var("BALLPASS_ADAPTER").ok().map(|s| s.to_lowercase());
    adapters.retain(|a| {
        let info = a.get_info();
        let by_name = want.as_ref().is_none_or(|w| info.name.to_lowercase().contains(w.as_str()));
        by_name && (allow_cpu || info.device_type != DeviceType::Cpu) && a.get_downlevel_capabilities().flags.contains(wgpu::DownlevelFlags::COMPUTE_SHADERS)
    });
    adapters.sort_by_key(|a| rank(a.get_info().device_type));
    let Some(adapter) = adapters.into_iter().next() else { return Ok(None) };
    let info = adapter.get_info();
    // The adapter's real limits, so that chunks can be as large as it allows.
    let limits = adapter.limits();
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("ballpass"),
        required_features: wgpu::Features::empty(),
        required_limits: limits.clone(),
        ..Default::default()
    }))
    .map_err(|e| super::GpuError::Open { adapter: info.name.clone(), message: e.to_string() })?;
    Ok(Some(GpuContext { adapter, device, queue, info, limits }))
}
