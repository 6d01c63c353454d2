//! GPU adapters in the words the dispatcher (`backend`) and the GPU path (`gpu`) share: what
//! an adapter is to the user, and which adapters may take a job.

/// A GPU adapter as the user sees it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Adapter {
    pub name: String,
    /// "discrete", "integrated", "virtual", "cpu" (a software rasteriser) or "other".
    pub kind: &'static str,
    pub driver: String,
    /// The graphics API: "vulkan", "dx12", "metal".
    pub api: String,
}

impl Adapter {
    /// A real GPU, not a software one: what `Backend::Auto` may pick.
    pub fn is_hardware(&self) -> bool {
        matches!(self.kind, "discrete" | "integrated" | "virtual")
    }
}

/// Which adapters may take a GPU job: `Backend::Auto` leaves the job to the CPU rather than
/// to a software rasteriser, `Backend::Gpu` takes any.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum AdapterChoice {
    /// Hardware GPUs only (`Adapter::is_hardware`); none found is no failure.
    Hardware,
    /// Any adapter, software ones (lavapipe) included; none found is a failure.
    Any,
}
