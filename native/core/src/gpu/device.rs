//! The GPU device: the adapters found, and the best one a choice allows opened, its loss
//! watched. Nothing here panics or blocks without bound: failures are messages, which the
//! dispatcher (`backend`) may answer by baking on the CPU.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};

use crate::adapter::{Adapter, AdapterChoice};

/// An open device, what a kernel runs on beside its own pipeline.
pub(crate) struct Device {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub adapter: Adapter,
    pub limits: wgpu::Limits,
    lost: Arc<AtomicBool>,
}

impl Device {
    /// Whether the device was lost (a driver reset, a removed GPU): it takes no more work.
    pub fn is_lost(&self) -> bool {
        self.lost.load(Ordering::Acquire)
    }
}

fn instance() -> &'static wgpu::Instance {
    static INSTANCE: OnceLock<wgpu::Instance> = OnceLock::new();
    // (WGPU_BACKEND in the environment narrows the APIs tried.)
    INSTANCE.get_or_init(|| wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env()))
}

fn adapter_of(info: &wgpu::AdapterInfo) -> Adapter {
    let kind = match info.device_type {
        wgpu::DeviceType::DiscreteGpu => "discrete",
        wgpu::DeviceType::IntegratedGpu => "integrated",
        wgpu::DeviceType::VirtualGpu => "virtual",
        wgpu::DeviceType::Cpu => "cpu",
        wgpu::DeviceType::Other => "other",
    };
    let driver: Vec<&str> =
        [info.driver.as_str(), info.driver_info.as_str()].into_iter().filter(|s| !s.is_empty()).collect();
    Adapter { name: info.name.clone(), kind, driver: driver.join(" "), api: info.backend.to_str().to_owned() }
}

fn found() -> Vec<wgpu::Adapter> {
    pollster::block_on(instance().enumerate_adapters(wgpu::Backends::PRIMARY))
}

/// Every GPU adapter found.
pub(crate) fn adapters() -> Vec<Adapter> {
    found().iter().map(|a| adapter_of(&a.get_info())).collect()
}

/// Open the best adapter `choice` allows: discrete, then integrated, then virtual GPUs, and
/// for any adapter then any other (a software rasteriser such as lavapipe); with the
/// adapter's limits as `narrowed` leaves them (tests open devices smaller than any adapter
/// is). None: hardware only, and no hardware GPU.
pub(super) fn open(
    choice: AdapterChoice,
    narrowed: impl FnOnce(wgpu::Limits) -> wgpu::Limits,
) -> Result<Option<Device>, String> {
    let rank = |a: &wgpu::Adapter| match a.get_info().device_type {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Other => 3,
        wgpu::DeviceType::Cpu => 4,
    };
    let allowed = |a: &wgpu::Adapter| choice == AdapterChoice::Any || adapter_of(&a.get_info()).is_hardware();
    let Some(chosen) = found().into_iter().filter(allowed).min_by_key(rank) else {
        return match choice {
            AdapterChoice::Any => Err("no GPU adapter was found (on Linux a software one, lavapipe, comes with \
                                 Mesa's Vulkan drivers: Debian's mesa-vulkan-drivers)"
                .to_owned()),
            AdapterChoice::Hardware => Ok(None),
        };
    };
    let adapter = adapter_of(&chosen.get_info());
    let limits = narrowed(chosen.limits());
    let descriptor =
        wgpu::DeviceDescriptor { label: Some("matcap"), required_limits: limits.clone(), ..Default::default() };
    let (device, queue) = pollster::block_on(chosen.request_device(&descriptor))
        .map_err(|e| format!("{}: the device could not be opened: {e}", adapter.name))?;
    // Errors are caught by scopes around each job; anything else is reported, never a panic
    // (wgpu's default handler panics).
    device.on_uncaptured_error(Arc::new(|e| eprintln!("matcap_native: GPU error: {e}")));
    let lost = Arc::new(AtomicBool::new(false));
    let flag = lost.clone();
    device.set_device_lost_callback(move |_, _| flag.store(true, Ordering::Release));
    Ok(Some(Device { device, queue, adapter, limits, lost }))
}
