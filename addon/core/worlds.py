"""Blender's bundled studio-light world HDRIs, which a recipe's environment may name
(``"world": "forest.exr"``) so that a recipe or preset works on any install, and the step
that gives the native layer the file instead. Blender's folder of them is asked of Blender
(`blender.worlds.folder`) and given to these as `world_folder`."""

import os

import matcap_native

EXTENSIONS = (".exr", ".hdr")


def names(world_folder: str) -> list[str]:
    """The world HDRIs' file names in `world_folder`, sorted; none where it cannot be read."""
    try:
        entries = os.listdir(world_folder)
    except OSError:
        return []
    return sorted(n for n in entries if n.lower().endswith(EXTENSIONS))


def resolve(recipe: dict, world_folder: str) -> dict:
    """`recipe` with an environment that names a bundled world given that world's file as its
    image; other recipes as they are. Raises ValueError naming `environment.world` for a
    world Blender does not have."""
    environment = recipe.get("environment")
    if not environment or environment.get("world") is None:
        return recipe
    name = environment["world"]
    # Names are matched whatever their case ("Forest.exr"), as on a file system that ignores it.
    found = [n for n in names(world_folder) if n.lower() == str(name).lower()]
    if not found:
        bundled = ", ".join(names(world_folder)) or "none"
        raise matcap_native.RecipeError(f"environment.world: Blender has no studio-light world HDRI {name!r} (it has {bundled})")
    image = {key: value for key, value in environment.items() if key != "world"}
    return {**recipe, "environment": {**image, "image": os.path.join(world_folder, found[0])}}
