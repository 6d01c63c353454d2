"""Where Blender keeps its bundled studio-light world HDRIs, which a recipe's environment
may name (``"world": "forest.exr"``) so that a recipe or preset works on any install: the
add-on gives the folder to the native layer as it starts (`matcap_native.set_worlds_folder`),
which finds the names there."""

import os

import bpy


def folder() -> str:
    """Blender's folder of studio-light world HDRIs ("" where it has none)."""
    return bpy.utils.system_resource("DATAFILES", path=os.path.join("studiolights", "world")) or ""
