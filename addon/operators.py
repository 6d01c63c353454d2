"""Operators. Errors from the native layer (ValueError, OSError) are reported here, in one
place, through ``self.report``."""

import json

import bpy
import matcap_native
from bpy_extras.io_utils import ExportHelper, ImportHelper

from . import files, properties, recipe_convert, studio


def settings_of(scene):
    """The scene's settings. Every property's default is the default recipe's value; only
    the light list cannot have a default, so the default lights are added on first use."""
    settings = scene.matcap_creator
    if not settings.initialized:
        recipe_convert.add_lights(settings, properties.DEFAULT["lights"])
        settings.initialized = True
    return settings


def recipe_of(scene) -> dict:
    return recipe_convert.to_recipe(settings_of(scene), bpy.path.abspath)


class _SceneOperator:
    @classmethod
    def poll(cls, context):
        if context.scene is None or not hasattr(context.scene, "matcap_creator"):
            cls.poll_message_set("Needs a scene")
            return False
        return True


class MATCAP_OT_bake_and_apply(_SceneOperator, bpy.types.Operator):
    """Bake the scene's matcap recipe, install it as a studio light and show it in every 3D view"""

    bl_idname = "matcap.bake_and_apply"
    bl_label = "Bake & Apply"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        try:
            result = matcap_native.bake(recipe_of(context.scene))
            name = studio.install(result, context.scene.matcap_creator.name, context.scene)
        except (ValueError, OSError) as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        context.scene.matcap_creator.installed_name = name
        self.report({"INFO"}, f"Installed matcap {name}")
        return {"FINISHED"}


class MATCAP_OT_load_recipe(_SceneOperator, bpy.types.Operator, ImportHelper):
    """Replace the scene's matcap recipe with one read from a JSON file"""

    bl_idname = "matcap.load_recipe"
    bl_label = "Load Recipe"
    bl_options = {"REGISTER", "UNDO"}
    filename_ext = ".json"
    filter_glob: bpy.props.StringProperty(default="*.json", options={"HIDDEN"})

    def execute(self, context):
        try:
            recipe = json.loads(matcap_native.read_recipe(self.filepath))
        except (ValueError, OSError) as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        recipe_convert.from_recipe(context.scene.matcap_creator, recipe)
        return {"FINISHED"}


class MATCAP_OT_save_recipe(_SceneOperator, bpy.types.Operator, ExportHelper):
    """Write the scene's matcap recipe to a JSON file"""

    bl_idname = "matcap.save_recipe"
    bl_label = "Save Recipe"
    filename_ext = ".json"
    filter_glob: bpy.props.StringProperty(default="*.json", options={"HIDDEN"})

    def execute(self, context):
        try:
            text = matcap_native.normalize_recipe(recipe_of(context.scene))
            # The file browser asked before an existing file is replaced (check_existing).
            files.write_text_atomic(self.filepath, text + "\n")
        except (ValueError, OSError) as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        return {"FINISHED"}


classes = (MATCAP_OT_bake_and_apply, MATCAP_OT_load_recipe, MATCAP_OT_save_recipe)
