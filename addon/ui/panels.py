"""The 3D Viewport sidebar's "MatCap" tab: collapsible sections for the texture, material,
lights, sphere and output, and the Bake & Apply and Live buttons; and the Image Editor's
panels of the Paint Shapes and Place Light tools."""

import bpy

from ..blender import live, presets, preview, studio
from ..core import recipe_convert
from ..core.paint_tool import NOT_PAINTED


def _list_buttons(layout, which):
    column = layout.column(align=True)
    for action, icon in (("ADD", "ADD"), ("REMOVE", "REMOVE"), ("DUPLICATE", "DUPLICATE"), ("UP", "TRIA_UP"),
                         ("DOWN", "TRIA_DOWN"), ("CLEAR", "TRASH")):
        op = column.operator("matcap.list_edit", text="", icon=icon)
        op.list, op.action = which, action


class _Section:
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "MatCap"

    @classmethod
    def poll(cls, context):
        return context.scene is not None and hasattr(context.scene, "matcap_creator")


class MATCAP_PT_main(_Section, bpy.types.Panel):
    bl_label = "MatCap Creator"

    def draw(self, context):
        settings = context.scene.matcap_creator
        layout = self.layout
        row = layout.row(align=True)
        row.menu("MATCAP_MT_presets", text=presets.menu_title(context.scene))
        row.operator("matcap.add_preset", text="", icon="ADD")
        row.operator("matcap.add_preset", text="", icon="REMOVE").remove_active = True
        if newer := recipe_convert.newer_settings_message(settings):
            layout.label(text=newer, icon="ERROR")
        layout.template_icon(icon_value=preview.icon_id(), scale=8.0)
        layout.prop(settings, "preview_shape", text="On")
        if note := preview.shown_on_note(context):
            layout.label(text=note, icon="INFO")
        if preview.error:
            layout.label(text=preview.error, icon="ERROR")
        layout.prop(settings, "name")
        row = layout.row(align=True)
        row.operator("matcap.bake_and_apply", icon="SHADING_SOLID")
        row.operator("matcap.live_toggle", text="Live", icon="REC", depress=live.is_on())
        if live.error() and live.error() != preview.error:
            layout.label(text=live.error(), icon="ERROR")
        if studio.is_installed(settings.installed_name):
            layout.label(text=settings.installed_name, icon="CHECKMARK")
        elif settings.installed_name:
            layout.label(text=f"{settings.installed_name} is missing: Bake & Apply again", icon="ERROR")
        row = layout.row(align=True)
        row.operator("matcap.export", icon="EXPORT")
        row.operator("matcap.remove_old_versions", text="", icon="BRUSH_DATA")
        row.operator("matcap.remove", text="", icon="TRASH")
        row = layout.row(align=True)
        row.operator("matcap.preview_render", icon="RENDER_STILL")
        # The same picture from MatCap Creator's own renderer, where no GL context is needed.
        row.operator("matcap.preview_render", text="Native", icon="SHADING_SOLID").native = True
        row = layout.row(align=True)
        row.operator("matcap.load_recipe", icon="FILE_FOLDER")
        row.operator("matcap.save_recipe", icon="FILE_TICK")


class MATCAP_PT_texture(_Section, bpy.types.Panel):
    bl_label = "Texture"
    bl_parent_id = "MATCAP_PT_main"
    bl_options = {"DEFAULT_CLOSED"}

    def draw(self, context):
        settings = context.scene.matcap_creator
        layout = self.layout
        layout.prop(settings, "texture_source", expand=True)
        if settings.texture_source == "IMAGE":
            layout.template_ID(settings, "image", new="image.new", open="image.open")
        elif settings.texture_source == "FILE":
            layout.prop(settings, "image_path")
        elif settings.texture_source == "PAINT":
            painting = settings.painting
            row = layout.row(align=True)
            row.prop(painting, "width")
            row.prop(painting, "height")
            layout.prop(painting, "background")
            layout.prop(painting, "interpolation")
            layout.prop(painting, "use_image")
            if painting.use_image:
                layout.prop(painting, "image_path")
            layout.operator("matcap.paint_to_image", icon="IMAGE_DATA")
            brush = layout.box()
            brush.label(text="Paint in the Image Editor (Paint Shapes)", icon="BRUSH_DATA")
            brush.prop(painting, "tool_mode", expand=True)
            row = brush.row()
            row.prop(painting, "tool_color", text="")
            row.prop(painting, "tool_edge_color", text="")
            row = brush.row()
            row.prop(painting, "tool_point_size")
            row.prop(painting, "tool_softness")
            row = layout.row()
            row.template_list("MATCAP_UL_shapes", "", painting, "shapes", painting, "active_shape", rows=4)
            _list_buttons(row, "SHAPES")
            if 0 <= painting.active_shape < len(painting.shapes):
                _draw_shape(layout.box(), painting.shapes[painting.active_shape])


def _draw_shape(layout, shape):
    layout.prop(shape, "type")
    if shape.type == "POINT":
        for name in ("position", "size", "round", "color"):
            layout.prop(shape, name)
    elif shape.type == "TRIANGLE":
        for point, colour in (("position", "color"), ("point_b", "color_b"), ("point_c", "color_c")):
            row = layout.row()
            row.prop(shape, point, text="")
            row.prop(shape, colour, text="")
    else:
        names = ("position", "radius") if shape.type == "CIRCLE" else ("longitude", "latitude", "angular_radius")
        for name in (*names, "color", "use_edge_color"):
            layout.prop(shape, name)
        if shape.use_edge_color:
            layout.prop(shape, "edge_color")
        layout.prop(shape, "softness")
    layout.prop(shape, "opacity")


class MATCAP_PT_material(_Section, bpy.types.Panel):
    bl_label = "Material"
    bl_parent_id = "MATCAP_PT_main"

    def draw(self, context):
        material = context.scene.matcap_creator.material
        column = self.layout.column()
        for name in ("ka", "kd", "ks", "shininess", "ambient", "diffuse", "specular"):
            column.prop(material, name)


class MATCAP_PT_lights(_Section, bpy.types.Panel):
    bl_label = "Lights"
    bl_parent_id = "MATCAP_PT_main"

    def draw(self, context):
        settings = context.scene.matcap_creator
        layout = self.layout
        if not settings.initialized:
            layout.label(text="Default key and fill lights (edit to change)", icon="INFO")
        layout.operator("matcap.use_scene_lights", icon="LIGHT")
        row = layout.row()
        row.template_list("MATCAP_UL_lights", "", settings, "lights", settings, "active_light", rows=3)
        _list_buttons(row, "LIGHTS")
        if 0 <= settings.active_light < len(settings.lights):
            light = settings.lights[settings.active_light]
            box = layout.box()
            box.prop(light, "type")
            box.prop(light, "direction" if light.type == "DIRECTIONAL" else "position")
            if light.type == "POINT":
                box.prop(light, "falloff")
            box.prop(light, "color")
            box.prop(light, "intensity")
        layout.prop(settings, "ambient_light")


class MATCAP_PT_environment(_Section, bpy.types.Panel):
    bl_label = "Environment"
    bl_parent_id = "MATCAP_PT_main"
    bl_options = {"DEFAULT_CLOSED"}

    def draw(self, context):
        settings = context.scene.matcap_creator
        layout = self.layout
        layout.operator_menu_enum("matcap.from_world", "source", icon="WORLD")
        layout.prop(settings, "environment_source", expand=True)
        if settings.environment_source == "NONE":
            return
        layout.prop(settings, "environment_world" if settings.environment_source == "WORLD" else "environment_image")
        layout.prop(settings, "environment_strength")
        layout.prop(settings, "environment_rotation")


class MATCAP_PT_sphere_output(_Section, bpy.types.Panel):
    bl_label = "Sphere & Output"
    bl_parent_id = "MATCAP_PT_main"
    bl_options = {"DEFAULT_CLOSED"}

    def draw(self, context):
        settings = context.scene.matcap_creator
        column = self.layout.column()
        column.prop(settings, "rotation")
        column.prop(settings, "size")
        row = column.row(align=True)
        row.prop(settings, "sampling", expand=True)
        fixed = row.row(align=True)
        fixed.enabled = settings.sampling == "FIXED"
        fixed.prop(settings, "samples", text="")
        column.prop(settings, "flip")
        column.prop(settings, "format")
        column.operator("matcap.export", icon="EXPORT")


class _ImageEditorPanel:
    bl_space_type = "IMAGE_EDITOR"
    bl_region_type = "UI"
    bl_category = "MatCap"

    @classmethod
    def poll(cls, context):
        return context.scene is not None and hasattr(context.scene, "matcap_creator")


class MATCAP_PT_image_paint(_ImageEditorPanel, bpy.types.Panel):
    bl_label = "MatCap Painting"

    def draw(self, context):
        settings = context.scene.matcap_creator
        painting = settings.painting
        layout = self.layout
        if settings.texture_source != "PAINT":
            layout.label(text=NOT_PAINTED, icon="INFO")
            layout.prop_enum(settings, "texture_source", "PAINT", text="Set Texture to Painted")
            return
        layout.operator("matcap.paint_to_image", icon="IMAGE_DATA")
        layout.operator("matcap.paint_tool", icon="BRUSH_DATA")
        layout.prop(painting, "tool_mode", expand=True)
        layout.prop(painting, "tool_color")
        layout.prop(painting, "tool_edge_color")
        layout.prop(painting, "tool_point_size")
        layout.prop(painting, "tool_softness")


class MATCAP_PT_image_lights(_ImageEditorPanel, bpy.types.Panel):
    bl_label = "MatCap Lights"

    def draw(self, context):
        settings = context.scene.matcap_creator
        layout = self.layout
        row = layout.row()
        row.template_list("MATCAP_UL_lights", "image_editor", settings, "lights", settings, "active_light", rows=3)
        layout.operator("matcap.place_light", icon="LIGHT_SUN")


classes = (
    MATCAP_PT_main,
    MATCAP_PT_texture,
    MATCAP_PT_material,
    MATCAP_PT_lights,
    MATCAP_PT_environment,
    MATCAP_PT_sphere_output,
    MATCAP_PT_image_paint,
    MATCAP_PT_image_lights,
)
