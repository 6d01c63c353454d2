"""Operators that connect the recipe with the scene: Paint to Image, Preview Render and Use
Scene Lights. Errors are reported through ``self.report``."""

import os
import tempfile

import bpy
import matcap_native
import numpy as np
from mathutils import Euler, Matrix

from . import bake_service, changes, mesh_arrays, operators, recipe_convert, scene_lights, studio, worlds
from .native_errors import NATIVE_ERRORS


def float_image(name: str, rgba: np.ndarray):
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
        image = float_image(f"{settings.name} texture", rgba)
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
        image = float_image(f"{settings.name} preview render", pixels)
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


# View space to world space in Blender's front view (docs/conventions.md, Environment): view x
# → world X, view y → world Z, view z → world −Y.
FRONT_VIEW = Matrix(((1.0, 0.0, 0.0), (0.0, 0.0, -1.0), (0.0, 1.0, 0.0)))


def world_environment(world):
    """The image file and the lookup rotation (a 3×3: the Mapping node's, inverted for its
    Texture type, which turns the texture rather than the vector) of `world`'s Environment
    Texture; None where it has none with an image."""
    tree = getattr(world, "node_tree", None) if world is not None else None
    for node in tree.nodes if tree is not None else ():
        if node.type != "TEX_ENVIRONMENT" or node.image is None:
            continue
        rotation = Matrix.Identity(3)
        links = node.inputs["Vector"].links
        if links and links[0].from_node.type == "MAPPING":
            mapping = links[0].from_node
            rotation = Euler(mapping.inputs["Rotation"].default_value, "XYZ").to_matrix()
            if mapping.vector_type == "TEXTURE":
                rotation.invert()
        return bpy.path.abspath(node.image.filepath, library=node.image.library), rotation
    return None


def environment_rotation(lookup, view_to_world):
    """The recipe's environment rotation (Euler XYZ, radians) that shows the world looked up
    with `lookup` as the view whose view-to-world rotation is `view_to_world` sees it:
    R·B = lookup·view_to_world, B the front view's."""
    return (lookup @ view_to_world @ FRONT_VIEW.transposed()).to_euler("XYZ")


_world_items_kept = []


def _world_items(_self, _context):
    # Blender reads the strings after this returns: they are kept here.
    _world_items_kept[:] = [("SCENE", "Scene World", "The scene world's Environment Texture, turned by its Mapping node")] + [
        (name, os.path.splitext(name)[0].title(), f"Blender's bundled world HDRI {name}") for name in worlds.names(worlds.folder())
    ]
    return _world_items_kept


class MATCAP_OT_from_world(operators._SceneOperator, bpy.types.Operator):
    """Light the matcap with the scene world's HDRI or one of Blender's bundled world HDRIs, as the active 3D view sees it"""

    bl_idname = "matcap.from_world"
    bl_label = "From World"
    bl_options = {"REGISTER", "UNDO"}

    source: bpy.props.EnumProperty(name="World", description="Where the HDRI comes from", items=_world_items)

    def execute(self, context):
        settings = bake_service.settings_of(context.scene)
        # The 3D view it runs in (from its sidebar: the view's own region), else the front view.
        region = getattr(context, "region_data", None) or getattr(context.space_data, "region_3d", None)
        view_to_world = region.view_matrix.to_3x3().transposed() if region is not None else FRONT_VIEW
        if self.source == "SCENE":
            found = world_environment(context.scene.world)
            if found is None:
                self.report({"WARNING"}, "The scene's world has no Environment Texture with an image: add one, "
                                         "or pick one of Blender's world HDRIs")
                return {"CANCELLED"}
            path, lookup = found
            try:
                notes = matcap_native.environment_warnings(path)
            except NATIVE_ERRORS as e:
                self.report({"ERROR"}, f"The world's image cannot be used: {e}")
                return {"CANCELLED"}
            settings.environment_source, settings.environment_image = "FILE", path
        else:
            lookup, notes = Matrix.Identity(3), []
            settings.environment_source, settings.environment_world = "WORLD", self.source
        settings.environment_rotation = environment_rotation(lookup, view_to_world)
        for note in notes:
            self.report({"WARNING"}, note)
        changes.notify()
        return {"FINISHED"}


classes = (MATCAP_OT_paint_to_image, MATCAP_OT_preview_render, MATCAP_OT_use_scene_lights, MATCAP_OT_from_world)
