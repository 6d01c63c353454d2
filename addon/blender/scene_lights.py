"""The lights a scene renders, read from Blender for `core.scene_lights`, and the view Use Scene
Lights and From World see the scene from."""

import numpy as np

from ..core import scene_lights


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
