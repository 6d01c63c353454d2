"""Preview Render's Workbench render: the scene drawn by Blender's Workbench with a bake as a
temporary matcap, the user's installed matcap untouched."""

import itertools
import os
import shutil
import tempfile

import bpy

from ..core import naming
from . import studio

# Preview Render's temporary matcaps are named as the live viewport's are, numbered in a run
# of their own: Blender caches a matcap's image by name, so each render's name is new.
_RENDER_RUN = naming.new_owner()
_render_numbers = itertools.count(1)


# The output settings a Preview Render writes its PNG with, in the order they are set and put
# back: Blender 5.0's media type before the formats it offers, a format before its depths.
_PNG_OUTPUT = (("media_type", "IMAGE"), ("file_format", "PNG"))
_OUTPUT_SAVED = ("media_type", "file_format", "color_mode", "color_depth")


def render_with_matcap(scene, light: str, path: str) -> None:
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


def workbench_render(scene, result):
    """`scene` rendered through Workbench with the bake `result` as a temporary matcap, into a
    packed Image. The matcap is written into a folder of the system's temporary folder and
    loaded in place (as Live's are); its studio light, its file and the render's file are
    removed when the render is done or has failed. The user's installed matcap is not
    touched. Raises what `native_errors.NATIVE_ERRORS` lists."""
    folder = tempfile.mkdtemp(prefix="matcap-preview-")
    try:
        light = naming.live_file_name(_RENDER_RUN, next(_render_numbers))
        matcap = os.path.join(folder, light)
        result.save(matcap, "exr2")
        if bpy.context.preferences.studio_lights.load(matcap, "MATCAP") is None:
            raise OSError(f"{light}: Blender did not accept the temporary matcap file")
        path = os.path.join(folder, "preview.png")
        try:
            render_with_matcap(scene, light, path)
        finally:
            studio.remove_lights([light])
        image = bpy.data.images.load(path)
        # Packed, it needs its file no more.
        image.pack()
        return image
    finally:
        shutil.rmtree(folder, ignore_errors=True)
