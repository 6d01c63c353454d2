"""Blender Sun and Point lights as the recipe's view-space lights (no bpy; mathutils only).

The recipe's view space has the viewer on +z at infinity and the unit sphere at the origin.
A scene is seen from a view (the active camera or 3D view) whose rotation takes world
directions to view directions, and the matcap's sphere stands for `centre` with `radius`:
point lights are placed relative to it in units of that radius."""

import math

from mathutils import Matrix, Vector


def view_lights(lights, view_rotation: Matrix, centre: Vector, radius: float) -> list[dict]:
    """`lights`: (type, matrix_world, color, power) with type 'SUN' or 'POINT' (power: a
    sun's strength in W/m², a point light's energy in W). Returns recipe lights.
    A point light's intensity is its irradiance at the sphere's centre, energy / (4π d²)."""
    out = []
    for kind, matrix, color, power in lights:
        if kind == "SUN":
            # A sun shines along its local −Z: towards the light is +Z.
            towards = view_rotation @ (matrix.to_3x3() @ Vector((0.0, 0.0, 1.0)))
            if towards.length == 0.0:
                continue
            out.append({"type": "directional", "direction": list(towards.normalized()),
                        "color": list(color), "intensity": max(float(power), 0.0)})
        elif kind == "POINT":
            offset = matrix.translation - centre
            distance = max(offset.length, 1e-6)
            position = view_rotation @ (offset / radius)
            out.append({"type": "point", "position": list(position), "color": list(color),
                        "intensity": max(float(power), 0.0) / (4.0 * math.pi * distance * distance)})
    return out
