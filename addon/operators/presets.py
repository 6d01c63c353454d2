"""The preset operators: applying a recipe (what a preset file runs), applying a preset from
the menu, and adding or removing one (Blender's AddPresetBase)."""

import json
import os

import bpy
import matcap_native
from bl_operators.presets import AddPresetBase

from ..blender import bake_service, changes, presets, studio
from ..core import files, recipe_convert
from ..core.native_errors import message
from ..core.presets import SUBDIR, is_shipped, preset_text, shipped_stems
from .base import SceneOperator


class MATCAP_OT_apply_recipe(SceneOperator, bpy.types.Operator):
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


class MATCAP_OT_apply_preset(SceneOperator, bpy.types.Operator):
    """Apply a preset's recipe and name the matcap after it (so each preset bakes its own matcap)"""

    bl_idname = "matcap.apply_preset"
    bl_label = "Apply MatCap Preset"
    # One undo step for the recipe and the name: the preset's apply_recipe runs inside this
    # operator, where Blender pushes no step of its own.
    bl_options = {"REGISTER", "UNDO", "INTERNAL"}

    filepath: bpy.props.StringProperty(subtype="FILE_PATH", options={"HIDDEN", "SKIP_SAVE"})

    def execute(self, context):
        name = presets.preset_name(self.filepath)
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
        return f"{stem}_user" if stem.casefold() in shipped_stems() else stem

    def execute(self, context):
        if self.remove_active:
            return self._remove_active(context.scene)
        # The recipe first, so that a scene no recipe file can hold is reported, not written.
        if not self.remove_name:
            try:
                self.recipe_json = matcap_native.normalize_recipe(bake_service.recipe_for_file(context.scene))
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
        name = presets.preset_name(path)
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


classes = (MATCAP_OT_apply_recipe, MATCAP_OT_apply_preset, MATCAP_OT_add_preset)
