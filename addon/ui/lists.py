"""The rows of the recipe's lists as the panels show them (lights, painted shapes); the
buttons beside them run `matcap.list_edit` (addon/operators/lists.py)."""

import bpy


class MATCAP_UL_lights(bpy.types.UIList):
    def draw_item(self, context, layout, data, item, icon, active_data, active_property, index=0):
        row = layout.row(align=True)
        row.label(text=f"{item.type.title()} {index + 1}", icon="LIGHT_SUN" if item.type == "DIRECTIONAL" else "LIGHT_POINT")
        row.prop(item, "color", text="")
        row.prop(item, "intensity", text="")


class MATCAP_UL_shapes(bpy.types.UIList):
    def draw_item(self, context, layout, data, item, icon, active_data, active_property, index=0):
        row = layout.row(align=True)
        row.label(text=f"{index + 1}. {item.type.replace('_', ' ').title()}")
        row.prop(item, "color", text="")


classes = (MATCAP_UL_lights, MATCAP_UL_shapes)
