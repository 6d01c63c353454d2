"""From World: the matcap lit by the scene world's HDRI or one of Blender's bundled ones."""

import os

import bpy
import matcap_native
from mathutils import Matrix

from ..blender import bake_service, changes
from ..blender.scene_lights import viewing_rotation
from ..blender.worlds import FRONT_VIEW, environment_rotation, world_environment
from ..core.native_errors import NATIVE_ERRORS, message
from .base import SceneOperator

_world_items_kept = []


def _world_items(_self, _context):
    # Blender reads the strings after this returns: they are kept here.
    _world_items_kept[:] = [("SCENE", "Scene World", "The scene world's Environment Texture, turned by its Mapping node")] + [
        (name, os.path.splitext(name)[0].title(), f"Blender's bundled world HDRI {name}") for name in matcap_native.world_names()
    ]
    return _world_items_kept


class MATCAP_OT_from_world(SceneOperator, bpy.types.Operator):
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


classes = (MATCAP_OT_from_world,)
