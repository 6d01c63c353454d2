"""Presets through Blender's preset system: each preset is a small Python file that applies a
recipe (`bpy.ops.matcap.apply_recipe`). Seven ship in `presets/`; users add their own with
the + button (AddPresetBase writes them to the user's `scripts/presets/matcap_creator`).
Choosing one in the menu runs it (`matcap.apply_preset`) and names the matcap after it.
The menu shows each preset's matcap as the sidebar preview does (bare, on Suzanne or on the
active mesh), baked and drawn natively and shown as the scene's colour settings show
renders (`thumbnails`). The batch command reads a preset's recipe without running it
(`core.presets.read_preset`)."""

import json
import os

import bpy
import bpy.utils.previews
import matcap_native

from ..core.native_errors import NATIVE_ERRORS, NATIVE_OR_FILE_ERRORS
from ..core.presets import SHIPPED, SUBDIR, is_shipped, presets_in, read_preset, shipped_stems, stem
from . import preview, view_transform


def preset_files() -> list[str]:
    """Every preset: the shipped ones, then the user's."""
    return [path for folder in (SHIPPED, *bpy.utils.preset_paths(SUBDIR)) for path in presets_in(folder)]


def preset_name(path: str) -> str:
    """The name of the preset file `path`, as the menu shows it and the matcap takes it. A user
    preset whose file is named like a shipped one's says so: the menu would list two alike."""
    name = bpy.path.display_name(path)
    if not is_shipped(path) and stem(path) in shipped_stems():
        name += " (user)"
    return name


THUMBNAIL_SIZE = 96
# The menu's thumbnails, in units of an icon (20 px at the default UI scale).
THUMBNAIL_SCALE = 4.0
_thumbnails = None
# Per preset file: what its thumbnail shows (the file's version, what it is shown on and
# under which colour settings) and whether it baked, so that a menu redraw bakes nothing that
# has not changed.
_drawn: dict[str, tuple] = {}


def thumbnails(paths: list[str], shape: str, table=None) -> dict:
    """Each preset's thumbnail (a bpy.types.ImagePreview): its matcap as the sidebar preview
    shows it (`shape`, Preview On), baked and drawn natively at THUMBNAIL_SIZE², shown
    through `table` (a view_transform.Table; by default the scene's, made if need be), again
    only when the preset file, what it is shown on or the table's colour settings change (the
    active mesh is followed by name, not by its edits). None for a preset that does not bake:
    choosing it reports why. Raises view_transform.ERRORS where the scene's table cannot be
    made."""
    if table is None:
        table = view_transform.table(bpy.context.scene)
    active = bpy.context.active_object if shape == "ACTIVE" else None
    shown_on = (shape, active.name if active is not None else "", table.settings)
    mesh, mesh_made = None, False
    shown = {}
    for path in paths:
        try:
            version = os.stat(path).st_mtime_ns
        except OSError:
            shown[path] = None
            continue
        if _drawn.get(path, (None,))[0] != (version, shown_on):
            if not mesh_made:
                try:
                    mesh = preview.mesh_shown_on(shape)
                except NATIVE_ERRORS:
                    mesh = None  # an active mesh that will not draw: the bare matcaps
                mesh_made = True
            icon = _thumbnails.get(path) or _thumbnails.new(path)
            try:
                recipe = json.loads(matcap_native.normalize_recipe(read_preset(path)))
                result = matcap_native.bake({**recipe, "size": THUMBNAIL_SIZE, "samples": preview.SAMPLES})
                preview.draw_icon(icon, result, mesh, THUMBNAIL_SIZE, table)
                _drawn[path] = ((version, shown_on), True)
            except NATIVE_OR_FILE_ERRORS:
                _drawn[path] = ((version, shown_on), False)
        shown[path] = _thumbnails[path] if _drawn[path][1] else None
    return shown


def menu_title(scene) -> str:
    """The Presets menu's title in `scene`: the preset last chosen or added there (the scene
    holds it, so undo and loading a file bring back theirs), while its file exists."""
    path = scene.matcap_creator.preset
    return preset_name(path) if path and os.path.isfile(path) else "Presets"


def register() -> None:
    global _thumbnails
    _thumbnails = bpy.utils.previews.new()


def unregister() -> None:
    global _thumbnails
    bpy.utils.previews.remove(_thumbnails)
    _thumbnails = None
    _drawn.clear()
