//! Long work's progress and its cancel switch (docs/reliability.md): whoever starts a bake, a
//! painting or a preview may hold its `Job` on another thread, read how far it has come and
//! ask it to stop. The work checks the switch a band of rows (the painter: a shape) at a
//! time, so it stops within one band's time and returns `Error::Cancelled`. Work that others
//! may wait on runs on workers of its own (`on_own_workers`), so that it neither waits for nor
//! is held up by other threads' work.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering::Relaxed};
use std::sync::{Mutex, PoisonError};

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

/// Pools that `on_own_workers` has lent and been given back, idle until the next work.
static IDLE_POOLS: Mutex<Vec<rayon::ThreadPool>> = Mutex::new(Vec::new());
/// How many idle pools are kept: as many as the add-on's long work runs at once (a bake, the
/// preview, the background baker) and one more; a pool past these ends its threads.
const MAX_IDLE_POOLS: usize = 4;

/// Run `work`, with rayon's parallel loops in it on a pool of workers that runs nothing else
/// meanwhile. On the process's one shared pool, a job started while other threads' work
/// fills it runs its rows only as theirs finish, and once cancelled it waits for those rows
/// to end its own (half a second a thread that bakes beside it); on a pool of its own it runs
/// beside them (the system shares the cores) and stops within a row. A pool has the shared
/// pool's thread count and is kept for the next work, so this costs no thread start in the
/// steady state; when no pool can be started (threads exhausted) the shared pool runs `work`.
/// A panic in `work` comes back through this call, as from `work` itself.
pub fn on_own_workers<R: Send>(work: impl FnOnce() -> R + Send) -> R {
    let idle = IDLE_POOLS.lock().unwrap_or_else(PoisonError::into_inner).pop();
    let pool = idle.or_else(|| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(rayon::current_num_threads())
            .thread_name(|i| format!("matcap-worker-{i}"))
            .build()
            .ok()
    });
    let Some(pool) = pool else { return work() };
    let outcome = pool.install(work);
    let mut idle = IDLE_POOLS.lock().unwrap_or_else(PoisonError::into_inner);
    if idle.len() < MAX_IDLE_POOLS {
        idle.push(pool);
    }
    outcome
}

#[cfg(test)]
mod tests {
    use super::*;
    use rayon::prelude::*;
    use std::sync::atomic::AtomicUsize;
    use std::sync::{Arc, Condvar};
    use std::time::Duration;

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

    #[test]
    fn work_on_its_own_workers_runs_while_the_shared_pool_is_full() {
        // Every worker of the shared pool is held until this work is done: on that pool it
        // could not start (it would finish only when the holders gave up, after a minute).
        let held = Arc::new((Mutex::new(false), Condvar::new()));
        let started = Arc::new(AtomicUsize::new(0));
        let holders = rayon::current_num_threads();
        let gave_up = Arc::new(AtomicBool::new(false));
        for _ in 0..holders {
            let (held, started, gave_up) = (held.clone(), started.clone(), gave_up.clone());
            rayon::spawn(move || {
                started.fetch_add(1, Relaxed);
                let (released, wake) = &*held;
                let guard = released.lock().unwrap();
                let (_released, waited) = wake.wait_timeout_while(guard, Duration::from_secs(60), |r| !*r).unwrap();
                if waited.timed_out() {
                    gave_up.store(true, Relaxed);
                }
            });
        }
        while started.load(Relaxed) < holders {
            std::thread::yield_now();
        }
        let sum: u64 = on_own_workers(|| (0..10_000u64).into_par_iter().map(|i| i * 2).sum());
        assert!(!gave_up.load(Relaxed), "the work waited for the shared pool's workers");
        *held.0.lock().unwrap() = true;
        held.1.notify_all();
        assert_eq!(sum, 99_990_000);
    }

    #[test]
    fn a_panic_in_work_on_its_own_workers_comes_back_to_the_caller() {
        let caught = std::panic::catch_unwind(|| on_own_workers(|| -> u32 { panic!("in the work") }));
        let message = caught.unwrap_err();
        assert_eq!(message.downcast_ref::<&str>(), Some(&"in the work"));
        assert_eq!(on_own_workers(|| (1..=4u32).into_par_iter().sum::<u32>()), 10, "later work runs");
    }
}
