//! Long work from Python: the core's `Job` as `matcap_native.Job`, and the one way every
//! long call runs, so that Ctrl+C, a `progress` callback and `Job.cancel()` from another
//! thread all stop it within a band of rows.

use std::sync::mpsc::{channel, RecvTimeoutError};
use std::sync::Arc;
use std::time::Duration;

use matcap_core::Job;
use pyo3::prelude::*;

use crate::errors::{detached, internal_error, to_py, InternalError};

/// How often the calling thread looks for Ctrl+C and reports progress while work runs.
const POLL: Duration = Duration::from_millis(50);

/// A handle on long work (`bake`, `bake_to_file`, `paint`, `render_preview`,
/// `contact_sheet`): pass it as
/// `job=`, then from any thread read `progress` (0 to 1) or `cancel()` it; the work stops
/// within a band of rows and raises `Cancelled`. A Job is for one call.
#[pyclass(name = "Job", module = "matcap_native", frozen)]
#[derive(Default)]
pub struct PyJob {
    job: Arc<Job>,
}

#[pymethods]
impl PyJob {
    #[new]
    fn new() -> Self {
        PyJob::default()
    }

    /// Ask the work to stop at its next band of rows.
    fn cancel(&self) {
        self.job.cancel();
    }

    #[getter]
    fn cancelled(&self) -> bool {
        self.job.is_cancelled()
    }

    /// The fraction of the work done so far, 0 to 1.
    #[getter]
    fn progress(&self) -> f64 {
        self.job.progress()
    }

    fn __repr__(&self) -> String {
        let cancelled = if self.job.is_cancelled() { "True" } else { "False" };
        format!("Job(progress={:.3}, cancelled={cancelled})", self.job.progress())
    }
}

/// Run `work` as `job`'s (a fresh one when None) with the GIL released, on a thread (and
/// rayon workers, `on_own_workers`) of its own while the calling thread waits: every `POLL` it takes the GIL to look for a signal
/// (Ctrl+C: Python only sees those on the main thread) and to call `progress(fraction)`. A
/// signal's exception, or one `progress` raised, cancels the work, waits for it to stop and is
/// raised in place of its outcome.
pub fn run<T: Send>(
    py: Python<'_>,
    job: Option<&Bound<'_, PyJob>>,
    progress: Option<&Bound<'_, PyAny>>,
    work: impl FnOnce(&Job) -> matcap_core::Result<T> + Send,
) -> PyResult<T> {
    let job = job.map_or_else(Arc::default, |j| j.get().job.clone());
    let progress = progress.map(|p| p.clone().unbind());
    let mut raised = None;
    let outcome = py.detach(|| {
        std::thread::scope(|scope| {
            let (done, finished) = channel();
            let on_worker = &*job;
            // A panic in the work comes back as its outcome (`internal_error`), never through
            // the scope, which would raise it as a BaseException. Its rows run on workers of
            // their own, so that other threads' work neither delays them nor a cancel.
            scope.spawn(move || {
                let work = std::panic::AssertUnwindSafe(|| matcap_core::job::on_own_workers(|| work(on_worker)));
                done.send(std::panic::catch_unwind(work))
            });
            loop {
                match finished.recv_timeout(POLL) {
                    Ok(outcome) => return Some(outcome),
                    // (The sender is dropped only after it has sent.)
                    Err(RecvTimeoutError::Disconnected) => return None,
                    Err(RecvTimeoutError::Timeout) if raised.is_some() => {}
                    Err(RecvTimeoutError::Timeout) => {
                        let looked = Python::attach(|py| -> PyResult<()> {
                            py.check_signals()?;
                            if let Some(progress) = &progress {
                                progress.call1(py, (job.progress(),))?;
                            }
                            Ok(())
                        });
                        if let Err(e) = looked {
                            raised = Some(e);
                            job.cancel();
                        }
                    }
                }
            }
        })
    });
    if let Some(e) = raised {
        return Err(e);
    }
    match outcome {
        Some(Ok(outcome)) => outcome.map_err(to_py),
        Some(Err(panic)) => Err(internal_error(panic)),
        None => Err(InternalError::new_err("internal error: the work's thread ended without an outcome")),
    }
}

/// Panics inside the module, with the GIL released (`in_job`: on a long call's worker thread),
/// so that the tests can hold the boundary to turning every panic into an `InternalError`.
#[pyfunction]
#[pyo3(name = "_panic_for_tests")]
pub fn panic_for_tests(py: Python<'_>, in_job: bool) -> PyResult<()> {
    let fault = || -> matcap_core::Result<()> { panic!("a fault the tests asked for") };
    if in_job {
        run(py, None, None, |_| fault())
    } else {
        detached(py, fault)
    }
}
