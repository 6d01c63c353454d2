"""Operators that connect the recipe with the scene: Paint to Image, Preview Render and Use
Scene Lights. Errors are reported through ``self.report``."""

import os
import tempfile

import bpy
import matcap_native
import numpy as np

from . import bake_service, changes, mesh_arrays, operators, recipe_convert, scene_lights, studio
from .native_errors import NATIVE_ERRORS


def _image(name: str, rgba: np.ndarray):
    """The float Image datablock `name` holding `rgba` (height, width, 4, row 0 = the top),
    created or resized to it."""
    height, width = rgba.shape[:2]
    image = bpy.data.images.get(name)
    if image is None or tuple(image.size) != (width, height) or not image.is_float:
        if image is not None:
            bpy.data.images.remove(image)
        image = bpy.data.images.new(name, width, height, alpha=True, float_buffer=True)
    # Blender's rows start at the bottom.
    image.pixels.foreach_set(np.ascontiguousarray(rgba[::-1]).ravel())
    return image


def _show_in_image_editors(context, image) -> None:
    for area in context.screen.areas if context.screen else ():
        if area.type == "IMAGE_EDITOR":
            area.spaces.active.image = image


class MATCAP_OT_paint_to_image(operators._SceneOperator, bpy.types.Operator):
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
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        image = _image(f"{settings.name} texture", rgba)
        image.update()
        if self.pack:
            image.pack()
        _show_in_image_editors(context, image)
        self.report({"INFO"}, f"Painted {image.name}")
        return {"FINISHED"}


class MATCAP_OT_preview_render(operators._ModalWork, operators._SceneOperator, bpy.types.Operator):
    """Render the scene's visible meshes through Workbench with this matcap into an Image (a bake it needs first runs off the main thread; Esc cancels it)"""

    bl_idname = "matcap.preview_render"
    bl_label = "Preview Render"

    native: bpy.props.BoolProperty(
        name="Native",
        description="Draw with MatCap Creator's own renderer, as Workbench would: no GL context needed",
        default=False,
    )

    @classmethod
    def poll(cls, context):
        if not super().poll(context):
            return False
        if context.scene.camera is None:
            cls.poll_message_set("The scene needs a camera")
            return False
        return True

    def _needs_bake(self, scene) -> bool:
        return self.native or not studio.is_installed(bake_service.settings_of(scene).installed_name)

    def invoke(self, context, event):
        if operators.in_a_window(context) and self._needs_bake(context.scene):
            return self.start_scene_bake(context)
        return self.execute(context)

    def execute(self, context):
        try:
            result = bake_service.bake_scene(context.scene) if self._needs_bake(context.scene) else None
        except NATIVE_ERRORS as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        return self.finish(context, result)

    def finish(self, context, result):
        """Draw with the bake `result` (None: the installed matcap is up to date)."""
        scene = context.scene
        settings = bake_service.settings_of(scene)
        if self.native:
            return self._native(context, scene, settings, result)
        if result is not None:
            try:
                bake_service.install_bake(scene, result)
            except NATIVE_ERRORS as error:
                self.report({"ERROR"}, str(error))
                return {"CANCELLED"}
        shading = scene.display.shading
        saved = (scene.render.engine, shading.light, shading.studio_light, scene.render.filepath,
                 scene.render.image_settings.file_format)
        path = os.path.join(tempfile.mkdtemp(prefix="matcap-preview-"), "preview.png")
        try:
            scene.render.engine = "BLENDER_WORKBENCH"
            # The render's shading only; the 3D views stay as the user set them.
            shading.light = "MATCAP"
            shading.studio_light = settings.installed_name
            scene.render.image_settings.file_format = "PNG"
            scene.render.filepath = path
            bpy.ops.render.render(write_still=True, scene=scene.name)
        finally:
            engine, light, studio_light, filepath, file_format = saved
            scene.render.engine = engine
            scene.render.filepath = filepath
            scene.render.image_settings.file_format = file_format
            shading.light = light
            if light == "MATCAP":
                shading.studio_light = studio_light
        name = f"{settings.name} preview render"
        old = bpy.data.images.get(name)
        if old is not None:
            bpy.data.images.remove(old)
        image = bpy.data.images.load(path)
        image.name = name
        image.pack()
        _show_in_image_editors(context, image)
        self.report({"INFO"}, f"Rendered {image.name}")
        return {"FINISHED"}

    def _native(self, context, scene, settings, result):
        """The scene drawn natively with `result`, the recipe baked in memory (no studio light is
        installed and no render engine runs), into a float Image."""
        try:
            pixels = mesh_arrays.render_scene(scene, result, bake_service.backend())
        except NATIVE_ERRORS as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        image = _image(f"{settings.name} preview render", pixels)
        image.pack()
        _show_in_image_editors(context, image)
        self.report({"INFO"}, f"Drew {image.name} natively")
        return {"FINISHED"}


class MATCAP_OT_use_scene_lights(operators._SceneOperator, bpy.types.Operator):
    """Replace the recipe's lights with the scene's Sun and Point lights, seen from the active camera (or 3D view)"""

    bl_idname = "matcap.use_scene_lights"
    bl_label = "Use Scene Lights"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        scene = context.scene
        region = getattr(context, "region_data", None)
        if scene.camera is not None:
            view = scene.camera.matrix_world.inverted().to_3x3()
        elif region is not None:
            view = region.view_matrix.to_3x3()
        else:
            self.report({"ERROR"}, "Needs an active camera or a 3D view to see the lights from")
            return {"CANCELLED"}
        target = context.active_object if context.active_object and context.active_object.type == "MESH" else None
        centre = target.matrix_world.translation.copy() if target else scene.cursor.location.copy()
        radius = max(max(target.dimensions) / 2.0, 1e-6) if target else 1.0
        lights = [
            (o.data.type, o.matrix_world, o.data.color, o.data.energy)
            for o in scene.objects
            if o.type == "LIGHT" and o.data.type in {"SUN", "POINT"} and o.visible_get()
        ]
        if not lights:
            self.report({"ERROR"}, "The scene has no visible Sun or Point light")
            return {"CANCELLED"}
        settings = bake_service.settings_of(scene)
        settings.lights.clear()
        recipe_convert.add_lights(settings, scene_lights.view_lights(lights, view, centre, radius))
        changes.notify()
        self.report({"INFO"}, f"Using {len(lights)} scene light(s)")
        return {"FINISHED"}


classes = (MATCAP_OT_paint_to_image, MATCAP_OT_preview_render, MATCAP_OT_use_scene_lights)
