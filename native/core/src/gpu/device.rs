//! The GPU device: one per kind of choice (`Auto`: hardware only; `Gpu`: any adapter), created
//! once, at the first call or ahead of it by `warm_up`, and shared by every call and thread.
//! A lost device is replaced at the next call. Nothing here panics or blocks without bound:
//! failures are messages, which `Backend::Auto` answers by baking on the CPU.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, OnceLock, PoisonError};

use super::bake::BakePipeline;
use super::preview::PreviewPipeline;
use crate::backend::{Adapter, Backend};

/// An open device with everything the kernels need.
pub(crate) struct Gpu {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub adapter: Adapter,
    pub limits: wgpu::Limits,
    pub bake: BakePipeline,
    pub preview: PreviewPipeline,
    lost: Arc<AtomicBool>,
}

/// What opening a device for a choice gave: a device, none (`Auto` without a hardware GPU),
/// or why not.
type Opened = Result<Option<Arc<Gpu>>, String>;

/// The device of each choice, `Auto`'s then `Gpu`'s, once opened (failures are kept too, so
/// that a machine without a GPU does not search for one at every call).
static DEVICES: [Mutex<Option<Opened>>; 2] = [Mutex::new(None), Mutex::new(None)];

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

/// The device for `backend` (`Auto` or `Gpu`), opened at the first call.
pub(crate) fn device(backend: Backend) -> Opened {
    device_in(&DEVICES[usize::from(backend == Backend::Gpu)], backend)
}

/// The device `slot` holds for `backend`: opened where it holds none, and again where the one
/// it held was lost.
pub(super) fn device_in(slot: &Mutex<Option<Opened>>, backend: Backend) -> Opened {
    let mut held = slot.lock().unwrap_or_else(PoisonError::into_inner);
    if let Some(Ok(Some(gpu))) = &*held {
        if gpu.lost.load(Ordering::Acquire) {
            *held = None;
        }
    }
    held.get_or_insert_with(|| open(backend)).clone()
}

/// Open the best adapter `backend` allows: discrete, then integrated, then virtual GPUs, and
/// for `Gpu` then any other (a software rasteriser such as lavapipe).
fn open(backend: Backend) -> Opened {
    open_within(backend, |limits| limits)
}

/// `open`, with the adapter's limits as `narrowed` leaves them (tests open devices smaller
/// than any adapter is).
pub(super) fn open_within(backend: Backend, narrowed: impl FnOnce(wgpu::Limits) -> wgpu::Limits) -> Opened {
    let rank = |a: &wgpu::Adapter| match a.get_info().device_type {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Other => 3,
        wgpu::DeviceType::Cpu => 4,
    };
    let allowed = |a: &wgpu::Adapter| backend == Backend::Gpu || adapter_of(&a.get_info()).is_hardware();
    let Some(chosen) = found().into_iter().filter(allowed).min_by_key(rank) else {
        return match backend {
            Backend::Gpu => Err("no GPU adapter was found (on Linux a software one, lavapipe, comes with \
                                 Mesa's Vulkan drivers: Debian's mesa-vulkan-drivers)"
                .to_owned()),
            _ => Ok(None),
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
    let bake = BakePipeline::new(&device).map_err(|e| format!("{}: {e}", adapter.name))?;
    let preview = PreviewPipeline::new(&device).map_err(|e| format!("{}: {e}", adapter.name))?;
    Ok(Some(Arc::new(Gpu { device, queue, adapter, limits, bake, preview, lost })))
}

/// Open `backend`'s device on a thread of its own; returns at once.
pub(crate) fn warm_up(backend: Backend) {
    if backend != Backend::Cpu {
        std::thread::spawn(move || {
            let _ = std::panic::catch_unwind(|| device(backend));
        });
    }
}
