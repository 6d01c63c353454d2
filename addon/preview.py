"""The live preview: a 256² matcap in the sidebar that follows every property change.

Changes only schedule a timer (debounce); the timer builds the recipe on the main thread and
hands it to a background thread that bakes with the GIL released, always the latest recipe
only (older pending ones are dropped); finished bakes are copied into the preview icon on
the main thread. So dragging a slider never waits for a bake."""

import threading

import bpy
import bpy.utils.previews
import matcap_native
import numpy as np

from . import bake_service, image_pixels

SIZE = 256
SAMPLES = 2  # 256² × 2×2: 3 ms plain, 6 ms textured (2 cores), on the speed/error front (docs/conventions.md)
DEBOUNCE_S = 0.05
POLL_S = 0.02


class LatestOnlyBaker:
    """Bakes submitted recipes on a worker thread, skipping all but the newest pending one."""

    def __init__(self, bake=matcap_native.bake):
        self._bake = bake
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
                self._worker = threading.Thread(target=self._run, name="matcap-preview", daemon=True)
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


_baker = LatestOnlyBaker()
_previews = None
_submitted = None
# (texture key, bake keywords) of the decoded texture the preview bakes with.
_texture = None
error = ""
# Edits of the scene's texture Image seen so far (depsgraph updates, the timer's checks), the
# Image's state the timer last saw, and the last scene: the preview follows painting and
# scene switches.
_image_edits = 0
_watched = None
_scene = None
WATCH_S = 1.0
# The largest texture Image whose pixels the timer reads and hashes each second: 1024² takes
# about 7 ms here (2048² takes 83 ms, too long for the main thread). Larger ones are followed
# by their first stroke and by depsgraph updates.
HASHED_PIXELS = 1024 * 1024


def preview_recipe(scene) -> dict:
    return {**bake_service.bake_recipe(scene), "size": SIZE, "samples": SAMPLES}


def _image_of(scene):
    settings = scene.matcap_creator
    return settings.image if settings.texture_source == "IMAGE" else None


def _texture_key(scene):
    """What the preview's texture depends on beyond the recipe: which Image, how its pixels
    are read (colour space, size, depth) and how often they were edited (pixels are read when
    one of these changes, not on every tick)."""
    image = _image_of(scene)
    if image is None:
        return None
    return (image.name_full, image.colorspace_settings.name, tuple(image.size), image.is_float, _image_edits)


def icon_id() -> int:
    return _previews["matcap"].icon_id if _previews is not None else 0


def pixels() -> np.ndarray:
    """The preview's RGBA display values (sRGB), row 0 = the bottom."""
    return np.array(_previews["matcap"].image_pixels_float[:], dtype=np.float32)


def _show(result) -> None:
    srgb = matcap_native.linear_to_srgb(result.combined)
    rgba = np.concatenate([srgb, np.ones((*srgb.shape[:2], 1), dtype=np.float32)], axis=-1)
    preview = _previews["matcap"]
    preview.image_size = (result.size, result.size)
    preview.image_pixels_float = np.ascontiguousarray(rgba[::-1], dtype=np.float32).ravel()


def tick():
    """The timer: submit the scene's current recipe if it changed, show a finished bake.
    Returns the next interval, or None when idle (the timer then stops)."""
    global _submitted, _texture, error
    scene = bpy.context.scene
    if scene is None or _previews is None:
        return None
    try:
        recipe = preview_recipe(scene)
        key = (recipe, _texture_key(scene))
        if key != _submitted:
            # The Image's pixels are read and decoded when they change, not with each recipe;
            # an edited Image too large for the timer to hash is read again each time.
            if _texture is None or _texture[0] != key[1] or _unwatched(scene):
                _texture = (key[1], bake_service.texture_of(scene))
            _baker.submit(recipe, _texture[1])
            _submitted = key
    except ValueError as problem:
        error = str(problem)
        _redraw_3d_views()
    finished = _baker.take()
    if finished is not None:
        _, outcome = finished
        if isinstance(outcome, Exception):
            error = str(outcome)
        else:
            error = ""
            _show(outcome)
        _redraw_3d_views()
    return POLL_S if _baker.busy() else None


def _redraw_3d_views() -> None:
    for window in bpy.context.window_manager.windows:
        for area in window.screen.areas:
            if area.type == "VIEW_3D":
                area.tag_redraw()


def schedule() -> None:
    """Refresh the preview soon (after DEBOUNCE_S), unless a refresh is already on its way."""
    if _previews is not None and not bpy.app.timers.is_registered(tick):
        bpy.app.timers.register(tick, first_interval=DEBOUNCE_S)


def on_change(_settings, _context) -> None:
    """The update callback of every recipe property."""
    schedule()


def refresh() -> None:
    """Bake the preview again soon even if the recipe looks unchanged: after loading a file,
    undo or redo, and in a fresh session."""
    global _submitted, _texture
    _submitted = _texture = None
    schedule()


def _image_edited() -> None:
    global _image_edits
    _image_edits += 1
    schedule()


def on_depsgraph_update(scene, depsgraph) -> None:
    """Follow a switch of scene and updates of the scene's texture Image."""
    global _scene
    if scene.as_pointer() != _scene:
        _scene = scene.as_pointer()
        schedule()
    image = _image_of(scene)
    if image is not None and any(isinstance(u.id, bpy.types.Image) and u.id.name_full == image.name_full
                                 for u in depsgraph.updates):
        _image_edited()


def _unwatched(scene) -> bool:
    image = _image_of(scene)
    return image is not None and image.is_dirty and image.size[0] * image.size[1] > HASHED_PIXELS


def watch_image():
    """Timer: painting in the Image Editor need not tell the depsgraph, so once a second the
    texture Image's state is compared: becoming dirty (the first stroke), and, for images
    small enough to hash in a few milliseconds, the pixels of a dirty one (later strokes)."""
    global _watched
    scene = bpy.context.scene
    image = _image_of(scene) if scene is not None else None
    if image is None:
        _watched = None
        return WATCH_S
    small = image.size[0] * image.size[1] <= HASHED_PIXELS
    state = (image.name_full, image.is_dirty, image_pixels.signature(image) if image.is_dirty and small else None)
    if _watched is not None and _watched[0] == state[0] and _watched != state:
        _image_edited()
    _watched = state
    return WATCH_S


def register() -> None:
    global _previews
    _previews = bpy.utils.previews.new()
    _previews.new("matcap")
    bpy.app.timers.register(watch_image, first_interval=WATCH_S, persistent=True)


def unregister() -> None:
    global _previews, _submitted, _texture
    for timer in (tick, watch_image):
        if bpy.app.timers.is_registered(timer):
            bpy.app.timers.unregister(timer)
    _baker.wait()
    _baker.take()
    bpy.utils.previews.remove(_previews)
    _previews = None
    _submitted = _texture = None
