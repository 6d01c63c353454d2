"""Use Scene Lights: the recipe's lights replaced by the lights the scene renders."""

import bpy
import matcap_native
import numpy as np

from ..blender import bake_service, changes
from ..blender.scene_lights import rendered_objects, scene_light, viewing_rotation
from ..core import recipe_convert, scene_lights
from ..core.native_errors import message
from .base import SceneOperator


class MATCAP_OT_use_scene_lights(SceneOperator, bpy.types.Operator):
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


classes = (MATCAP_OT_use_scene_lights,)
