"""MatCap Creator: make your own matcaps (paint a texture, light a sphere, bake) and use them
as Blender studio lights.

The add-on's packages (docs/architecture.md): `core` (logic without bpy), `blender` (the bpy
glue), `operators`, `ui` (panels, menus, lists), `cli` (the batch command) and `presets`
(the shipped preset files, data only)."""

import bpy
import matcap_native

from . import blender, operators, ui
from .blender import changes, live, preferences, presets, preview, properties, session, worlds
from .cli import batch

classes = (*blender.classes, *operators.classes, *ui.classes)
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
