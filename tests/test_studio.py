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


def view_shadings():
    return [s.shading for screen in bpy.data.screens for a in screen.areas for s in a.spaces if s.type == "VIEW_3D"]


def test_bake_and_apply_installs_a_persistent_selected_matcap(scene, user_matcaps, addon):
    scene.matcap_creator.name = "Persist Me"
    assert bpy.ops.matcap.bake_and_apply() == {"FINISHED"}
    name = scene.matcap_creator.installed_name
    assert name == f"mcc_persist_me_{scene.matcap_creator.owner.id}_v001.exr"
    assert (user_matcaps / name).is_file()
    assert scene.display.shading.light == "MATCAP"
    assert scene.display.shading.studio_light == name
    views = view_shadings()
    assert views, "the home file has 3D views"
    # No view showed a matcap: only the active one (in background, the largest) switches.
    switched = [v for v in views if (v.type, v.light) == ("SOLID", "MATCAP")]
    assert len(switched) == 1 and switched[0].studio_light == name
    bpy.context.preferences.studio_lights.refresh()
    assert matcap_names().count(name) == 1, "survives refresh(), once"


def test_bake_and_apply_switches_the_views_that_show_a_matcap_never_rendered_or_material(scene):
    views = view_shadings()
    assert len(views) >= 3, "the home file has several 3D views"
    rendered, material, matcap = views[:3]
    rendered.type, material.type = "RENDERED", "MATERIAL"
    matcap.type, matcap.light = "SOLID", "MATCAP"
    others = views[3:]
    for shading in others:
        shading.type, shading.light = "SOLID", "STUDIO"
    assert bpy.ops.matcap.bake_and_apply() == {"FINISHED"}
    assert matcap.studio_light == scene.matcap_creator.installed_name
    assert (rendered.type, material.type) == ("RENDERED", "MATERIAL")
    assert all(shading.light == "STUDIO" for shading in others), "views that showed no matcap keep their lighting"


def test_rebake_makes_a_new_version_and_removes_the_old(scene, user_matcaps, addon):
    scene.matcap_creator.name = "versions"
    bpy.ops.matcap.bake_and_apply()
    first = scene.matcap_creator.installed_name
    scene.matcap_creator.material.shininess = 5
    bpy.ops.matcap.bake_and_apply()
    second = scene.matcap_creator.installed_name
    assert addon.core.naming.parse(second).version == addon.core.naming.parse(first).version + 1
    assert first not in matcap_names() and not (user_matcaps / first).exists()
    assert matcap_names().count(second) == 1
    assert scene.display.shading.studio_light == second
    bpy.context.preferences.studio_lights.refresh()
    assert addon.core.naming.versions_of(scene.matcap_creator.owner.id, matcap_names()) == [second]


def test_a_removed_version_number_is_not_reused_in_the_session(scene, addon):
    scene.matcap_creator.name = "reuse"
    bpy.ops.matcap.bake_and_apply()
    first = scene.matcap_creator.installed_name
    addon.blender.studio.remove_names([first])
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
    addon.blender.bake_service.settings_of(scene).lights[0].direction = (0.0, 0.0, 0.0)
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


def test_export_writes_each_format_and_never_overwrites_unasked(scene, tmp_path, addon):
    for fmt, name in (("exr2", "m.exr"), ("exr", "single.exr"), ("png", "m.png"), ("png16", "m16.png")):
        assert bpy.ops.matcap.export(filepath=str(tmp_path / name), format=fmt) == {"FINISHED"}
        # Baked straight into the file, band by band: the file a whole bake saves.
        addon.blender.bake_service.bake_scene(scene).save(tmp_path / "whole", fmt, overwrite=True)
        assert (tmp_path / name).read_bytes() == (tmp_path / "whole").read_bytes(), fmt
    (tmp_path / "whole").unlink()
    (tmp_path / "mine.png").write_bytes(b"mine")
    # Called from a script, without the file browser's warning, nothing is replaced unasked.
    with pytest.raises(RuntimeError, match=r"mine\.png: already exists \(choose it again in the file browser to replace it\)$"):
        bpy.ops.matcap.export(filepath=str(tmp_path / "mine.png"), format="png")
    assert (tmp_path / "mine.png").read_bytes() == b"mine"
    assert bpy.ops.matcap.export(filepath=str(tmp_path / "mine.png"), format="png", overwrite=True) == {"FINISHED"}
    assert (tmp_path / "mine.png").read_bytes()[:4] == b"\x89PNG"


def test_export_into_a_folder_that_does_not_exist_makes_it(scene, tmp_path):
    path = tmp_path / "new" / "deeper" / "m.png"
    assert bpy.ops.matcap.export(filepath=str(path), format="png") == {"FINISHED"}
    assert path.read_bytes()[:4] == b"\x89PNG"
    (tmp_path / "file").write_bytes(b"x")
    with pytest.raises(RuntimeError, match=r"Cannot make the folder .*file/sub: (Not a directory|File exists)$"):
        bpy.ops.matcap.export(filepath=str(tmp_path / "file" / "sub" / "m.png"), format="png")


def test_export_names_the_file_for_its_format_and_a_folder_as_a_folder(scene, tmp_path):
    assert bpy.ops.matcap.export(filepath=str(tmp_path / "look.exr"), format="png") == {"FINISHED"}
    assert (tmp_path / "look.png").read_bytes()[:4] == b"\x89PNG" and not (tmp_path / "look.exr").exists()
    (tmp_path / "folder.png").mkdir()
    with pytest.raises(RuntimeError, match="folder.png: is a folder, not a file$") as error:
        bpy.ops.matcap.export(filepath=str(tmp_path / "folder.png"), format="png", overwrite=True)
    assert ".part" not in str(error.value)


def test_the_export_dialogs_extension_and_format_follow_each_other(addon):
    check = addon.operators.bake.MATCAP_OT_export.check
    op = types.SimpleNamespace(format="png", shown_format="exr2", filepath="/x/look.exr", filename_ext=".exr")
    # (ExportHelper.check then puts filename_ext on the path; the stand-in has no super.)
    with pytest.raises((TypeError, AttributeError, RuntimeError)):
        check(op, None)
    assert (op.format, op.shown_format, op.filename_ext) == ("png", "png", ".png"), "a new format: its extension"
    op = types.SimpleNamespace(format="exr2", shown_format="exr2", filepath="/x/look.png", filename_ext=".exr")
    with pytest.raises((TypeError, AttributeError, RuntimeError)):
        check(op, None)
    assert (op.format, op.filename_ext) == ("png", ".png"), "a typed extension: its format"
    files = addon.core.files
    assert files.with_extension("/x/look.exr", "png") == "/x/look.png"
    assert files.with_extension("/x/look", "png16") == "/x/look.png"
    assert files.with_extension("/x/look.v2", "exr") == "/x/look.v2.exr"
    assert files.format_for("/x/look.png", "png16") == "png16", "an extension that fits keeps the format"
    assert files.format_for("/x/look.tif", "exr") == "exr"


def test_remove_this_matcap_and_old_versions(scene, user_matcaps, addon):
    scene.matcap_creator.name = "removable"
    assert not bpy.ops.matcap.remove.poll(), "nothing installed yet"
    assert not bpy.ops.matcap.remove_old_versions.poll(), "no matcap of this file's own yet"
    with pytest.raises(RuntimeError, match="Nothing to remove: this file has not baked a matcap of its own yet"):
        bpy.ops.matcap.remove_old_versions()
    bpy.ops.matcap.bake_and_apply()
    first = scene.matcap_creator.installed_name
    owner = scene.matcap_creator.owner.id
    with pytest.raises(RuntimeError, match="Nothing to remove: no older version that nothing shows"):
        bpy.ops.matcap.remove_old_versions()
    # An old version left behind (as by an earlier session) is cleaned up on request.
    stale = user_matcaps / f"mcc_removable_{owner}_v000.exr"
    stale.write_bytes((user_matcaps / first).read_bytes())
    assert bpy.ops.matcap.remove_old_versions() == {"FINISHED"}
    assert not stale.exists() and (user_matcaps / first).exists()
    assert bpy.ops.matcap.remove() == {"FINISHED"}
    assert not (user_matcaps / first).exists() and first not in matcap_names()
    assert scene.matcap_creator.installed_name == ""


def test_destructive_operators_ask_first(scene, user_matcaps, addon):
    bpy.ops.matcap.bake_and_apply()
    owner = scene.matcap_creator.owner.id
    (user_matcaps / f"mcc_old_{owner}_v000.exr").write_bytes((user_matcaps / scene.matcap_creator.installed_name).read_bytes())
    asked = []
    manager = types.SimpleNamespace(invoke_confirm=lambda op, event, **kw: asked.append(kw) or {"RUNNING_MODAL"})
    context = types.SimpleNamespace(scene=scene, window_manager=manager)
    for operator in (addon.operators.removal.MATCAP_OT_remove, addon.operators.removal.MATCAP_OT_remove_old_versions):
        assert operator.invoke(types.SimpleNamespace(), context, None) == {"RUNNING_MODAL"}
    assert [kw["message"].split()[0] for kw in asked] == ["Remove", "Remove"]
    assert "1 old version" in asked[1]["message"]
    assert scene.matcap_creator.installed_name and (user_matcaps / f"mcc_old_{owner}_v000.exr").exists(), "asking removed nothing"


def test_preferences_defaults_and_output_folder(scene, addon, tmp_path):
    from blender_dev import ADDON_MODULE

    prefs = bpy.context.preferences.addons[ADDON_MODULE].preferences
    assert (prefs.default_size, prefs.default_sampling, prefs.default_samples, prefs.backend) == (512, "ADAPTIVE", 4, "AUTO")
    assert addon.blender.preferences.output_folder() == os.path.expanduser("~"), "an unsaved file: the home folder"
    blend = tmp_path / "project" / "look.blend"
    blend.parent.mkdir()
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    assert addon.blender.preferences.output_folder() == str(blend.parent), "next to the .blend"
    prefs.output_folder = str(tmp_path / "exports")
    try:
        assert addon.blender.preferences.output_folder() == str(tmp_path / "exports") and (tmp_path / "exports").is_dir()
    finally:
        prefs.output_folder = ""
    prefs.default_size, prefs.default_sampling, prefs.default_samples = 256, "FIXED", 2
    try:
        settings = addon.blender.bake_service.settings_of(bpy.data.scenes.new("fresh"))
        assert (settings.size, settings.sampling, settings.samples) == (256, "FIXED", 2), "a new scene starts so"
    finally:
        prefs.default_size, prefs.default_sampling, prefs.default_samples = 512, "ADAPTIVE", 4


def test_the_export_dialog_starts_at_the_panels_format(scene, addon):
    # The operator's own invoke with a stand-in window manager: background Blender opens no
    # file browser.
    settings = addon.blender.bake_service.settings_of(scene)
    settings.name, settings.format = "Look Dev", "png16"
    opened = []
    context = types.SimpleNamespace(scene=scene, window_manager=types.SimpleNamespace(fileselect_add=opened.append))
    op = types.SimpleNamespace()
    assert addon.operators.bake.MATCAP_OT_export.invoke(op, context, None) == {"RUNNING_MODAL"}
    assert opened == [op] and op.format == "png16"
    assert op.overwrite is True, "the file browser's own warning is the only confirmation"
    assert op.filepath == os.path.join(addon.blender.preferences.output_folder(), "look_dev.png")
    before = addon.blender.bake_service.recipe_for_file(scene)
    settings.format = "exr"
    assert addon.blender.bake_service.recipe_for_file(scene) == before, "the format is not part of the recipe"


def test_file_faults_are_reported_without_temporary_names_and_leave_nothing(scene, read_only_dir, full_disk_dir):
    for operator, name in ((bpy.ops.matcap.save_recipe, "r.json"), (bpy.ops.matcap.export, "m.exr")):
        with pytest.raises(RuntimeError, match="Read-only file system") as error:
            operator(filepath=str(read_only_dir / name))
        assert str(read_only_dir / name) in str(error.value) and ".part" not in str(error.value)
    scene.matcap_creator.size = 1024
    with pytest.raises(RuntimeError, match="No space left on device") as error:
        bpy.ops.matcap.export(filepath=str(full_disk_dir / "big.exr"), format="exr")
    assert ".part" not in str(error.value)
    assert list(full_disk_dir.iterdir()) == [], "a failed write leaves no partial file"
    with pytest.raises(RuntimeError, match="is a folder"):
        bpy.ops.matcap.save_recipe(filepath=str(full_disk_dir))


def test_the_preview_bakes_in_a_fresh_session_before_any_change(scene, addon):
    for _ in range(2):
        addon_utils.disable(ADDON_MODULE, default_set=True, handle_error=raise_error)
        addon_utils.enable(ADDON_MODULE, default_set=True, handle_error=raise_error)
    preview = __import__(ADDON_MODULE + ".blender.preview", fromlist=["tick"])
    assert bpy.app.timers.is_registered(preview.tick), "enabling the add-on schedules the first preview"
    import preview_driver

    preview_driver.run(preview)
    assert preview.pixels().max() > 0.1
