"""Preview Render: the scene's visible meshes drawn with the recipe as it is now, through
Workbench with a temporary matcap (`blender.render`) or natively (`blender.mesh_arrays`)."""

import bpy

from ..blender import bake_service, mesh_arrays, render
from ..blender.images import float_image, show_in_image_editors
from ..core.native_errors import NATIVE_ERRORS, NATIVE_OR_FILE_ERRORS, message
from .base import ModalWork, SceneOperator


class MATCAP_OT_preview_render(ModalWork, SceneOperator, bpy.types.Operator):
    """Render the scene's visible meshes through Workbench with the recipe as it is now into an Image, through a temporary matcap: the installed one stays as it is (the bake runs off the main thread first; Esc cancels it)"""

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

    def execute(self, context):
        try:
            return self.run_or_start(context, bake_service.prepare_bake(context.scene))
        except NATIVE_ERRORS as error:
            self.report({"ERROR"}, message(error))
            return {"CANCELLED"}

    def finish(self, context, result):
        """Draw the scene with `result`, the bake of its recipe as it is now."""
        scene = context.scene
        settings = bake_service.settings_of(scene)
        if self.native:
            return self._native(context, scene, settings, result)
        try:
            image = render.workbench_render(scene, result)
        except (*NATIVE_OR_FILE_ERRORS, RuntimeError) as error:  # RuntimeError: Blender's render refused
            self.report({"ERROR"}, f"Preview Render failed: {message(error)}")
            return {"CANCELLED"}
        name = f"{settings.name} preview render"
        old = bpy.data.images.get(name)
        if old is not None:
            bpy.data.images.remove(old)
        image.name = name
        show_in_image_editors(context, image)
        self.report({"INFO"}, f"Rendered {image.name}")
        return {"FINISHED"}

    def _native(self, context, scene, settings, result):
        """The scene drawn natively with `result`, the recipe baked in memory (no studio light is
        installed and no render engine runs), into a float Image of scene-linear light that the
        Image Editor shows as it shows renders (docs/preview.md)."""
        try:
            pixels = mesh_arrays.render_scene(scene, result, bake_service.backend())
        except NATIVE_ERRORS as error:
            self.report({"ERROR"}, message(error))
            return {"CANCELLED"}
        image = float_image(f"{settings.name} preview render", pixels)
        # Packing makes it a file's Image: the Image Editor applies View as Render to no
        # generated one.
        image.pack()
        image.use_view_as_render = True
        show_in_image_editors(context, image)
        self.report({"INFO"}, f"Drew {image.name} natively")
        return {"FINISHED"}


classes = (MATCAP_OT_preview_render,)
