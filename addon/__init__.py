"""MatCap Creator: make your own matcaps (paint a texture, light a sphere, bake) and use them
as Blender studio lights."""

import bpy
import matcap_native

from . import (
    batch,
    changes,
    lists,
    live,
    operators,
    paint_tool,
    place_light,
    preferences,
    presets,
    preview,
    properties,
    scene_tools,
    session,
    ui,
    worlds,
)

classes = (
    *preferences.classes,
    *properties.classes,
    *operators.classes,
    *live.classes,
    *scene_tools.classes,
    *paint_tool.classes,
    *place_light.classes,
    *presets.classes,
    *lists.classes,
    *ui.classes,
)
_command = None


def register():
    global _command
    for cls in classes:
        bpy.utils.register_class(cls)
    # Recipes name Blender's bundled worlds: the native bakes find them in its folder.
    matcap_native.set_worlds_folder(worlds.folder())
    properties.attach()
    changes.register()
    preview.register()
    presets.register()
    live.register()
    session.register()
    preferences.warm_up()
    _command = bpy.utils.register_cli_command("matcap_creator", batch.execute)


def unregister():
    global _command
    bpy.utils.unregister_cli_command(_command)
    _command = None
    session.unregister()
    live.unregister()
    presets.unregister()
    preview.unregister()
    changes.unregister()
    properties.detach()
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
