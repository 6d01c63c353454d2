"""Operators. Errors from the native layer (ValueError, OSError) are reported here, in one
place, through ``self.report``."""

import bpy
import matcap_native

from . import studio


class MATCAP_OT_bake_and_apply(bpy.types.Operator):
    """Bake the scene's matcap recipe, install it as a studio light and show it in every 3D view"""

    bl_idname = "matcap.bake_and_apply"
    bl_label = "Bake & Apply"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        if context.scene is None or not hasattr(context.scene, "matcap_creator"):
            cls.poll_message_set("Needs a scene")
            return False
        return True

    def execute(self, context):
        settings = context.scene.matcap_creator
        try:
            result = matcap_native.bake(settings.recipe_json or "{}")
            name = studio.install(result, settings.name, context.scene)
        except (ValueError, OSError) as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        settings.installed_name = name
        self.report({"INFO"}, f"Installed matcap {name}")
        return {"FINISHED"}


classes = (MATCAP_OT_bake_and_apply,)
