"""The interactive painting tool in the Image Editor: click adds a point (or, in triangle
mode, a vertex: three make a triangle), click-drag a circle with the drag as its radius.
Colours come from the panel's brush. Esc or right-click ends; Ctrl+Z removes the last shape
this tool added. The logic lives in `core.paint_tool` (no bpy). Paint to Image makes the
Image of the painted texture that the tool paints on."""

import bpy
import matcap_native

from ..blender import bake_service, changes
from ..blender.images import float_image, show_in_image_editors
from ..core import recipe_convert
from ..core.native_errors import NATIVE_ERRORS, message
from ..core.paint_tool import NOT_PAINTED, PaintSession, ShapeBuilder, view_to_canvas
from .base import SceneOperator


class MATCAP_OT_paint_tool(SceneOperator, bpy.types.Operator):
    """Paint shapes onto the matcap texture by clicking and dragging in the Image Editor"""

    bl_idname = "matcap.paint_tool"
    bl_label = "Paint Shapes"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        if not super().poll(context):
            return False
        if context.scene.matcap_creator.texture_source != "PAINT":
            cls.poll_message_set(f"{NOT_PAINTED}: set Texture to Painted in the MatCap sidebar")
            return False
        if context.area is None or context.area.type != "IMAGE_EDITOR":
            cls.poll_message_set("Run it in an Image Editor showing the painted texture")
            return False
        return True

    def invoke(self, context, event):
        painting = bake_service.settings_of(context.scene).painting
        self.session = PaintSession(ShapeBuilder(
            painting.tool_mode, painting.tool_color, painting.tool_edge_color, painting.tool_point_size, painting.tool_softness))
        context.window_manager.modal_handler_add(self)
        context.workspace.status_text_set("Click: point/vertex · Drag: circle · Ctrl+Z: undo shape · Esc: done")
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        painting = context.scene.matcap_creator.painting
        region_xy = (event.mouse_region_x, event.mouse_region_y)
        inside = 0 <= region_xy[0] < context.region.width and 0 <= region_xy[1] < context.region.height
        action, shape = self.session.event(event.type, event.value, event.ctrl, region_xy, _canvas(context, region_xy), inside)
        if action == "add":
            recipe_convert.add_shape(painting, shape)
            painting.active_shape = len(painting.shapes) - 1
            _refresh()
        elif action == "undo":
            painting.shapes.remove(len(painting.shapes) - 1)
            painting.active_shape = len(painting.shapes) - 1
            _refresh()
        elif action in {"finish", "cancel"}:
            context.workspace.status_text_set(None)
            return {"FINISHED"} if action == "finish" else {"CANCELLED"}
        return {"PASS_THROUGH"} if action == "pass" else {"RUNNING_MODAL"}


def _canvas(context, region_xy):
    u, v = context.region.view2d.region_to_view(*region_xy)
    painting = context.scene.matcap_creator.painting
    return view_to_canvas(u, v, painting.width, painting.height)


def _refresh():
    """Show the new shapes: repaint the texture Image, the live preview and the live viewport."""
    bpy.ops.matcap.paint_to_image()
    changes.notify()


class MATCAP_OT_paint_to_image(SceneOperator, bpy.types.Operator):
    """Create or update an Image with the painted texture, to view or paint further in the Image Editor"""

    bl_idname = "matcap.paint_to_image"
    bl_label = "Paint to Image"
    bl_options = {"REGISTER", "UNDO"}

    pack: bpy.props.BoolProperty(name="Pack", description="Pack the image into the .blend file", default=False)

    def execute(self, context):
        settings = bake_service.settings_of(context.scene)
        try:
            rgba = matcap_native.paint(recipe_convert.painting(settings.painting, bpy.path.abspath))
        except NATIVE_ERRORS as error:
            self.report({"ERROR"}, message(error))
            return {"CANCELLED"}
        image = float_image(f"{settings.name} texture", rgba)
        image.update()
        if self.pack:
            image.pack()
        show_in_image_editors(context, image)
        self.report({"INFO"}, f"Painted {image.name}")
        return {"FINISHED"}


classes = (MATCAP_OT_paint_tool, MATCAP_OT_paint_to_image)
