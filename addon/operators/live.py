"""The Live button: the live viewport (`blender.live`) turned on and off."""

import bpy

from ..blender import live, studio
from .base import SceneOperator


class MATCAP_OT_live_toggle(SceneOperator, bpy.types.Operator):
    """Show the recipe in the 3D views while you edit it, as a temporary matcap at the preferences' Live Size (Bake & Apply installs it for good)"""

    bl_idname = "matcap.live_toggle"
    bl_label = "Live"
    # Not an undo step: it changes what the views show, no data.
    bl_options = {"REGISTER"}

    @classmethod
    def poll(cls, context):
        if not super().poll(context):
            return False
        if not live.is_on() and not studio.matcap_views():
            cls.poll_message_set("No 3D view in Solid mode to show a live matcap in")
            return False
        return True

    def execute(self, context):
        if live.is_on():
            live.stop()
            return {"FINISHED"}
        try:
            live.start(context.scene)
        except OSError as problem:  # no temporary folder to be had
            self.report({"ERROR"}, str(problem))
            return {"CANCELLED"}
        return {"FINISHED"}


classes = (MATCAP_OT_live_toggle,)


