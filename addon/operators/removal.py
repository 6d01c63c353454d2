"""Remove Old Versions and Remove Matcap: the scene's own installed matcaps, never one that a
scene, a 3D view or the saved file shows."""

import bpy

from ..blender import studio
from .base import SceneOperator


class MATCAP_OT_remove_old_versions(SceneOperator, bpy.types.Operator):
    """Remove this scene's older installed versions of its matcap (never one that a scene, a 3D view or the saved file shows)"""

    bl_idname = "matcap.remove_old_versions"
    bl_label = "Remove Old Versions"

    @classmethod
    def poll(cls, context):
        if not super().poll(context):
            return False
        if studio.owner_of(context.scene) is None:
            cls.poll_message_set("Nothing to remove: this file has not baked a matcap of its own yet")
            return False
        if not studio.removable_versions(context.scene):
            cls.poll_message_set("Nothing to remove: no older version that nothing shows")
            return False
        return True

    def invoke(self, context, event):
        count = len(studio.removable_versions(context.scene))
        return context.window_manager.invoke_confirm(self, event, message=f"Remove {count} old version(s)?")

    def execute(self, context):
        removed = studio.removable_versions(context.scene)
        studio.remove_names(removed)
        self.report({"INFO"}, f"Removed {len(removed)} old version(s)")
        return {"FINISHED"}


class MATCAP_OT_remove(SceneOperator, bpy.types.Operator):
    """Remove this scene's matcap: every installed version of it, studio lights and files"""

    bl_idname = "matcap.remove"
    bl_label = "Remove Matcap"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        if not super().poll(context):
            return False
        settings = context.scene.matcap_creator
        if not settings.installed_name:
            cls.poll_message_set("Nothing installed yet: Bake & Apply first")
            return False
        if not studio.removable_matcap(context.scene):
            cls.poll_message_set("This matcap belongs to another file (or the one this was copied from), or another "
                                 "scene shows it: Bake & Apply makes one of this scene's own")
            return False
        return True

    def invoke(self, context, event):
        name = context.scene.matcap_creator.installed_name
        return context.window_manager.invoke_confirm(self, event, message=f"Remove {name} and its older versions?")

    def execute(self, context):
        removed = studio.removable_matcap(context.scene)
        studio.remove_names(removed)
        context.scene.matcap_creator.installed_name = ""
        self.report({"INFO"}, f"Removed {len(removed)} version(s) of {context.scene.matcap_creator.name}")
        return {"FINISHED"}


classes = (MATCAP_OT_remove_old_versions, MATCAP_OT_remove)
