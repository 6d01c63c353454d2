"""Worlds as Blender holds them: the folder of its bundled studio-light world HDRIs, which a
recipe's environment may name (``"world": "forest.exr"``) so that a recipe or preset works
on any install (the add-on gives the folder to the native layer as it starts,
`matcap_native.set_worlds_folder`, which finds the names there), and a scene World's
Environment Texture with the rotation that shows it as a view sees it."""

import os

import bpy
from mathutils import Euler, Matrix


def folder() -> str:
    """Blender's folder of studio-light world HDRIs ("" where it has none)."""
    return bpy.utils.system_resource("DATAFILES", path=os.path.join("studiolights", "world")) or ""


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
