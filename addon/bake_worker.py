"""A worker thread that bakes the newest recipe only (no bpy): the live preview's and the
live viewport's, so that dragging a slider never waits for a bake."""

import threading


class LatestOnlyBaker:
    """Bakes submitted recipes on a worker thread, skipping all but the newest pending one.
    `bake(recipe, **texture)` runs on that thread; the native bake releases the GIL."""

    def __init__(self, bake, thread_name: str = "matcap-bake"):
        self._bake = bake
        self._thread_name = thread_name
        self._lock = threading.Lock()
        self._pending = None
        self._result = None
        self._worker = None

    def submit(self, recipe: dict, texture: dict | None = None) -> None:
        """Bake `recipe` (with `matcap_native.bake`'s `texture` keywords) when the worker is
        free, replacing any recipe still waiting."""
        with self._lock:
            self._pending = (recipe, texture or {})
            if self._worker is None:
                self._worker = threading.Thread(target=self._run, name=self._thread_name, daemon=True)
                self._worker.start()

    def _run(self) -> None:
        while True:
            with self._lock:
                pending, self._pending = self._pending, None
                if pending is None:
                    self._worker = None
                    return
            recipe, texture = pending
            try:
                outcome = self._bake(recipe, **texture)
            except (ValueError, OSError) as error:
                outcome = error
            with self._lock:
                self._result = (recipe, outcome)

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
