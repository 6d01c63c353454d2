"""MatCap Creator: make your own matcaps (paint a texture, light a sphere, bake) and use them
as Blender studio lights."""

import bpy

from . import lists, operators, properties, ui

classes = (*properties.classes, *operators.classes, *lists.classes, *ui.classes)


def register():
    for cls in classes:
        bpy.utils.register_class(cls)
    properties.attach()


def unregister():
    properties.detach()
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
