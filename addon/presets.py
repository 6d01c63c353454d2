"""Presets through Blender's preset system: each preset is a small Python file that applies a
recipe (`bpy.ops.matcap.apply_recipe`). Six ship in `presets/`; users add their own with
the + button (AddPresetBase writes them to the user's `scripts/presets/matcap_creator`).
The batch command reads a preset's recipe without running it (`read_preset`)."""

import ast
import json
import os

import bpy
import matcap_native
from bl_operators.presets import AddPresetBase

from . import files, operators, preview, recipe_convert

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
    raise ValueError(f"{path}: not a MatCap Creator preset (no recipe)")


def preset_files() -> list[str]:
    """Every preset: the shipped ones, then the user's."""
    folders = [SHIPPED, *bpy.utils.preset_paths(SUBDIR)]
    files = []
    for folder in folders:
        if os.path.isdir(folder):
            files += sorted(os.path.join(folder, f) for f in os.listdir(folder) if f.endswith(".py"))
    return files


class MATCAP_OT_apply_recipe(operators._SceneOperator, bpy.types.Operator):
    """Replace the scene's matcap recipe with the given one (what presets run)"""

    bl_idname = "matcap.apply_recipe"
    bl_label = "Apply Recipe"
    bl_options = {"REGISTER", "UNDO", "INTERNAL"}

    recipe: bpy.props.StringProperty(name="Recipe", description="Recipe JSON")

    def execute(self, context):
        try:
            recipe = json.loads(matcap_native.normalize_recipe(self.recipe))
        except ValueError as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        recipe_convert.from_recipe(context.scene.matcap_creator, recipe)
        preview.schedule()
        return {"FINISHED"}


class MATCAP_MT_presets(bpy.types.Menu):
    bl_label = "Presets"
    preset_subdir = SUBDIR
    preset_operator = "script.execute_preset"

    def draw(self, context):
        self.path_menu(
            [SHIPPED, *bpy.utils.preset_paths(SUBDIR)],
            self.preset_operator,
            props_default={"menu_idname": self.bl_idname},
            filter_ext=lambda ext: ext.lower() == ".py",
        )


class MATCAP_OT_add_preset(AddPresetBase, bpy.types.Operator):
    """Add the scene's matcap recipe as a preset, or remove the active preset"""

    bl_idname = "matcap.add_preset"
    bl_label = "Add MatCap Preset"
    preset_menu = "MATCAP_MT_presets"
    preset_subdir = SUBDIR

    def execute(self, context):
        # The recipe first, so that a scene no recipe file can hold is reported, not written.
        if not (self.remove_name or self.remove_active):
            try:
                self.recipe_json = matcap_native.normalize_recipe(operators.recipe_of(context.scene))
            except ValueError as error:
                self.report({"ERROR"}, str(error))
                return {"CANCELLED"}
        return super().execute(context)

    def add(self, context, filepath):
        files.write_text_atomic(filepath, preset_text(self.recipe_json))


classes = (MATCAP_OT_apply_recipe, MATCAP_MT_presets, MATCAP_OT_add_preset)
