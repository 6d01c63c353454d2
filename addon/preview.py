"""The live preview: a 256² matcap in the sidebar that follows every property change (while
Live is on, it shows the live viewport's bakes instead of baking its own).

Changes (addon/changes.py) only schedule a timer (debounce); the timer builds the recipe on
the main thread and hands it to a background thread that bakes with the GIL released, always
the latest recipe only (older pending ones are dropped: bake_service.BackgroundBake);
finished bakes are copied into the preview icon on the main thread. So dragging a slider
never waits for a bake."""

import bpy
import bpy.utils.previews
import matcap_native
import numpy as np

from . import bake_service, changes, long_work, mesh_arrays, preferences, studio
from .native_errors import NATIVE_ERRORS

SIZE = 256
SAMPLES = 2  # 256² × 2×2: 3 ms plain, 6 ms textured (2 cores), on the speed/error front (docs/conventions.md)
DEBOUNCE_S = 0.05
POLL_S = 0.02

_bakes = bake_service.BackgroundBake("matcap-preview")
_previews = None
error = ""
# While Live is on the preview shows the live viewport's bakes and bakes none of its own: one
# bake per change serves both, and the live bakes get the machine (the preview's own, 3 to 4
# of them to each live one while a slider is dragged, took 40 % of the live rate).
_shows_live = False


def preview_recipe(scene) -> dict:
    return {**bake_service.bake_recipe(scene), "size": SIZE, "samples": SAMPLES}


def icon_id() -> int:
    return _previews["matcap"].icon_id if _previews is not None else 0


def pixels() -> np.ndarray:
    """The preview's RGBA display values (sRGB), row 0 = the bottom."""
    return np.array(_previews["matcap"].image_pixels_float[:], dtype=np.float32)


def _at_size(linear: np.ndarray, size: int) -> np.ndarray:
    """A bake of a multiple of `size` (the live viewport's) averaged down to `size`²; others as
    they are (an icon is drawn at any size)."""
    factor = linear.shape[0] // size
    if factor < 2 or linear.shape[0] != factor * size:
        return linear
    # A sum of strided views: ten times faster here than a mean over two axes of a reshape.
    total = np.zeros((size, size, 3), dtype=np.float32)
    for row in range(factor):
        for column in range(factor):
            total += linear[row::factor, column::factor]
    return total / (factor * factor)


def draw_icon(icon, result, mesh, size: int) -> None:
    """Show a bake in a preview icon (a bpy.types.ImagePreview) as the sidebar shows it: the
    matcap itself (`mesh` None), or the matcap on `mesh`, framed and drawn natively at `size`²."""
    if mesh is None:
        linear = _at_size(result.combined, size)
        rgba = np.ones(linear.shape[:2] + (4,), dtype=np.float32)
        rgba[..., :3] = linear
    else:
        view, projection = matcap_native.frame(mesh, (size, size))
        rgba = matcap_native.render_preview(
            mesh,
            result,
            view,
            projection,
            size=(size, size),
            samples=SAMPLES,
            backend=preferences.backend(),
            workbench=mesh_arrays.WORKBENCH,
        )
    rgba[..., :3] = matcap_native.linear_to_srgb(np.ascontiguousarray(rgba[..., :3]))
    icon.image_size = (rgba.shape[1], rgba.shape[0])
    # foreach_set copies the buffer at once; assigning the array converts it value by value
    # (25 ms for 256², on the main thread).
    icon.image_pixels_float.foreach_set(np.ascontiguousarray(rgba[::-1]).ravel())


def _show(result) -> None:
    scene = bpy.context.scene
    shape = scene.matcap_creator.preview_shape if scene is not None else "SPHERE"
    draw_icon(_previews["matcap"], result, preview_mesh(shape), SIZE)


_suzanne = None


def preview_mesh(shape: str):
    """The mesh a preview shows the matcap on (`shape`, the Preview On setting), None for the
    bare matcap: Suzanne (built once, smooth) or the active mesh object as evaluated, in its
    own space."""
    global _suzanne
    if shape == "SUZANNE":
        if _suzanne is None:
            import bmesh

            bm = bmesh.new()
            bmesh.ops.create_monkey(bm)
            for face in bm.faces:
                face.smooth = True
            mesh = bpy.data.meshes.new("matcap preview suzanne")
            bm.to_mesh(mesh)
            bm.free()
            _suzanne = matcap_native.Mesh(*mesh_arrays.mesh_arrays(mesh))
            bpy.data.meshes.remove(mesh)
        return _suzanne
    active = bpy.context.active_object if shape == "ACTIVE" else None
    if active is None or active.type != "MESH":
        return None
    entry = mesh_arrays.object_entry(active, bpy.context.evaluated_depsgraph_get())
    return matcap_native.Mesh(*entry["mesh"])


def show_bake(outcome) -> None:
    """Show a finished bake, or the error that came instead."""
    global error
    # BaseException: a native panic is one, and the worker hands on whatever the bake raised.
    if isinstance(outcome, BaseException):
        error = long_work.error_text(outcome)
    else:
        error = ""
        try:
            _show(outcome)
        except NATIVE_ERRORS as problem:
            # The mesh shown on (the active object) would not draw.
            error = str(problem)
    studio.redraw_3d_views()


def tick():
    """The timer: submit the scene's current recipe if it changed, show a finished bake.
    Returns the next interval, or None when idle (the timer then stops)."""
    scene = bpy.context.scene
    if scene is None or _previews is None or _shows_live:
        return None
    try:
        _bakes.submit(scene, preview_recipe(scene))
    except ValueError as problem:
        show_bake(problem)
    outcome = _bakes.take()
    if outcome is not None:
        show_bake(outcome)
    return POLL_S if _bakes.busy() else None


def schedule() -> None:
    """Refresh the preview soon (after DEBOUNCE_S), unless a refresh is already on its way."""
    if _previews is not None and not _shows_live and not bpy.app.timers.is_registered(tick):
        bpy.app.timers.register(tick, first_interval=DEBOUNCE_S)


def show_live_bakes(on: bool) -> None:
    """With `on` (Live on), show only the bakes handed to `show_bake` and bake none; else
    bake the preview's own again, starting now."""
    global _shows_live
    _shows_live = on
    if on:
        if bpy.app.timers.is_registered(tick):
            bpy.app.timers.unregister(tick)
        _bakes.wait()
    else:
        refresh()


def refresh() -> None:
    """Bake the preview again soon even if the recipe looks unchanged."""
    _bakes.forget()
    schedule()


def register() -> None:
    global _previews
    _previews = bpy.utils.previews.new()
    _previews.new("matcap")
    changes.follow(schedule, refresh)


def unregister() -> None:
    global _previews
    changes.unfollow(schedule)
    if bpy.app.timers.is_registered(tick):
        bpy.app.timers.unregister(tick)
    _bakes.wait()
    _bakes.forget()
    bpy.utils.previews.remove(_previews)
    _previews = None
