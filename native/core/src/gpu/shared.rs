//! The GPU of each choice of adapters (hardware only, or any adapter): a device with every
//! kernel's pipeline, created once, at the first call or ahead of it by `warm_up`, and shared
//! by every call and thread. A lost device is replaced at the next call.

use std::ops::Deref;
use std::sync::{Arc, Mutex, PoisonError};

use super::bake::BakePipeline;
use super::device::{self, Device};
use super::preview::PreviewPipeline;
use crate::adapter::AdapterChoice;

/// An open device with everything the kernels need. (It derefs to the device it opened: a
/// kernel takes the device and its own pipeline.)
pub(crate) struct Gpu {
    pub opened: Device,
    pub bake: BakePipeline,
    pub preview: PreviewPipeline,
}

impl Deref for Gpu {
    type Target = Device;

    fn deref(&self) -> &Device {
        &self.opened
    }
}

/// What opening a device for a choice gave: a device, none (hardware only, and no hardware
/// GPU), or why not.
type Opened = Result<Option<Arc<Gpu>>, String>;

/// The device of each choice, hardware only then any adapter, once opened (failures are kept
/// too, so that a machine without a GPU does not search for one at every call).
static DEVICES: [Mutex<Option<Opened>>; 2] = [Mutex::new(None), Mutex::new(None)];

/// The device of `choice`, opened at the first call.
pub(crate) fn device(choice: AdapterChoice) -> Opened {
    device_in(&DEVICES[usize::from(choice == AdapterChoice::Any)], choice)
}

/// The device `slot` holds for `choice`: opened where it holds none, and again where the one
/// it held was lost.
pub(super) fn device_in(slot: &Mutex<Option<Opened>>, choice: AdapterChoice) -> Opened {
    let mut held = slot.lock().unwrap_or_else(PoisonError::into_inner);
    if let Some(Ok(Some(gpu))) = &*held {
        if gpu.is_lost() {
            *held = None;
        }
    }
    held.get_or_insert_with(|| open_within(choice, |limits| limits)).clone()
}

/// The best adapter `choice` allows opened (`device::open`, its limits as `narrowed` leaves
/// them), with every kernel's pipeline built on it.
pub(super) fn open_within(choice: AdapterChoice, narrowed: impl FnOnce(wgpu::Limits) -> wgpu::Limits) -> Opened {
    let Some(device) = device::open(choice, narrowed)? else { return Ok(None) };
    let built = |e: String| format!("{}: {e}", device.adapter.name);
    let bake = BakePipeline::new(&device.device).map_err(built)?;
    let preview = PreviewPipeline::new(&device.device).map_err(built)?;
    Ok(Some(Arc::new(Gpu { opened: device, bake, preview })))
}

/// Open the device of `choice` on a thread of its own; returns at once.
pub(crate) fn warm_up(choice: AdapterChoice) {
    std::thread::spawn(move || {
        let _ = std::panic::catch_unwind(|| device(choice));
    });
}
