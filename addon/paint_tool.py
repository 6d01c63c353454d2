"""The interactive painting tool in the Image Editor: click adds a point (or, in triangle
mode, a vertex: three make a triangle), click-drag a circle with the drag as its radius.
Colours come from the panel's brush. Esc or right-click ends; Ctrl+Z removes the last shape
this tool added. The logic lives in `canvas_tool` (no bpy)."""

import bpy

from . import canvas_tool, operators, preview, recipe_convert


class MATCAP_OT_paint_tool(operators._SceneOperator, bpy.types.Operator):
    """Paint shapes onto the matcap texture by clicking and dragging in the Image Editor"""

    bl_idname = "matcap.paint_tool"
    bl_label = "Paint Shapes"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        if not super().poll(context):
            return False
        if context.area is None or context.area.type != "IMAGE_EDITOR":
            cls.poll_message_set("Run it in an Image Editor showing the painted texture")
            return False
        return True

    def invoke(self, context, event):
        painting = operators.settings_of(context.scene).painting
        self.builder = canvas_tool.ShapeBuilder(painting.tool_mode, painting.tool_color, painting.tool_edge_color,
                                                painting.tool_point_size, painting.tool_softness)
        self.press = None
        self.added = 0
        context.window_manager.modal_handler_add(self)
        context.workspace.status_text_set("Click: point/vertex · Drag: circle · Ctrl+Z: undo shape · Esc: done")
        return {"RUNNING_MODAL"}

    def _canvas(self, context, event):
        u, v = context.region.view2d.region_to_view(event.mouse_region_x, event.mouse_region_y)
        painting = context.scene.matcap_creator.painting
        return canvas_tool.view_to_canvas(u, v, painting.width, painting.height)

    def _refresh(self, context):
        bpy.ops.matcap.paint_to_image()
        preview.schedule()

    def modal(self, context, event):
        painting = context.scene.matcap_creator.painting
        if event.type in {"ESC", "RIGHTMOUSE"} and event.value == "PRESS":
            self.builder.cancel_pending()
            context.workspace.status_text_set(None)
            return {"FINISHED"} if self.added else {"CANCELLED"}
        if event.type == "Z" and event.ctrl and event.value == "PRESS":
            if self.builder.cancel_pending() == 0 and self.added > 0:
                painting.shapes.remove(len(painting.shapes) - 1)
                self.added -= 1
                self._refresh(context)
            return {"RUNNING_MODAL"}
        if event.type == "LEFTMOUSE" and event.value == "PRESS":
            self.press = (self._canvas(context, event), (event.mouse_region_x, event.mouse_region_y))
            return {"RUNNING_MODAL"}
        if event.type == "LEFTMOUSE" and event.value == "RELEASE" and self.press is not None:
            (press_canvas, (px, py)), self.press = self.press, None
            distance = ((event.mouse_region_x - px) ** 2 + (event.mouse_region_y - py) ** 2) ** 0.5
            shape = self.builder.gesture(press_canvas, self._canvas(context, event), distance)
            if shape is not None:
                recipe_convert.add_shape(painting, shape)
                painting.active_shape = len(painting.shapes) - 1
                self.added += 1
                self._refresh(context)
            return {"RUNNING_MODAL"}
        return {"PASS_THROUGH"}


classes = (MATCAP_OT_paint_tool,)
