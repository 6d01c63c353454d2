"""Presets through Blender's preset system: each preset is a small Python file that applies a
recipe (`bpy.ops.matcap.apply_recipe`). Seven ship in `presets/`; users add their own with
the + button (AddPresetBase writes them to the user's `scripts/presets/matcap_creator`).
Choosing one in the menu runs it (`matcap.apply_preset`) and names the matcap after it.
The menu shows each preset's matcap as the sidebar preview does (bare, on Suzanne or on the
active mesh), baked and drawn natively and shown as the scene's colour settings show
renders (`thumbnails`). The batch command reads a
preset's recipe without running it (`read_preset`)."""

import ast
import json
import os

import bpy
import bpy.utils.previews
import matcap_native
from bl_operators.presets import AddPresetBase

from . import bake_service, changes, files, operators, preview, recipe_convert, studio, view_transform
from .native_errors import NATIVE_ERRORS, NATIVE_OR_FILE_ERRORS, message

SUBDIR = "matcap_creator"
SHIPPED = os.path.join(os.path.dirname(__file__), "presets")

_TEMPLATE = """# MatCap Creator preset. The recipe is JSON (docs/recipe.md).
import bpy
bpy.ops.matcap.apply_recipe(recipe=r'''
{recipe}
''')
"""


def preset_text(recipe_json: str) -> str:
    return _TEMPLATE.format(recipe=recipe_json.strip())


def read_preset(path: str) -> str:
    """The recipe JSON of a preset file, read without executing it."""
    with open(path, encoding="utf-8") as f:
        tree = ast.parse(f.read(), path)
    for node in ast.walk(tree):
        if isinstance(node, ast.keyword) and node.arg == "recipe" and isinstance(node.value, ast.Constant):
            return node.value.value
    raise matcap_native.RecipeError(f"{path}: not a MatCap Creator preset (no recipe)")


def _presets_in(folder: str) -> list[str]:
    if not os.path.isdir(folder):
        return []
    return sorted(os.path.join(folder, f) for f in os.listdir(folder) if f.endswith(".py"))


def preset_files() -> list[str]:
    """Every preset: the shipped ones, then the user's."""
    return [path for folder in (SHIPPED, *bpy.utils.preset_paths(SUBDIR)) for path in _presets_in(folder)]


def _stem(path: str) -> str:
    # Case-folded, as the batch command compares output files (macOS and Windows ignore case).
    return os.path.splitext(os.path.basename(path))[0].casefold()


def _shipped_stems() -> set[str]:
    return {_stem(path) for path in _presets_in(SHIPPED)}


def is_shipped(path: str) -> bool:
    return os.path.dirname(path) == SHIPPED


def preset_name(path: str) -> str:
    """The name of the preset file `path`, as the menu shows it and the matcap takes it. A user
    preset whose file is named like a shipped one's says so: the menu would list two alike."""
    name = bpy.path.display_name(path)
    if not is_shipped(path) and _stem(path) in _shipped_stems():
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
                    mesh = preview.preview_mesh(shape)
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


class MATCAP_OT_apply_recipe(operators._SceneOperator, bpy.types.Operator):
    """Replace the scene's matcap recipe with the given one (what presets run)"""

    bl_idname = "matcap.apply_recipe"
    bl_label = "Apply Recipe"
    bl_options = {"REGISTER", "UNDO", "INTERNAL"}

    recipe: bpy.props.StringProperty(name="Recipe", description="Recipe JSON")

    def execute(self, context):
        try:
            recipe = json.loads(matcap_native.normalize_recipe(self.recipe))
        except matcap_native.RecipeError as error:
            self.report({"ERROR"}, message(error))
            return {"CANCELLED"}
        recipe_convert.from_recipe(context.scene.matcap_creator, recipe)
        changes.notify()
        return {"FINISHED"}


class MATCAP_OT_apply_preset(operators._SceneOperator, bpy.types.Operator):
    """Apply a preset's recipe and name the matcap after it (so each preset bakes its own matcap)"""

    bl_idname = "matcap.apply_preset"
    bl_label = "Apply MatCap Preset"
    # One undo step for the recipe and the name: the preset's apply_recipe runs inside this
    # operator, where Blender pushes no step of its own.
    bl_options = {"REGISTER", "UNDO", "INTERNAL"}

    filepath: bpy.props.StringProperty(subtype="FILE_PATH", options={"HIDDEN", "SKIP_SAVE"})

    def execute(self, context):
        name = preset_name(self.filepath)
        try:
            bpy.utils.execfile(self.filepath)
        # A preset is a Python file (Blender's own presets are run the same way): whatever it
        # raises is the preset's failure, reported, and the menu's title stays as it was.
        except Exception as error:
            self.report({"ERROR"}, f"Preset '{name}' failed: {message(error).strip()}")
            return {"CANCELLED"}
        studio.start_matcap_for_preset(context.scene, name)
        context.scene.matcap_creator.name = name
        context.scene.matcap_creator.preset = self.filepath
        return {"FINISHED"}


def menu_title(scene) -> str:
    """The Presets menu's title in `scene`: the preset last chosen or added there (the scene
    holds it, so undo and loading a file bring back theirs), while its file exists."""
    path = scene.matcap_creator.preset
    return preset_name(path) if path and os.path.isfile(path) else "Presets"


class MATCAP_MT_presets(bpy.types.Menu):
    bl_label = "Presets"
    preset_subdir = SUBDIR
    preset_operator = MATCAP_OT_apply_preset.bl_idname

    def draw(self, context):
        # Drawn here, not by Menu.path_menu, which gives every entry the same icon.
        paths = preset_files()
        # Blender refuses to make a table of its colour management while it draws (as
        # AttributeError): the sidebar preview makes the scene's from a timer its panel, which
        # holds this menu, asks for (preview.icon_id); until then the entries show no thumbnails.
        try:
            table = view_transform.table(context.scene)
        except (AttributeError, *view_transform.ERRORS):
            table = None
        shape = context.scene.matcap_creator.preview_shape
        shown = thumbnails(paths, shape, table) if table is not None else dict.fromkeys(paths)
        grid = self.layout.grid_flow(columns=3, even_columns=True, even_rows=True)
        for path in paths:
            cell = grid.column(align=True)
            cell.template_icon(icon_value=shown[path].icon_id if shown[path] else 0, scale=THUMBNAIL_SCALE)
            cell.operator(self.preset_operator, text=preset_name(path), translate=False).filepath = path


class MATCAP_OT_add_preset(AddPresetBase, bpy.types.Operator):
    """Add the scene's matcap recipe as a preset, or remove the active preset"""

    bl_idname = "matcap.add_preset"
    bl_label = "Add MatCap Preset"
    preset_menu = "MATCAP_MT_presets"
    preset_subdir = SUBDIR

    @staticmethod
    def as_filename(name):
        # The batch command names each output after its preset's file and refuses two presets
        # that would write one file: a user preset named like a shipped one gets its own.
        stem = AddPresetBase.as_filename(name)
        return f"{stem}_user" if stem.casefold() in _shipped_stems() else stem

    def execute(self, context):
        if self.remove_active:
            return self._remove_active(context.scene)
        # The recipe first, so that a scene no recipe file can hold is reported, not written.
        if not self.remove_name:
            try:
                self.recipe_json = matcap_native.normalize_recipe(bake_service.recipe_of(context.scene))
            except matcap_native.RecipeError as error:
                self.report({"ERROR"}, message(error))
                return {"CANCELLED"}
        return super().execute(context)

    def _remove_active(self, scene):
        # Not AddPresetBase's: it looks the title up among the user's presets only, so it
        # silently does nothing for a shipped one, and it may find another of the same title.
        path = scene.matcap_creator.preset
        if not path or not os.path.isfile(path):
            self.report({"ERROR"}, "No preset chosen: choose the one to remove in the Presets menu")
            return {"CANCELLED"}
        name = preset_name(path)
        if is_shipped(path):
            self.report({"ERROR"}, f"'{name}' is a shipped preset: it cannot be removed")
            return {"CANCELLED"}
        try:
            os.remove(path)
        except OSError as error:
            self.report({"ERROR"}, f"Cannot remove the preset '{name}': {error.strerror or error}")
            return {"CANCELLED"}
        scene.matcap_creator.preset = ""
        self.report({"INFO"}, f"Removed the preset '{name}'")
        return {"FINISHED"}

    def add(self, context, filepath):
        files.write_text_atomic(filepath, preset_text(self.recipe_json))
        # The menu is titled with the new preset, and − now removes this one.
        context.scene.matcap_creator.preset = filepath


classes = (MATCAP_OT_apply_recipe, MATCAP_OT_apply_preset, MATCAP_MT_presets, MATCAP_OT_add_preset)


def register() -> None:
    global _thumbnails
    _thumbnails = bpy.utils.previews.new()


def unregister() -> None:
    global _thumbnails
    bpy.utils.previews.remove(_thumbnails)
    _thumbnails = None
    _drawn.clear()
