"""The live preview: a 256² matcap in the sidebar that follows every property change (while
Live is on, it shows the live viewport's bakes instead of baking its own).

Changes (addon/blender/changes.py) only schedule a timer (debounce); the timer builds the recipe on
the main thread and hands it to a background thread that bakes with the GIL released, always
the latest recipe only (older pending ones are dropped: bake_service.BackgroundBake);
finished bakes are copied into the preview icon on the main thread. So dragging a slider
never waits for a bake.

The icon holds display values: the bake as the scene's colour settings show Workbench's
renders (view_transform), shown again when those settings change (`icon_id`)."""

import bpy
import bpy.utils.previews
import matcap_native
import numpy as np

from ..core import native_errors
from ..core.native_errors import NATIVE_ERRORS
from . import bake_service, changes, mesh_arrays, preferences, studio, view_transform

SIZE = 256
# 2×2 sub-samples: on the speed/error front (docs/conventions.md) and quick enough to follow a
# dragged slider.
SAMPLES = 2
DEBOUNCE_S = 0.05
POLL_S = 0.02

_bakes = bake_service.BackgroundBake("matcap-preview")
_previews = None
error = ""
# While Live is on the preview shows the live viewport's bakes and bakes none of its own: one
# bake per change serves both, and the live bakes get the machine (the preview's own, several
# to each live one while a slider is dragged, slowed Live down markedly).
_shows_live = False
# The bake shown, as scene-linear RGBA, and the colour settings it was last shown under (or
# was to be: a table that could not be made is not tried again until they change).
_shown_rgba = None
_shown_settings = None


def preview_recipe(scene) -> dict:
    return {**bake_service.recipe_for_bake(scene), "size": SIZE, "samples": SAMPLES}


def icon_id() -> int:
    """The preview icon's id, for the panel that draws it. Blender redraws every region when
    the scene's colour settings change, and colour management cannot run while it draws: a
    change since the icon was shown has a timer show it again (`redisplay`)."""
    if _previews is None:
        return 0
    scene = bpy.context.scene
    if (scene is not None and view_transform.settings(scene) != _shown_settings
            and not bpy.app.timers.is_registered(redisplay)):
        bpy.app.timers.register(redisplay, first_interval=0.0)
    return _previews["matcap"].icon_id


def pixels() -> np.ndarray:
    """The preview's RGBA display values (as the scene shows renders), row 0 = the bottom."""
    return np.array(_previews["matcap"].image_pixels_float[:], dtype=np.float32)


def _at_size(linear: np.ndarray, size: int) -> np.ndarray:
    """A bake of a multiple of `size` (the live viewport's) averaged down to `size`²; others as
    they are (an icon is drawn at any size)."""
    factor = linear.shape[0] // size
    if factor < 2 or linear.shape[0] != factor * size:
        return linear
    # A sum of strided views: much faster than a mean over two axes of a reshape.
    total = np.zeros((size, size, 3), dtype=np.float32)
    for row in range(factor):
        for column in range(factor):
            total += linear[row::factor, column::factor]
    return total / (factor * factor)


def icon_rgba(result, mesh, size: int) -> np.ndarray:
    """A bake as the sidebar shows it, in scene-linear RGBA (row 0 = the top): the matcap
    itself (`mesh` None), or the matcap on `mesh`, framed and drawn natively at `size`²."""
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
    return rgba


def show_in_icon(icon, rgba: np.ndarray, table) -> None:
    """Show scene-linear RGBA (row 0 = the top) in a preview icon (a bpy.types.ImagePreview)
    as display values, through `table` (a view_transform.Table)."""
    # Blender's rows start at the bottom.
    shown = np.empty(rgba.shape, dtype=np.float32)
    shown[..., :3] = table.apply(rgba[::-1, :, :3])
    shown[..., 3] = rgba[::-1, :, 3]
    icon.image_size = (rgba.shape[1], rgba.shape[0])
    # foreach_set copies the buffer at once; assigning the array converts it value by value,
    # too slow for the main thread.
    icon.image_pixels_float.foreach_set(shown.ravel())


def draw_icon(icon, result, mesh, size: int, table) -> None:
    """Show a bake in a preview icon as the sidebar shows it (`icon_rgba`), through `table`."""
    show_in_icon(icon, icon_rgba(result, mesh, size), table)


def _show(result) -> None:
    global _shown_rgba, _shown_settings
    scene = bpy.context.scene
    rgba = icon_rgba(result, mesh_shown_on(scene.matcap_creator.preview_shape), SIZE)
    _shown_rgba, _shown_settings = rgba, view_transform.settings(scene)
    show_in_icon(_previews["matcap"], rgba, view_transform.table(scene))


def redisplay():
    """The timer `icon_id` sets: show the bake again under the scene's colour settings now,
    its table made here (where the presets menu finds it too). Runs once."""
    global _shown_settings, error
    scene = bpy.context.scene
    if scene is None or _previews is None:
        return None
    _shown_settings = view_transform.settings(scene)
    try:
        table = view_transform.table(scene)
        if _shown_rgba is not None:
            show_in_icon(_previews["matcap"], _shown_rgba, table)
    except view_transform.ERRORS as problem:
        error = f"The scene's colour management failed: {native_errors.message(problem)}"
    studio.redraw_3d_views()
    return None


_suzanne = None


def mesh_shown_on(shape: str):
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


def shown_on_note(context) -> str | None:
    """What the panel says where Preview On asks for the active object and the preview shows
    the bare matcap instead (there is no active mesh object); None otherwise."""
    if context.scene.matcap_creator.preview_shape != "ACTIVE":
        return None
    active = context.active_object
    if active is None:
        return "No active object: showing the bare matcap"
    if active.type != "MESH":
        return f"'{active.name}' is not a mesh: showing the bare matcap"
    return None


def show_bake(outcome) -> None:
    """Show a finished bake, or the error that came instead."""
    global error
    # BaseException: a native panic is one, and the worker hands on whatever the bake raised.
    if isinstance(outcome, BaseException):
        error = native_errors.message(outcome)
    else:
        error = ""
        try:
            _show(outcome)
        except (*NATIVE_ERRORS, *view_transform.ERRORS) as problem:
            # The mesh shown on (the active object) would not draw, or the scene's colour
            # management failed.
            error = native_errors.message(problem)
    studio.redraw_3d_views()


def tick():
    """The timer: submit the scene's current recipe if it changed, show a finished bake.
    Returns the next interval, or None when idle (the timer then stops)."""
    scene = bpy.context.scene
    if scene is None or _previews is None or _shows_live:
        return None
    try:
        _bakes.submit(scene, preview_recipe(scene))
    except matcap_native.RecipeError as problem:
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
    # Preview On changes what the icon shows: its bake is drawn again.
    changes.follow(schedule, refresh, shown_on=refresh)


def unregister() -> None:
    global _previews, _shown_rgba, _shown_settings
    changes.unfollow(schedule)
    for timer in (tick, redisplay):
        if bpy.app.timers.is_registered(timer):
            bpy.app.timers.unregister(timer)
    _bakes.wait()
    _bakes.forget()
    bpy.utils.previews.remove(_previews)
    _previews = None
    _shown_rgba = _shown_settings = None
