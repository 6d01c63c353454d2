"""A worker thread that bakes the newest recipe only (no bpy): the live preview's and the
live viewport's, so that dragging a slider never waits for a bake."""

import threading


class LatestOnlyBaker:
    """Bakes submitted recipes on a worker thread, skipping all but the newest pending one.
    `bake(recipe, **keywords)` runs on that thread; the native bake releases the GIL.

    Whatever `bake` raises is that recipe's outcome, for the caller to report, and the next
    recipe still bakes: the native errors, a bug's exception, a native panic
    (`pyo3_runtime.PanicException`, a BaseException), even SystemExit or KeyboardInterrupt,
    which on a worker thread would end the thread and nothing else, unseen."""

    def __init__(self, bake, thread_name: str = "matcap-bake"):
        self._bake = bake
        self._thread_name = thread_name
        self._lock = threading.Lock()
        self._pending = None
        self._result = None
        self._worker = None

    def submit(self, recipe: dict, keywords: dict | None = None) -> None:
        """Bake `recipe` (with `matcap_native.bake`'s other keywords: the texture's, the
        backend) when the worker is free, replacing any recipe still waiting."""
        with self._lock:
            self._pending = (recipe, keywords or {})
            if self._worker is None:
                self._start()

    def _start(self) -> None:
        # With the lock held: `submit`, `busy` and the worker's own end all read `_worker`.
        self._worker = threading.Thread(target=self._run, name=self._thread_name, daemon=True)
        self._worker.start()

    def _run(self) -> None:
        try:
            while True:
                with self._lock:
                    pending, self._pending = self._pending, None
                    if pending is None:
                        return
                recipe, keywords = pending
                try:
                    outcome = self._bake(recipe, **keywords)
                except BaseException as error:
                    outcome = error
                with self._lock:
                    self._result = (recipe, outcome)
        finally:
            # However the thread ends: a worker left set would make `busy` true for good
            # and `submit` start no other, so no recipe would bake again.
            with self._lock:
                self._worker = None
                # A recipe submitted after the last look saw this worker still set.
                if self._pending is not None:
                    self._start()

    def busy(self) -> bool:
        with self._lock:
            return self._worker is not None or self._result is not None

    def take(self):
        """(recipe, result or error) of the newest finished bake, once; else None."""
        with self._lock:
            result, self._result = self._result, None
            return result

    def wait(self, timeout: float = 30.0) -> None:
        worker = self._worker
        if worker is not None:
            worker.join(timeout)
