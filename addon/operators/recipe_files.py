"""Load Recipe and Save Recipe: the scene's recipe from and to a JSON recipe file."""

import json

import bpy
import matcap_native
from bpy_extras.io_utils import ExportHelper, ImportHelper

from ..blender import bake_service, changes
from ..core import files, recipe_convert
from ..core.native_errors import NATIVE_ERRORS, NATIVE_OR_FILE_ERRORS, message
from .base import SceneOperator


class MATCAP_OT_load_recipe(SceneOperator, bpy.types.Operator, ImportHelper):
    """Replace the scene's matcap recipe with one read from a JSON file"""

    bl_idname = "matcap.load_recipe"
    bl_label = "Load Recipe"
    bl_options = {"REGISTER", "UNDO"}
    filename_ext = ".json"
    filter_glob: bpy.props.StringProperty(default="*.json", options={"HIDDEN"})

    def execute(self, context):
        try:
            recipe = json.loads(matcap_native.read_recipe(self.filepath))
        except NATIVE_ERRORS as error:
            self.report({"ERROR"}, message(error))
            return {"CANCELLED"}
        recipe_convert.from_recipe(context.scene.matcap_creator, recipe)
        changes.notify()
        return {"FINISHED"}


class MATCAP_OT_save_recipe(SceneOperator, bpy.types.Operator, ExportHelper):
    """Write the scene's matcap recipe to a JSON file"""

    bl_idname = "matcap.save_recipe"
    bl_label = "Save Recipe"
    filename_ext = ".json"
    filter_glob: bpy.props.StringProperty(default="*.json", options={"HIDDEN"})

    def execute(self, context):
        try:
            text = matcap_native.normalize_recipe(bake_service.recipe_for_file(context.scene))
            # The file browser asked before an existing file is replaced (check_existing).
            files.write_text_atomic(self.filepath, text + "\n")
        except NATIVE_OR_FILE_ERRORS as error:
            self.report({"ERROR"}, message(error))
            return {"CANCELLED"}
        return {"FINISHED"}


classes = (MATCAP_OT_load_recipe, MATCAP_OT_save_recipe)
