"""The add-on's glue to Blender (bpy): the scene's and the preferences' properties, change
tracking and session handlers, studio lights, meshes handed to the native layer, the bake
service, the sidebar preview, Live and the view transform. `classes`: the property groups
and preferences to register, in order."""

from . import preferences, properties

classes = (*preferences.classes, *properties.classes)
