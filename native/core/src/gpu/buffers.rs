//! What the kernels' host sides share: buffers uploaded as little-endian bytes, the adapter's
//! buffer limit, wgpu's errors caught in scopes, and results read back with a timeout.

use std::time::Duration;

/// How long one submission (a band of the bake, a part of a preview) may take before the job
/// gives up (a software adapter's largest takes seconds).
pub(crate) const TIMEOUT: Duration = Duration::from_secs(120);

/// Little-endian bytes of 32-bit words.
pub(crate) fn words(values: impl IntoIterator<Item = u32>) -> Vec<u8> {
    values.into_iter().flat_map(u32::to_le_bytes).collect()
}

/// Little-endian bytes of floats.
pub(crate) fn floats(values: impl IntoIterator<Item = f32>) -> Vec<u8> {
    values.into_iter().flat_map(f32::to_le_bytes).collect()
}

/// Little-endian bytes of RGB texels (or positions, or normals).
pub(crate) fn texels(texels: &[[f32; 3]]) -> Vec<u8> {
    floats(texels.iter().flatten().copied())
}

/// The floats of little-endian bytes read back.
pub(crate) fn floats_of(bytes: &[u8]) -> impl Iterator<Item = f32> + '_ {
    bytes.chunks_exact(4).map(|b| f32::from_le_bytes(b.try_into().expect("4 bytes")))
}

/// A buffer for `usage` holding `contents` (at least 16 bytes: a buffer may not be empty).
pub(crate) fn upload(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    label: &str,
    contents: &[u8],
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: contents.len().max(16) as u64,
        usage: usage | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    queue.write_buffer(&buffer, 0, contents);
    buffer
}

/// The largest storage buffer the adapter can bind.
pub(crate) fn buffer_limit(limits: &wgpu::Limits) -> u64 {
    limits.max_storage_buffer_binding_size.min(limits.max_buffer_size)
}

/// `job` on `device` with the validation and out-of-memory errors wgpu reports to scopes (not
/// as results) caught: the scopes' first, naming `what`, else the job's own. (A refused
/// buffer or command fails its submission, and so the job's wait: the scope says why.)
pub(crate) fn scoped<T>(
    device: &wgpu::Device,
    what: &str,
    job: impl FnOnce() -> Result<T, String>,
) -> Result<T, String> {
    let validation = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let memory = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
    let done = job();
    let (memory, validation) = (pollster::block_on(memory.pop()), pollster::block_on(validation.pop()));
    if let Some(e) = memory {
        return Err(format!("the GPU ran out of memory: {e}"));
    }
    if let Some(e) = validation {
        return Err(format!("the GPU refused {what}: {e}"));
    }
    done
}

/// What a job on the GPU returns once its `Job` is cancelled between two submissions: no
/// failure (`on_backend` reports the cancel).
pub(crate) const CANCELLED: &str = "cancelled";

/// How much of a job each submission takes on: as much as makes it last about
/// `SUBMISSION_TIME` on this device (learnt from the submissions before it), so that a cancel
/// is seen and progress is reported that often on a software adapter as on a fast GPU,
/// within `most` (the adapter's limits, a driver's watchdog) and at least 1.
pub(crate) struct Pacer {
    most: u64,
    next: u64,
}

/// About how long each submission lasts.
const SUBMISSION_TIME: Duration = Duration::from_millis(50);

impl Pacer {
    /// Submissions of `first` units to begin with (something quick anywhere), at most `most`.
    pub(crate) fn new(first: u64, most: u64) -> Pacer {
        let most = most.max(1);
        Pacer { most, next: first.clamp(1, most) }
    }

    /// The units the next submission takes on.
    pub(crate) fn next(&self) -> u64 {
        self.next
    }

    /// The last submission, of `units`, took `elapsed`: the next is scaled towards
    /// `SUBMISSION_TIME`, growing at most fourfold (one quick submission says little), and
    /// only shrinking after one smaller than asked for (the rest of a band, say).
    pub(crate) fn took(&mut self, units: u64, elapsed: Duration) {
        let scale = SUBMISSION_TIME.as_secs_f64() / elapsed.as_secs_f64().max(1e-6);
        let scaled = (units as f64 * scale.min(4.0)) as u64;
        let scaled = if units < self.next { scaled.min(self.next) } else { scaled };
        self.next = scaled.clamp(1, self.most);
    }
}

/// Wait (at most `timeout`) for `submission` to finish.
pub(crate) fn wait(device: &wgpu::Device, submission: wgpu::SubmissionIndex, timeout: Duration) -> Result<(), String> {
    device
        .poll(wgpu::PollType::Wait { submission_index: Some(submission), timeout: Some(timeout) })
        .map(|_| ())
        .map_err(|e| format!("the GPU did not finish: {e}"))
}

/// Wait (at most `timeout`) for `submission`, which copies into `buffer`, then hand its first
/// `bytes` to `read` and unmap it.
pub(crate) fn read_back(
    device: &wgpu::Device,
    buffer: &wgpu::Buffer,
    bytes: u64,
    submission: wgpu::SubmissionIndex,
    timeout: Duration,
    read: impl FnOnce(&[u8]),
) -> Result<(), String> {
    let slice = buffer.slice(..bytes);
    let (sender, receiver) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |result| {
        let _ = sender.send(result);
    });
    let started = std::time::Instant::now();
    wait(device, submission, timeout)?;
    // The device is shared: another thread's poll may have taken this mapping's callback and
    // not yet run it when our wait returns, so the callback is waited for, not just looked for.
    let left = timeout.saturating_sub(started.elapsed()).max(Duration::from_millis(100));
    match receiver.recv_timeout(left) {
        Ok(Ok(())) => {}
        Ok(Err(e)) => return Err(format!("the result could not be read back: {e}")),
        Err(_) => return Err("the result was not ready after the GPU finished".to_owned()),
    }
    read(&slice.get_mapped_range().map_err(|e| format!("the result could not be read: {e}"))?);
    buffer.unmap();
    Ok(())
}
