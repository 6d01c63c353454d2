"""Studio-light registration: persistence, versions, selection, register/unregister."""

import os
import types

import addon_utils
import bpy
import matcap_native
import pytest
from blender_dev import ADDON_MODULE, raise_error


def matcap_names():
    return [light.name for light in bpy.context.preferences.studio_lights if light.type == "MATCAP"]


def test_bake_and_apply_installs_a_persistent_selected_matcap(scene, user_matcaps):
    scene.matcap_creator.name = "Persist Me"
    assert bpy.ops.matcap.bake_and_apply() == {"FINISHED"}
    name = scene.matcap_creator.installed_name
    assert name.startswith("mcc_persist_me_v") and name.endswith(".exr")
    assert (user_matcaps / name).is_file()
    assert scene.display.shading.light == "MATCAP"
    assert scene.display.shading.studio_light == name
    views = [s for screen in bpy.data.screens for a in screen.areas for s in a.spaces if s.type == "VIEW_3D"]
    assert views, "the home file has 3D views"
    for view in views:
        assert (view.shading.type, view.shading.light, view.shading.studio_light) == ("SOLID", "MATCAP", name)
    bpy.context.preferences.studio_lights.refresh()
    assert matcap_names().count(name) == 1, "survives refresh(), once"


def test_rebake_makes_a_new_version_and_removes_the_old(scene, user_matcaps, addon):
    scene.matcap_creator.name = "versions"
    bpy.ops.matcap.bake_and_apply()
    first = scene.matcap_creator.installed_name
    scene.matcap_creator.material.shininess = 5
    bpy.ops.matcap.bake_and_apply()
    second = scene.matcap_creator.installed_name
    assert addon.naming.parse(second)[1] == addon.naming.parse(first)[1] + 1
    assert first not in matcap_names() and not (user_matcaps / first).exists()
    assert matcap_names().count(second) == 1
    assert scene.display.shading.studio_light == second
    bpy.context.preferences.studio_lights.refresh()
    assert addon.naming.versions_of("versions", matcap_names()) == [second]


def test_a_removed_version_number_is_not_reused_in_the_session(scene, addon):
    scene.matcap_creator.name = "reuse"
    bpy.ops.matcap.bake_and_apply()
    first = scene.matcap_creator.installed_name
    addon.studio.remove_versions("reuse")
    assert "reuse" not in " ".join(matcap_names())
    bpy.ops.matcap.bake_and_apply()
    assert scene.matcap_creator.installed_name != first


def test_other_scenes_showing_an_old_version_follow_the_new_one(scene):
    scene.matcap_creator.name = "shared"
    bpy.ops.matcap.bake_and_apply()
    other = bpy.data.scenes.new("other")
    other.display.shading.light = "MATCAP"
    other.display.shading.studio_light = scene.matcap_creator.installed_name
    bpy.ops.matcap.bake_and_apply()
    assert other.display.shading.studio_light == scene.matcap_creator.installed_name


def test_bad_recipe_is_reported_and_registers_nothing(scene, user_matcaps, tmp_path, addon):
    before_files = sorted(p.name for p in user_matcaps.iterdir())
    before_lights = matcap_names()
    addon.operators.settings_of(scene).lights[0].direction = (0.0, 0.0, 0.0)
    # In background mode an operator's error report is raised as RuntimeError.
    with pytest.raises(RuntimeError, match=r"lights\[0\]\.direction: must be non-zero"):
        bpy.ops.matcap.bake_and_apply()
    broken = tmp_path / "broken.png"
    broken.write_bytes(b"\x89PNG\r\n\x1a\nbroken")
    scene.matcap_creator.lights[0].direction = (0.0, 0.0, 1.0)
    scene.matcap_creator.texture_source = "FILE"
    scene.matcap_creator.image_path = str(broken)
    with pytest.raises(RuntimeError, match="broken.png: not a readable texture"):
        bpy.ops.matcap.bake_and_apply()
    assert sorted(p.name for p in user_matcaps.iterdir()) == before_files
    assert matcap_names() == before_lights
    assert scene.matcap_creator.installed_name == ""


def test_register_and_unregister_repeatedly(scene):
    for _ in range(10):
        addon_utils.disable(ADDON_MODULE, default_set=True, handle_error=raise_error)
        for leftover in ("MATCAP_OT_bake_and_apply", "MATCAP_PT_main", "MATCAP_UL_lights", "MATCAP_PG_settings"):
            assert not hasattr(bpy.types, leftover), leftover
        assert not hasattr(bpy.types.Scene, "matcap_creator")
        addon_utils.enable(ADDON_MODULE, default_set=True, handle_error=raise_error)
        assert hasattr(bpy.types.Scene, "matcap_creator")
    assert bpy.ops.matcap.bake_and_apply() == {"FINISHED"}
    assert matcap_native.__version__


def test_export_writes_each_format_and_never_overwrites_unasked(scene, tmp_path):
    for fmt, name in (("exr2", "m.exr"), ("exr", "single.exr"), ("png", "m.png"), ("png16", "m16.png")):
        assert bpy.ops.matcap.export(filepath=str(tmp_path / name), format=fmt) == {"FINISHED"}
        assert (tmp_path / name).stat().st_size > 0
    (tmp_path / "mine.png").write_bytes(b"mine")
    with pytest.raises(RuntimeError, match="already exists.*Overwrite"):
        bpy.ops.matcap.export(filepath=str(tmp_path / "mine.png"), format="png")
    assert (tmp_path / "mine.png").read_bytes() == b"mine"
    assert bpy.ops.matcap.export(filepath=str(tmp_path / "mine.png"), format="png", overwrite=True) == {"FINISHED"}
    assert (tmp_path / "mine.png").read_bytes()[:4] == b"\x89PNG"


def test_remove_this_matcap_and_old_versions(scene, user_matcaps, addon):
    scene.matcap_creator.name = "removable"
    assert not bpy.ops.matcap.remove.poll(), "nothing installed yet"
    bpy.ops.matcap.bake_and_apply()
    first = scene.matcap_creator.installed_name
    # An old version left behind (as by an earlier session) is cleaned up on request.
    stale = user_matcaps / "mcc_removable_v000.exr"
    stale.write_bytes((user_matcaps / first).read_bytes())
    assert bpy.ops.matcap.remove_old_versions() == {"FINISHED"}
    assert not stale.exists() and (user_matcaps / first).exists()
    assert bpy.ops.matcap.remove() == {"FINISHED"}
    assert not (user_matcaps / first).exists() and first not in matcap_names()
    assert scene.matcap_creator.installed_name == ""


def test_preferences_defaults_and_output_folder(scene, addon):
    from blender_dev import ADDON_MODULE

    prefs = bpy.context.preferences.addons[ADDON_MODULE].preferences
    assert (prefs.default_size, prefs.default_samples, prefs.backend) == (512, 4, "AUTO")
    folder = addon.preferences.output_folder()
    assert "matcap_creator" in folder and folder.endswith("exports")
    prefs.default_size, prefs.default_samples = 256, 2
    try:
        settings = addon.operators.settings_of(scene)
        assert (settings.size, settings.samples) == (256, 2), "a new scene starts at the preferred size"
    finally:
        prefs.default_size, prefs.default_samples = 512, 4


def test_the_export_dialog_starts_at_the_panels_format(scene, addon):
    # The operator's own invoke with a stand-in window manager: background Blender opens no
    # file browser.
    settings = addon.operators.settings_of(scene)
    settings.name, settings.format = "Look Dev", "png16"
    opened = []
    context = types.SimpleNamespace(scene=scene, window_manager=types.SimpleNamespace(fileselect_add=opened.append))
    op = types.SimpleNamespace()
    assert addon.operators.MATCAP_OT_export.invoke(op, context, None) == {"RUNNING_MODAL"}
    assert opened == [op] and op.format == "png16"
    assert op.filepath == os.path.join(addon.preferences.output_folder(), "look_dev.png")
    before = addon.operators.recipe_of(scene)
    settings.format = "exr"
    assert addon.operators.recipe_of(scene) == before, "the format is not part of the recipe"
