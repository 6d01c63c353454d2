"""Long work off the main thread (no bpy): a native call run on a worker thread with a
`matcap_native.Job`, which the main thread polls for progress and cancels (Esc), so that a
4096² bake never freezes Blender's UI."""

import threading

import matcap_native


class Work:
    """`run(job)` on a worker thread, where `job` is this work's `matcap_native.Job`: it must
    not touch bpy (everything it needs is read before). `done()` says when it has ended;
    `outcome()` then returns its value or raises what it raised (`matcap_native.Cancelled`
    once cancelled)."""

    def __init__(self, run, name: str = "matcap-long-work"):
        self.job = matcap_native.Job()
        self._outcome = None
        self._thread = threading.Thread(target=self._run, args=(run,), name=name, daemon=True)
        self._thread.start()

    def _run(self, run) -> None:
        # Any exception, BaseExceptions too (a native panic is one): `outcome` raises it on
        # the main thread, where the operator reports it. Left unset, `outcome` would fail
        # on the missing outcome instead. A SystemExit or KeyboardInterrupt on this thread
        # could stop nothing but the thread, so it is passed on as the others are.
        try:
            self._outcome = (True, run(self.job))
        except BaseException as error:
            self._outcome = (False, error)

    @property
    def progress(self) -> float:
        return self.job.progress

    def cancel(self) -> None:
        self.job.cancel()

    def done(self) -> bool:
        return not self._thread.is_alive()

    def wait(self, timeout: float | None = None) -> None:
        self._thread.join(timeout)

    def outcome(self):
        succeeded, value = self._outcome
        if not succeeded:
            raise value
        return value
