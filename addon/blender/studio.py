"""Baked matcaps as Blender studio lights: install, select, remove, and which are whose (needs
bpy).

Blender facts this relies on (docs/blender.md): a studio light is named after its file; a
file copied into the user ``studiolights/matcap`` folder persists (it is rescanned at start-up
and by ``refresh()``); ``StudioLight`` objects dangle after ``remove()``/``refresh()``, so
lights are looked up by name every time; reading a shading's ``studio_light`` while that light
is missing gives (and writes back) Blender's fallback.

Ownership (core/naming.py): each scene's matcaps carry its owner id, issued at its first bake and
stored in the scene with the file it was issued for. Clean-up touches only the owner's
versions, and never one that an open scene, a 3D view or this file at its last save points
at. After undo, redo or loading a file, a scene whose matcap is gone points at the newest of
its owner's versions that exists: the newer bake is kept, never resurrected from a deleted
file (docs/blender.md).
"""

import json
import os

import bpy

from ..core import naming

# This process: an unsaved file's owner id is valid only in the session that issued it.
SESSION = naming.new_owner()
# The highest version issued per owner in this session: a removed name stays in Blender's
# texture cache, so it must never be reused before a restart.
_issued: dict[str, int] = {}
# The owner fields issued per scene (by session_uid) in this session, to put back when undo
# takes them away: otherwise the undone scene would issue a second id and orphan the first.
_owners: dict[int, tuple[str, str, str]] = {}


def user_matcap_dir() -> str:
    return bpy.utils.user_resource("DATAFILES", path=os.path.join("studiolights", "matcap"), create=True)


def matcap_names() -> list[str]:
    return [light.name for light in bpy.context.preferences.studio_lights if light.type == "MATCAP"]


def find(name: str):
    for light in bpy.context.preferences.studio_lights:
        if light.type == "MATCAP" and light.name == name:
            return light
    return None


def fallback_matcap() -> str:
    """The matcap Blender shows (and writes back) where one is missing: the first in
    case-insensitive name order."""
    return min(matcap_names(), key=str.lower, default="")


def is_installed(name: str) -> bool:
    """Whether matcap `name` is a studio light whose file still exists."""
    light = find(name)
    return light is not None and os.path.isfile(light.path)


def _all_names() -> set[str]:
    """Every installed matcap's name: the studio lights and the user folder's files."""
    return set(matcap_names()) | set(os.listdir(user_matcap_dir()))


def _new_owner() -> str:
    """An owner id no installed matcap carries yet."""
    taken = {parsed.owner for name in _all_names()
             if (parsed := naming.parse(name)) is not None}
    while (owner := naming.new_owner()) in taken:
        pass
    return owner


def _issue(scene, owner_id: str) -> str:
    owner = scene.matcap_creator.owner
    owner.id, owner.file, owner.session = owner_id, bpy.data.filepath, SESSION
    _owners[scene.session_uid] = (owner.id, owner.file, owner.session)
    return owner_id


def owner_of(scene, create: bool = False) -> str | None:
    """The scene's owner id, or None when it has none of its own yet (never baked, or a copy:
    naming.owns); with `create`, a new one is issued and recorded instead, also for a scene
    that shares its id with another (Scene > Full Copy): the copy and the original part
    there, each keeping what the other still points at."""
    owner = scene.matcap_creator.owner
    owned = naming.owns(owner.id, owner.file, owner.session, bpy.data.filepath, SESSION)
    if not create:
        return owner.id if owned else None
    shared = any(other != scene and other.matcap_creator.owner.id == owner.id for other in bpy.data.scenes)
    if owned and not shared:
        return owner.id
    if not owned:
        owner.lineages = ""
    return _issue(scene, _new_owner())


def owners_of(scene) -> set[str]:
    """Every owner id of the scene's matcaps: the current one and those it had for other
    presets (none without an owner of its own)."""
    current = owner_of(scene)
    if current is None:
        return set()
    return {current, *json.loads(scene.matcap_creator.owner.lineages or "{}").values()}


def start_matcap_for_preset(scene, preset: str) -> None:
    """Make the scene's next bakes the matcap of `preset`: the one it had for that preset, else
    a new one (a new owner id). The matcap it had keeps its versions and stays the scene's,
    recorded under its name, so baking presets one after another keeps one matcap per preset
    and Remove Old Versions still finds them all; renaming, by contrast, keeps the owner."""
    settings = scene.matcap_creator
    current = owner_of(scene)
    lineages = json.loads(settings.owner.lineages or "{}") if current is not None else {}
    if current is not None:
        lineages.setdefault(settings.name, current)
    _issue(scene, lineages.get(preset) or _new_owner())
    lineages[preset] = settings.owner.id
    settings.owner.lineages = json.dumps(lineages)


def view_shadings():
    for screen in bpy.data.screens:
        for area in screen.areas:
            yield from (space.shading for space in area.spaces if space.type == "VIEW_3D")


def shown(shading) -> str:
    """The matcap a 3D view's or a scene's render shading shows, or '' (another lighting, or
    Material Preview or Rendered mode, whose studio_light is a world's)."""
    return shading.studio_light if (shading.type, shading.light) == ("SOLID", "MATCAP") else ""


def referenced_names(at_last_save: bool = True, besides=None) -> set[str]:
    """Every matcap an open scene (but `besides`) or a 3D view points at, and, with
    `at_last_save`, what this file pointed at when it was last saved."""
    names = {shown(shading) for shading in view_shadings()} if besides is None else set()
    for scene in bpy.data.scenes:
        if scene == besides:
            continue
        settings = scene.matcap_creator
        names |= {settings.installed_name, shown(scene.display.shading)}
        if at_last_save:
            names |= set(json.loads(settings.owner.saved_names or "[]"))
    return names - {""}


def new_file(display_name: str, owner: str) -> str:
    """The path of the next version of `owner`'s matcap in the user folder, for a bake to be
    written into and then `install_file`d; its version is taken (a later one is never issued
    the same, even where this one is never written)."""
    name = naming.next_file_name(naming.slug(display_name), owner, _all_names(), _issued.get(owner, 0))
    _issued[owner] = naming.parse(name).version
    return os.path.join(user_matcap_dir(), name)


def install_file(path: str, owner: str, scene=None) -> str:
    """Load the matcap file `path` (a `new_file` of `owner`'s, written) as a studio light.
    With `scene`: record it as the scene's matcap, show it there, in the 3D views that show a
    matcap (or the active view) and in other scenes that showed an older version, then remove
    the owner's older versions that nothing points at. Returns its name."""
    name = os.path.basename(path)
    if bpy.context.preferences.studio_lights.load(path, "MATCAP") is None:
        os.remove(path)
        raise OSError(f"{name}: Blender did not accept the matcap file")
    if scene is not None:
        older = set(naming.versions_of(owner, matcap_names())) - {name}
        select(name, [s for s in bpy.data.scenes if s == scene or shown(s.display.shading) in older])
        scene.matcap_creator.installed_name = name
    remove_versions(owner, keep={name})
    return name


def install(result, display_name: str, owner: str, scene=None) -> str:
    """Save the BakeResult `result` as a two-pass EXR under a new versioned name of `owner`
    in the user folder and load it (`install_file`). Returns the name."""
    path = new_file(display_name, owner)
    result.save(path, "exr2")
    return install_file(path, owner, scene)


def _active_view_shading():
    """The shading of the 3D view the user works in: the context's, else the largest in the
    active (or first) window's screen."""
    space = bpy.context.space_data
    if space is not None and space.type == "VIEW_3D":
        return space.shading
    windows = [bpy.context.window] if bpy.context.window else list(bpy.context.window_manager.windows)
    for window in windows:
        areas = sorted((a for a in window.screen.areas if a.type == "VIEW_3D"), key=lambda a: -a.width * a.height)
        if areas:
            return areas[0].spaces.active.shading
    return None


def matcap_views() -> list:
    """The shadings of the 3D views a new matcap is shown in: those in Solid mode that show a
    matcap already, or, when none does, the active view's if it is in Solid mode. A view in
    Material Preview or Rendered mode is never switched, nor one that shows the live
    viewport's matcap (Live puts the newest bake there when it is turned off)."""
    solid = [s for s in view_shadings() if s.type == "SOLID"]
    views = [s for s in solid if s.light == "MATCAP"]
    if not views:
        active = _active_view_shading()
        views = [active] if active is not None and active.type == "SOLID" else []
    return [s for s in views if not naming.is_live(shown(s))]


def show(shading, name: str) -> None:
    """Show matcap `name` in a 3D view's or a scene's render shading."""
    if shading.type != "SOLID":
        shading.type = "SOLID"
    # studio_light only accepts a matcap name while the light mode is MATCAP.
    shading.light = "MATCAP"
    shading.studio_light = name


def select(name: str, scenes) -> None:
    """Show matcap `name` in the render shading of `scenes` and in the `matcap_views`.
    (Select before removing the light a view shows: reading a missing one writes Blender's
    fallback back.)"""
    for shading in [scene.display.shading for scene in scenes] + matcap_views():
        show(shading, name)


def redraw_3d_views() -> None:
    """Redraw the 3D views (their sidebar shows the preview and messages)."""
    for window in bpy.context.window_manager.windows:
        for area in window.screen.areas:
            if area.type == "VIEW_3D":
                area.tag_redraw()


def remove_lights(names) -> None:
    """Remove the studio lights of these names (their files stay)."""
    for name in names:
        while (light := find(name)) is not None:
            bpy.context.preferences.studio_lights.remove(light)


def remove_names(names) -> None:
    """Remove installed matcaps: each one's studio light and file in the user folder."""
    folder = user_matcap_dir()
    for name in names:
        remove_lights([name])
        path = os.path.join(folder, name)
        if os.path.isfile(path):
            os.remove(path)


def remove_versions(owner: str, keep=()) -> list[str]:
    """Remove `owner`'s installed versions but `keep` and those something points at (see
    `referenced_names`). Returns the removed names."""
    removed = naming.removable(owner, _all_names(), keep, referenced_names())
    remove_names(removed)
    return removed


def removable_versions(scene) -> list[str]:
    """What Remove Old Versions removes for `scene`: of each of its matcaps (owners_of), the
    versions before the newest, but the installed one and any something points at."""
    names, protected = _all_names(), referenced_names()
    removable = []
    for owner in owners_of(scene):
        newest = naming.versions_of(owner, names)[-1:]
        removable += naming.removable(owner, names, {scene.matcap_creator.installed_name, *newest}, protected)
    return sorted(removable)


def removable_matcap(scene) -> list[str]:
    """What Remove deletes for `scene`: every version of its installed matcap, but those
    another scene points at (empty when the matcap is not the scene's own)."""
    parsed = naming.parse(scene.matcap_creator.installed_name)
    if parsed is None or parsed.owner not in owners_of(scene):
        return []
    return naming.removable(parsed.owner, _all_names(), (), referenced_names(besides=scene))


def reconcile(after_undo: bool) -> None:
    """Make scenes, views and files agree again after undo or redo (`after_undo`) or loading
    a file: put back an owner id that undo took away; point a scene whose matcap is gone at
    the newest of its owner's versions that exists, and after undo also a scene whose matcap
    an undone bake replaced (the newer one is kept); with it the render shading and the 3D
    views that showed the old or missing one. A scene whose matcap is gone with every version
    of it (undo after Remove, a cleaned studio-light folder) keeps its name, which the panel
    shows as missing until Bake & Apply makes it again, and what showed it shows Blender's
    fallback."""
    installed = [n for n in matcap_names() if is_installed(n)]
    fallback = fallback_matcap()
    for scene in bpy.data.scenes:
        settings = scene.matcap_creator
        issued = _owners.get(scene.session_uid)
        if after_undo and issued is not None and not settings.owner.id and issued[1] == bpy.data.filepath:
            settings.owner.id, settings.owner.file, settings.owner.session = issued
        recorded = settings.installed_name
        owner = owner_of(scene)
        versions = naming.versions_of(owner, installed) if owner else []
        newest = versions[-1] if versions else ""
        parsed = naming.parse(recorded)
        replaced = (after_undo and newest and (parsed is None or parsed.owner == owner)
                    and (not recorded or parsed.version < naming.parse(newest).version))
        if recorded in installed and not replaced:
            continue
        if not recorded and not replaced:
            continue
        shown = newest or fallback
        if newest:
            settings.installed_name = newest
        # A shading that showed a missing light reads as Blender's fallback.
        for shading in [scene.display.shading, *view_shadings()]:
            if shading.light == "MATCAP" and shading.studio_light in (recorded, fallback) and shown:
                shading.studio_light = shown


# Scenes whose unsaved owner id the save under way adopted for its file (record_save), to
# give back if the save turns out to be a copy (after_save).
_adopted: list = []


def record_save(filepath: str) -> None:
    """Before a save: record what the file points at (never removed while it may be
    reopened), and let a file's first save keep the owner id it had unsaved."""
    names = json.dumps(sorted(referenced_names(at_last_save=False)))
    _adopted.clear()
    for scene in bpy.data.scenes:
        owner = scene.matcap_creator.owner
        if filepath and owner.id and not owner.file and owner.session == SESSION:
            owner.file = filepath
            _adopted.append(scene)
        owner.saved_names = names


def after_save(filepath: str) -> None:
    """After a save: a copy (File > Save Copy) leaves the open, still unsaved file its owner."""
    for scene in _adopted:
        owner = scene.matcap_creator.owner
        if bpy.data.filepath != filepath:
            owner.file = ""
        _owners[scene.session_uid] = (owner.id, owner.file, owner.session)
    _adopted.clear()
