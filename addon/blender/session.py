"""Keeping scenes, installed matcaps, the live preview and the live viewport in step with
what Blender does around them: loading a file (File > New, File > Open), undo and redo,
saving, switching scenes, editing the texture Image. All of the add-on's app handlers live
here."""

import bpy
from bpy.app.handlers import persistent

from ..core import recipe_convert
from . import bake_service, changes, live, studio


def initialize_scenes() -> None:
    """Bring scenes saved by an earlier version to this one's units, and give every scene its
    default lights now, so the light list shows them from the start."""
    for scene in bpy.data.scenes:
        if scene.matcap_creator.initialized:
            recipe_convert.migrate(scene.matcap_creator)
            # (No operator runs at load to report it: the console says it, the panel shows it.)
            if message := recipe_convert.newer_settings_message(scene.matcap_creator):
                print(f"MatCap Creator: scene {scene.name!r}: {message}")
        bake_service.settings_of(scene)


@persistent
def _before_load(*_args) -> None:
    # The temporary lights are this file's views' only: gone before another file opens.
    live.stop()


@persistent
def _after_load(*_args) -> None:
    initialize_scenes()
    studio.reconcile(after_undo=False)
    changes.refresh()


@persistent
def _after_undo_or_redo(*_args) -> None:
    studio.reconcile(after_undo=True)
    changes.refresh()


@persistent
def _before_save(filepath, *_args) -> None:
    live.before_save(bpy.context.scene)
    studio.record_save(filepath)


@persistent
def _after_save(filepath, *_args) -> None:
    studio.after_save(filepath)
    live.after_save()


@persistent
def _after_depsgraph_update(scene, depsgraph) -> None:
    if not scene.matcap_creator.initialized:
        bake_service.settings_of(scene)  # a scene made since the last load
    changes.on_depsgraph_update(scene, depsgraph)


_HANDLERS = (
    ("load_pre", _before_load),
    ("load_post", _after_load),
    ("undo_post", _after_undo_or_redo),
    ("redo_post", _after_undo_or_redo),
    ("save_pre", _before_save),
    ("save_post", _after_save),
    ("depsgraph_update_post", _after_depsgraph_update),
)


def register() -> None:
    for event, handler in _HANDLERS:
        getattr(bpy.app.handlers, event).append(handler)
    # Enabling the add-on at start-up runs before any file is loaded, where data cannot be
    # written; load_post initialises those scenes.
    if isinstance(bpy.data, bpy.types.BlendData):
        initialize_scenes()
    changes.refresh()


def unregister() -> None:
    for event, handler in _HANDLERS:
        handlers = getattr(bpy.app.handlers, event)
        while handler in handlers:
            handlers.remove(handler)
