"""The operators, one module per family, each with its `classes`; those they share are in
`base`. `classes` here registers them all, in order."""

from . import bake, lists, live, paint_tool, place_light, presets, recipe_files, removal, render, scene_lights, worlds

classes = (
    *bake.classes,
    *recipe_files.classes,
    *removal.classes,
    *live.classes,
    *render.classes,
    *paint_tool.classes,
    *scene_lights.classes,
    *worlds.classes,
    *place_light.classes,
    *presets.classes,
    *lists.classes,
)
