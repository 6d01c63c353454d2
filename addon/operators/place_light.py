"""Place Light in the Image Editor: click or drag on the matcap and the active light's
highlight follows the cursor; Shift past the rim places a rim light. Esc or right-click ends;
Ctrl+Z takes back the last placement. The tool shows the matcap it edits in the editor and
bakes it again as the light moves (the live preview and live viewport follow through
`changes`). The logic lives in `core.place_light` (no bpy)."""

import bpy
import matcap_native
import numpy as np

from ..blender import bake_service, changes, preview
from ..blender.images import float_image
from ..core.native_errors import NATIVE_ERRORS, message
from ..core.place_light import PlaceSession, view_to_disk
from .base import SceneOperator


class MATCAP_OT_place_light(SceneOperator, bpy.types.Operator):
    """Place the active light by clicking or dragging where its highlight should be on the matcap (Shift past the rim: a rim light)"""

    bl_idname = "matcap.place_light"
    bl_label = "Place Light"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        if not super().poll(context):
            return False
        settings = context.scene.matcap_creator
        if not 0 <= settings.active_light < len(settings.lights):
            cls.poll_message_set("No light chosen: add one to the light list")
            return False
        if settings.lights[settings.active_light].type != "DIRECTIONAL":
            cls.poll_message_set("The active light is a point light: Place Light aims directional lights")
            return False
        if context.area is None or context.area.type != "IMAGE_EDITOR":
            cls.poll_message_set("Run it in an Image Editor")
            return False
        return True

    def invoke(self, context, event):
        settings = bake_service.settings_of(context.scene)
        light = settings.lights[settings.active_light]
        self.session = PlaceSession(light.direction)
        try:
            context.space_data.image = show(context.scene)
        except NATIVE_ERRORS as e:
            self.report({"ERROR"}, message(e))
            return {"CANCELLED"}
        context.window_manager.modal_handler_add(self)
        context.workspace.status_text_set("Click/drag: highlight here · Shift past the rim: rim light · "
                                          "Ctrl+Z: undo · Esc: done")
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        settings = context.scene.matcap_creator
        region_xy = (event.mouse_region_x, event.mouse_region_y)
        inside = 0 <= region_xy[0] < context.region.width and 0 <= region_xy[1] < context.region.height
        u, v = context.region.view2d.region_to_view(*region_xy)
        disk = view_to_disk(u, v, settings.flip)
        action, direction = self.session.event(event.type, event.value, event.ctrl, event.shift, disk, inside)
        if action in {"set", "undo"}:
            settings.lights[settings.active_light].direction = direction
            changes.notify()
            try:
                show(context.scene)
            except NATIVE_ERRORS as e:
                self.report({"WARNING"}, message(e))
        elif action in {"finish", "cancel"}:
            context.workspace.status_text_set(None)
            return {"FINISHED"} if action == "finish" else {"CANCELLED"}
        return {"PASS_THROUGH"} if action == "pass" else {"RUNNING_MODAL"}


def show(scene):
    """The Image of the scene's matcap that the tool shows, baked now as the live preview
    bakes it (`preview.preview_recipe`)."""
    combined = matcap_native.bake(preview.preview_recipe(scene), **bake_service.texture_of(scene)).combined
    rgba = np.concatenate([combined, np.ones(combined.shape[:2] + (1,), np.float32)], axis=2)
    return float_image(f"{scene.matcap_creator.name} matcap", rgba)


classes = (MATCAP_OT_place_light,)
