//! Long work's progress and its cancel switch (docs/reliability.md): whoever starts a bake, a
//! painting or a preview may hold its `Job` on another thread, read how far it has come and
//! ask it to stop. The work checks the switch a band of rows (the painter: a shape) at a
//! time, so it stops within one band's time and returns `Error::Cancelled`.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering::Relaxed};

use crate::error::{Error, Result};

#[derive(Debug, Default)]
pub struct Job {
    cancelled: AtomicBool,
    /// Units of work known so far (rows, bands) and those done.
    total: AtomicU64,
    done: AtomicU64,
}

impl Job {
    /// Ask the work to stop at its next check.
    pub fn cancel(&self) {
        self.cancelled.store(true, Relaxed);
    }

    pub fn is_cancelled(&self) -> bool {
        self.cancelled.load(Relaxed)
    }

    /// The fraction of the known work done, in [0, 1]: 0 until the work has said how much
    /// there is. A stage that starts later (the bake after its texture's painting) adds its
    /// units when it starts.
    pub fn progress(&self) -> f64 {
        let (done, total) = (self.done.load(Relaxed), self.total.load(Relaxed));
        if total == 0 {
            0.0
        } else {
            (done as f64 / total as f64).min(1.0)
        }
    }

    /// `units` more of work to come.
    pub(crate) fn expect(&self, units: u64) {
        self.total.fetch_add(units, Relaxed);
    }

    pub(crate) fn advance(&self, units: u64) {
        self.done.fetch_add(units, Relaxed);
    }

    /// `Err(Error::Cancelled)` once cancelled.
    pub(crate) fn check(&self) -> Result<()> {
        if self.is_cancelled() {
            Err(Error::Cancelled)
        } else {
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn progress_is_the_fraction_of_known_work_done() {
        let job = Job::default();
        assert_eq!(job.progress(), 0.0);
        job.expect(4);
        job.advance(1);
        assert_eq!(job.progress(), 0.25);
        job.expect(4);
        assert_eq!(job.progress(), 0.125);
        job.advance(20);
        assert_eq!(job.progress(), 1.0);
    }

    #[test]
    fn a_cancelled_job_fails_its_next_check() {
        let job = Job::default();
        assert!(job.check().is_ok());
        job.cancel();
        assert!(job.is_cancelled());
        assert!(matches!(job.check(), Err(Error::Cancelled)));
    }
}
