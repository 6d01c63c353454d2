"""Operators that connect the recipe with the scene: Paint to Image, Preview Render, Use
Scene Lights and From World. Errors are reported through ``self.report``."""

import itertools
import os
import shutil
import tempfile

import bpy
import matcap_native
import numpy as np
from mathutils import Euler, Matrix

from . import bake_service, changes, mesh_arrays, naming, operators, recipe_convert, scene_lights, studio
from .native_errors import NATIVE_ERRORS, NATIVE_OR_FILE_ERRORS, message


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
            self.report({"ERROR"}, message(error))
            return {"CANCELLED"}
        image = float_image(f"{settings.name} texture", rgba)
        image.update()
        if self.pack:
            image.pack()
        _show_in_image_editors(context, image)
        self.report({"INFO"}, f"Painted {image.name}")
        return {"FINISHED"}


# Preview Render's temporary matcaps are named as the live viewport's are, numbered in a run
# of their own: Blender caches a matcap's image by name, so each render's name is new.
_PREVIEW_RUN = naming.new_owner()
_preview_numbers = itertools.count(1)


# The output settings a Preview Render writes its PNG with, in the order they are set and put
# back: Blender 5.0's media type before the formats it offers, a format before its depths.
_PNG_OUTPUT = (("media_type", "IMAGE"), ("file_format", "PNG"))
_OUTPUT_SAVED = ("media_type", "file_format", "color_mode", "color_depth")


def _render_with_matcap(scene, light: str, path: str) -> None:
    """Render `scene` through Workbench with the matcap `light` into the PNG `path`; the
    scene's settings come back as they were and the 3D views are not touched. Raises
    RuntimeError."""
    shading = scene.display.shading
    output = scene.render.image_settings
    saved = (scene.render.engine, shading.light, shading.studio_light, scene.render.filepath)
    saved_output = [(name, getattr(output, name)) for name in _OUTPUT_SAVED if hasattr(output, name)]
    try:
        scene.render.engine = "BLENDER_WORKBENCH"
        # The render's shading only; the 3D views stay as the user set them.
        shading.light = "MATCAP"
        shading.studio_light = light
        for name, value in _PNG_OUTPUT:
            if hasattr(output, name):
                setattr(output, name, value)
        scene.render.filepath = path
        bpy.ops.render.render(write_still=True, scene=scene.name)
    finally:
        engine, light_before, studio_light, filepath = saved
        scene.render.engine = engine
        scene.render.filepath = filepath
        for name, value in saved_output:
            setattr(output, name, value)
        shading.light = light_before
        if light_before == "MATCAP":
            shading.studio_light = studio_light


def _workbench_render(scene, result):
    """`scene` rendered through Workbench with the bake `result` as a temporary matcap, into a
    packed Image. The matcap is written into a folder of the system's temporary folder and
    loaded in place (as Live's are); its studio light, its file and the render's file are
    removed when the render is done or has failed. The user's installed matcap is not
    touched. Raises what `native_errors.NATIVE_ERRORS` lists."""
    folder = tempfile.mkdtemp(prefix="matcap-preview-")
    try:
        light = naming.live_file_name(_PREVIEW_RUN, next(_preview_numbers))
        matcap = os.path.join(folder, light)
        result.save(matcap, "exr2")
        if bpy.context.preferences.studio_lights.load(matcap, "MATCAP") is None:
            raise OSError(f"{light}: Blender did not accept the temporary matcap file")
        path = os.path.join(folder, "preview.png")
        try:
            _render_with_matcap(scene, light, path)
        finally:
            studio.remove_lights([light])
        image = bpy.data.images.load(path)
        # Packed, it needs its file no more.
        image.pack()
        return image
    finally:
        shutil.rmtree(folder, ignore_errors=True)


class MATCAP_OT_preview_render(operators._ModalWork, operators._SceneOperator, bpy.types.Operator):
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

    def invoke(self, context, event):
        return self.start_scene_bake(context) if operators.in_a_window(context) else self.execute(context)

    def execute(self, context):
        try:
            result = bake_service.bake_scene(context.scene)
        except NATIVE_ERRORS as error:
            self.report({"ERROR"}, message(error))
            return {"CANCELLED"}
        return self.finish(context, result)

    def finish(self, context, result):
        """Draw the scene with `result`, the bake of its recipe as it is now."""
        scene = context.scene
        settings = bake_service.settings_of(scene)
        if self.native:
            return self._native(context, scene, settings, result)
        try:
            image = _workbench_render(scene, result)
        except (*NATIVE_OR_FILE_ERRORS, RuntimeError) as error:  # RuntimeError: Blender's render refused
            self.report({"ERROR"}, f"Preview Render failed: {message(error)}")
            return {"CANCELLED"}
        name = f"{settings.name} preview render"
        old = bpy.data.images.get(name)
        if old is not None:
            bpy.data.images.remove(old)
        image.name = name
        _show_in_image_editors(context, image)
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
        _show_in_image_editors(context, image)
        self.report({"INFO"}, f"Drew {image.name} natively")
        return {"FINISHED"}


def viewing_rotation(context):
    """The world-to-view rotation (3×3) that Use Scene Lights and From World see the scene
    with: the 3D view they run in (from its sidebar: the view's own region), else the scene's
    active camera; None with neither."""
    region = getattr(context, "region_data", None) or getattr(getattr(context, "space_data", None), "region_3d", None)
    if region is not None:
        return region.view_matrix.to_3x3()
    if context.scene.camera is not None:
        return context.scene.camera.matrix_world.to_quaternion().to_matrix().transposed()
    return None


def rendered_objects(view_layer) -> list:
    """The objects `view_layer` renders: in a collection it does not exclude, none of whose
    collections up to the scene's is hidden from renders, and not hidden from renders
    themselves."""
    found, seen = [], set()
    pending = [view_layer.layer_collection]
    while pending:
        layer = pending.pop()
        if layer.exclude or layer.collection.hide_render:
            continue
        for obj in layer.collection.objects:
            if not obj.hide_render and obj.name_full not in seen:
                seen.add(obj.name_full)
                found.append(obj)
        pending.extend(layer.children)
    return found


def world_matrix(obj, evaluated: set):
    """`obj`'s world matrix. The viewport's depsgraph (`evaluated`: the objects it holds)
    updates `matrix_world` only of what the viewport shows, so one hidden there but rendered
    is placed from its own and its parents' transforms (constraints and drivers aside)."""
    if obj in evaluated:
        return obj.matrix_world
    if obj.parent is None:
        return obj.matrix_basis
    return world_matrix(obj.parent, evaluated) @ obj.matrix_parent_inverse @ obj.matrix_basis


def scene_light(obj, evaluated: set) -> scene_lights.SceneLight:
    """What changes `obj`'s light output, read from its object and data (`exposure`,
    `temperature` and `normalize` exist from Blender 4.5 on)."""
    light = obj.data
    uses_temperature = getattr(light, "use_temperature", False)
    return scene_lights.SceneLight(
        name=obj.name,
        kind=light.type,
        matrix=np.array(world_matrix(obj, evaluated)),
        color=tuple(light.color),
        energy=light.energy,
        exposure=getattr(light, "exposure", 0.0),
        temperature=light.temperature if uses_temperature else None,
        normalize=getattr(light, "normalize", True),
        radius=getattr(light, "shadow_soft_size", 0.0),
        angle=getattr(light, "angle", 0.0),
        spot_size=getattr(light, "spot_size", np.pi),
        spot_blend=getattr(light, "spot_blend", 0.0),
        shape=getattr(light, "shape", "SQUARE"),
        size=getattr(light, "size", 0.0),
        size_y=getattr(light, "size_y", 0.0),
        spread=getattr(light, "spread", np.pi),
    )


class MATCAP_OT_use_scene_lights(operators._SceneOperator, bpy.types.Operator):
    """Replace the recipe's lights with the lights the scene renders, seen from this 3D view (or the active camera), in units that match Cycles"""

    bl_idname = "matcap.use_scene_lights"
    bl_label = "Use Scene Lights"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        scene = context.scene
        view = viewing_rotation(context)
        if view is None:
            self.report({"ERROR"}, "Needs a 3D view or an active camera to see the lights from")
            return {"CANCELLED"}
        target = context.active_object if context.active_object and context.active_object.type == "MESH" else None
        centre = target.matrix_world.translation if target else scene.cursor.location
        radius = max(max(target.dimensions) / 2.0, 1e-6) if target else 1.0
        rendered = [o for o in rendered_objects(context.view_layer) if o.type == "LIGHT"]
        evaluated = {o.original for o in context.evaluated_depsgraph_get().objects}
        lights = [scene_light(o, evaluated) for o in rendered]
        converted = scene_lights.view_lights(lights, np.array(view), np.array(centre), radius)
        not_rendered = [f"{o.data.type.title()} '{o.name}' (not rendered)" for o in scene.objects
                        if o.type == "LIGHT" and o not in rendered]
        skipped = converted.skipped + not_rendered
        skipped = f"; skipped {', '.join(skipped)}" if skipped else ""
        if not converted.lights:
            self.report({"ERROR"}, f"The scene renders no light that reaches the sphere{skipped}")
            return {"CANCELLED"}
        try:
            # The recipe's own bounds (at most 16 lights: an area light makes four).
            matcap_native.normalize_recipe({"lights": converted.lights})
        except matcap_native.RecipeError as error:
            self.report({"ERROR"}, f"The scene's lights cannot be used: {message(error)}")
            return {"CANCELLED"}
        settings = bake_service.settings_of(scene)
        settings.lights.clear()
        recipe_convert.add_lights(settings, converted.lights)
        changes.notify()
        self.report({"INFO"}, f"Using {len(converted.used)} scene light(s): {', '.join(converted.used)}{skipped}")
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
        (name, os.path.splitext(name)[0].title(), f"Blender's bundled world HDRI {name}") for name in matcap_native.world_names()
    ]
    return _world_items_kept


class MATCAP_OT_from_world(operators._SceneOperator, bpy.types.Operator):
    """Light the matcap with the scene world's HDRI or one of Blender's bundled world HDRIs, as this 3D view (or the active camera) sees it"""

    bl_idname = "matcap.from_world"
    bl_label = "From World"
    bl_options = {"REGISTER", "UNDO"}

    source: bpy.props.EnumProperty(name="World", description="Where the HDRI comes from", items=_world_items)

    def execute(self, context):
        settings = bake_service.settings_of(context.scene)
        # As Use Scene Lights sees the scene; with neither a 3D view nor a camera, the front view.
        view = viewing_rotation(context)
        view_to_world = view.transposed() if view is not None else FRONT_VIEW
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
                self.report({"ERROR"}, f"The world's image cannot be used: {message(e)}")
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
