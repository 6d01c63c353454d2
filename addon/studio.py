"""Baked matcaps as Blender studio lights: install, select, remove (needs bpy).

Blender facts this relies on (docs/blender.md): a studio light is named after its file; a
file copied into the user ``studiolights/matcap`` folder persists (it is rescanned at start-up
and by ``refresh()``); ``StudioLight`` objects dangle after ``remove()``/``refresh()``, so
lights are looked up by name every time.
"""

import os

import bpy

from . import naming

# The highest version issued per slug in this session: a removed name stays in Blender's
# texture cache, so it must never be reused before a restart.
_issued: dict[str, int] = {}


def user_matcap_dir() -> str:
    return bpy.utils.user_resource("DATAFILES", path=os.path.join("studiolights", "matcap"), create=True)


def matcap_names() -> list[str]:
    return [light.name for light in bpy.context.preferences.studio_lights if light.type == "MATCAP"]


def find(name: str):
    for light in bpy.context.preferences.studio_lights:
        if light.type == "MATCAP" and light.name == name:
            return light
    return None


def install(result, display_name: str, scene) -> str:
    """Save a bake as a two-pass EXR under a new versioned name in the user folder, load it,
    show it in `scene` and every 3D viewport, and remove the older versions (other scenes
    that showed one switch to the new one). Returns the studio light's name."""
    folder = user_matcap_dir()
    slug = naming.slug(display_name)
    name = naming.next_file_name(slug, [*matcap_names(), *os.listdir(folder)], _issued.get(slug, 0))
    path = os.path.join(folder, name)
    result.save(path, "exr2")
    _issued[slug] = naming.parse(name)[1]
    if bpy.context.preferences.studio_lights.load(path, "MATCAP") is None:
        os.remove(path)
        raise OSError(f"{path}: Blender did not accept the matcap file")
    older = set(naming.versions_of(slug, matcap_names())) - {name}
    scenes = [s for s in bpy.data.scenes if s == scene or _shows(s.display.shading, older)]
    select(name, scenes)
    remove_versions(slug, keep=name)
    return name


def _shows(shading, names) -> bool:
    return shading.light == "MATCAP" and shading.studio_light in names


def select(name: str, scenes) -> None:
    """Show matcap `name` in the render shading of `scenes` and in every 3D viewport.
    (Select before removing the light a view shows: reading a missing one writes Blender's
    fallback back.)"""
    targets = [scene.display.shading for scene in scenes]
    for screen in bpy.data.screens:
        for area in screen.areas:
            targets += [space.shading for space in area.spaces if space.type == "VIEW_3D"]
    for shading in targets:
        if getattr(shading, "type", "SOLID") != "SOLID":
            shading.type = "SOLID"
        # studio_light only accepts a matcap name while the light mode is MATCAP.
        shading.light = "MATCAP"
        shading.studio_light = name


def remove_versions(slug: str, keep: str | None = None) -> list[str]:
    """Remove every installed version of matcap `slug` but `keep`: the studio light and its
    file in the user folder. Returns the removed names."""
    folder = user_matcap_dir()
    removed = []
    for name in naming.versions_of(slug, set(matcap_names()) | set(os.listdir(folder))):
        if name == keep:
            continue
        while (light := find(name)) is not None:
            bpy.context.preferences.studio_lights.remove(light)
        path = os.path.join(folder, name)
        if os.path.isfile(path):
            os.remove(path)
        removed.append(name)
    return removed
