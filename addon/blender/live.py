"""The live viewport: with Live on, the 3D views show the scene's current recipe while it is
edited, not only after Bake & Apply.

Each change (addon/blender/changes.py) schedules a timer, debounced as the preview's is; the timer
hands the recipe, at the preferences' Live Size with the recipe's own sampling, to a worker
thread (bake_service.BackgroundBake) that bakes it and writes it as a two-pass EXR into a
temporary folder of its own (never the user's studio-light folder). Back on the main thread
the file is loaded as a studio light under a fresh name (Blender caches a matcap's image by
name), the 3D views that show the live matcap switch to it, the previous light and its file
are removed, and the sidebar's preview shows the same bake (it bakes none of its own while
Live is on). Turning Live off, unregistering the add-on and loading a .blend remove
every temporary light and the folder, and put the views back; quitting Blender removes the
folder (docs/blender.md)."""

import atexit
import itertools
import os
import shutil
import tempfile

import bpy
import matcap_native

from ..core import naming, native_errors
from . import bake_service, changes, preferences, preview, studio

DEBOUNCE_S = 0.05
POLL_S = 0.02
# Names already used stay in Blender's caches after their light is removed: live matcaps are
# numbered across this Blender session, never from 1 again.
_RUN = naming.new_owner()
_numbers = itertools.count(1)


class _Session:
    """One stretch of Live on: its folder, its bakes, the light the views show, and what the
    views it took at the start showed before."""

    def __init__(self, scene):
        self.folder = tempfile.mkdtemp(prefix="matcap-live-")
        self.bakes = bake_service.BackgroundBake("matcap-live", then=self._write)
        # (light, matcap) of each view Live shows in (by its shading's address; Blender's
        # Python objects of views dangle when their screen goes), before Live.
        self.before = {s.as_pointer(): (s.light, studio.shown(s)) for s in studio.matcap_views()}
        # The scene's matcap when Live started: one baked since is what the views show after.
        self.installed_before = scene.matcap_creator.installed_name
        self.light = ""
        self.error = ""
        # The shadings pointed elsewhere while the file is saved (before_save).
        self.saving: list[int] = []

    def _write(self, result):
        """On the worker thread: the bake as a new file in the folder (written atomically).
        Returns (the bake, the file's path)."""
        path = os.path.join(self.folder, naming.live_file_name(_RUN, next(_numbers)))
        result.save(path, "exr2")
        return result, path


_session: _Session | None = None


def is_on() -> bool:
    return _session is not None


def error() -> str:
    """Why the live matcap is not current ('' when it is)."""
    return _session.error if _session is not None else ""


def light() -> str:
    """The name of the studio light the live views show ('' before the first bake)."""
    return _session.light if _session is not None else ""


def folder() -> str:
    """The folder of the live matcap files ('' while Live is off)."""
    return _session.folder if _session is not None else ""


def live_recipe(scene) -> dict:
    """The scene's bake recipe at the live size (its sampling as the recipe says)."""
    return {**bake_service.recipe_for_bake(scene), "size": preferences.get().live_size}


def _show(session: _Session, path: str) -> None:
    """Load a finished bake as a studio light, show it in the views that showed the previous
    one (at the first, those Live took at its start) and remove the previous one. Raises
    OSError."""
    name = os.path.basename(path)
    if bpy.context.preferences.studio_lights.load(path, "MATCAP") is None:
        os.remove(path)
        raise OSError(f"{name}: Blender did not accept the live matcap file")
    for shading in studio.view_shadings():
        first = not session.light and shading.as_pointer() in session.before and shading.type == "SOLID"
        if first or (session.light and studio.shown(shading) == session.light):
            studio.show(shading, name)
    previous, session.light = session.light, name
    if previous:
        _remove(session, [previous])


def _remove(session: _Session, names) -> None:
    studio.remove_lights(names)
    for name in names:
        path = os.path.join(session.folder, name)
        if os.path.isfile(path):
            os.remove(path)


def tick():
    """The timer: submit the scene's current recipe if it changed, show a finished bake.
    Returns the next interval, or None when idle (the timer then stops). Errors are kept for
    the panel, never raised."""
    session, scene = _session, bpy.context.scene
    if session is None or scene is None:
        return None
    try:
        session.bakes.submit(scene, live_recipe(scene))
    except matcap_native.RecipeError as problem:
        session.error = str(problem)
        preview.show_bake(problem)
    outcome = session.bakes.take()
    if isinstance(outcome, BaseException):
        session.error = native_errors.message(outcome)
        preview.show_bake(outcome)
    elif outcome is not None:
        result, path = outcome
        try:
            _show(session, path)
            session.error = ""
        except OSError as problem:
            session.error = str(problem)
        preview.show_bake(result)
    return POLL_S if session.bakes.busy() else None


def schedule() -> None:
    """Update the live matcap soon (after DEBOUNCE_S), unless an update is on its way."""
    if _session is not None and not bpy.app.timers.is_registered(tick):
        bpy.app.timers.register(tick, first_interval=DEBOUNCE_S)


def refresh() -> None:
    """Update the live matcap soon even if the recipe looks unchanged."""
    if _session is not None:
        _session.bakes.forget()
        schedule()


def start(scene) -> None:
    """Turn Live on: the views that `studio.matcap_views` picks show the live matcap from its
    first bake on."""
    global _session
    if _session is None:
        _session = _Session(scene)
        preview.show_live_bakes(True)
        schedule()


def _shadings() -> list:
    """The 3D views' and the scenes' render shadings."""
    return [*studio.view_shadings(), *(s.display.shading for s in bpy.data.scenes)]


def _live_shadings(session: _Session) -> list:
    if not session.light:
        return []
    return [s for s in _shadings() if studio.shown(s) == session.light]


def _views_back(session: _Session, scene) -> None:
    """Point every shading that shows the live light elsewhere: at the scene's matcap if it
    was baked while Live was on, else at what the view showed before Live, else at Blender's
    default matcap."""
    baked = scene.matcap_creator.installed_name if scene is not None else ""
    if baked == session.installed_before or not studio.is_installed(baked):
        baked = ""
    for shading in _live_shadings(session):
        light_before, matcap_before = session.before.get(shading.as_pointer(), ("MATCAP", ""))
        if baked:
            studio.show(shading, baked)
        elif light_before != "MATCAP":
            shading.light = light_before
        else:
            studio.show(shading, matcap_before if studio.find(matcap_before) else studio.fallback_matcap())


def stop() -> None:
    """Turn Live off: the views are put back (`_views_back`), and every temporary studio light
    and file is removed with the folder. A bake under way is waited for (it writes there)."""
    global _session
    session, _session = _session, None
    if session is None:
        return
    if bpy.app.timers.is_registered(tick):
        bpy.app.timers.unregister(tick)
    session.bakes.wait()
    _views_back(session, bpy.context.scene)
    _remove(session, [entry.name for entry in bpy.context.preferences.studio_lights
                      if entry.type == "MATCAP" and os.path.dirname(entry.path) == session.folder])
    shutil.rmtree(session.folder, ignore_errors=True)
    preview.show_live_bakes(False)
    studio.redraw_3d_views()


def before_save(scene) -> None:
    """While the file is written, the views that show the live light show what Live off
    would: a saved file must not point at a temporary light (in a later session Blender would
    show its default matcap instead)."""
    if _session is not None:
        _session.saving = [s.as_pointer() for s in _live_shadings(_session)]
        _views_back(_session, scene)


def after_save() -> None:
    """The views pointed elsewhere for the save show the live light again."""
    if _session is not None:
        for shading in _shadings():
            if shading.as_pointer() in _session.saving:
                studio.show(shading, _session.light)
        _session.saving = []


def _at_exit() -> None:
    # Quitting Blender unregisters no add-on; its studio lights go with it, the files would not.
    if _session is not None:
        shutil.rmtree(_session.folder, ignore_errors=True)


def register() -> None:
    changes.follow(schedule, refresh)
    atexit.register(_at_exit)


def unregister() -> None:
    atexit.unregister(_at_exit)
    stop()
    changes.unfollow(schedule)
