"""The interactive painting tool in the Image Editor: click adds a point (or, in triangle
mode, a vertex: three make a triangle), click-drag a circle with the drag as its radius.
Colours come from the panel's brush. Esc or right-click ends; Ctrl+Z removes the last shape
this tool added. The logic lives in `canvas_tool` (no bpy)."""

import bpy

from . import bake_service, canvas_tool, changes, operators, recipe_convert

# Shapes added while the texture comes from elsewhere would never show: the tool's poll
# message and the Image Editor panel say so.
NOT_PAINTED = "The texture source is not Painted"


class MATCAP_OT_paint_tool(operators._SceneOperator, bpy.types.Operator):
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
        self.session = canvas_tool.PaintSession(canvas_tool.ShapeBuilder(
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
    return canvas_tool.view_to_canvas(u, v, painting.width, painting.height)


def _refresh():
    """Show the new shapes: repaint the texture Image, the live preview and the live viewport."""
    bpy.ops.matcap.paint_to_image()
    changes.notify()


classes = (MATCAP_OT_paint_tool,)
