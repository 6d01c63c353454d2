"""Faults that lose nothing: a full or read-only disk during Export, the batch
and Bake & Apply; a missing, unwritable or damaged studio-light folder; files saved by this
add-on opened without it or by an older one; the add-on going away while it bakes."""

import json
import os
import threading
import time

import addon_utils
import bpy
import matcap_native
import preview_driver
import pytest
from blender_dev import ADDON_MODULE, raise_error

BIG = 1024  # a two-pass EXR of this size is far over the 64 KiB disk


def matcap_names():
    return sorted(light.name for light in bpy.context.preferences.studio_lights if light.type == "MATCAP")


def worker_threads():
    return [t for t in threading.enumerate() if t.name.startswith("matcap-")]


@pytest.fixture
def studio_folder(addon, monkeypatch):
    """Point the add-on's user studio-light folder at a folder of the test's choosing."""

    def use(folder):
        monkeypatch.setattr(addon.blender.studio, "user_matcap_dir", lambda: str(folder))

    return use


@pytest.mark.parametrize("fault", ["full_disk_dir", "read_only_dir"])
def test_export_onto_a_failing_disk_keeps_the_earlier_file(scene, addon, fault, request):
    folder = request.getfixturevalue(fault)
    scene.matcap_creator.size = BIG
    if fault == "full_disk_dir":
        (folder / "m.exr").write_bytes(b"earlier")
    error = "No space left on device" if fault == "full_disk_dir" else "Read-only file system"
    with pytest.raises(RuntimeError, match=error):
        bpy.ops.matcap.export(filepath=str(folder / "m.exr"), format="exr2", overwrite=True)
    expected = ["m.exr"] if fault == "full_disk_dir" else []
    assert sorted(p.name for p in folder.iterdir()) == expected, "no partial file"
    if expected:
        assert (folder / "m.exr").read_bytes() == b"earlier"


def test_the_batch_on_a_full_disk_says_so_and_keeps_the_earlier_file(addon, full_disk_dir, tmp_path, capsys):
    recipe = tmp_path / "clay.json"
    recipe.write_text(json.dumps({"size": BIG}))
    (full_disk_dir / "clay.exr").write_bytes(b"earlier")
    argv = ["bake", str(recipe), "--out", str(full_disk_dir), "--format", "exr2", "--overwrite"]
    assert addon.cli.batch.execute(argv) == 1
    err = capsys.readouterr().err
    assert f"[1/1] {recipe}: FAILED: " in err and "No space left on device" in err and ".part" not in err
    assert sorted(p.name for p in full_disk_dir.iterdir()) == ["clay.exr"]
    assert (full_disk_dir / "clay.exr").read_bytes() == b"earlier"


@pytest.mark.parametrize("fault", ["full_disk_dir", "read_only_dir"])
def test_bake_and_apply_onto_a_failing_studio_folder_changes_nothing(scene, addon, studio_folder, fault, request):
    folder = request.getfixturevalue(fault)
    studio_folder(folder)
    scene.matcap_creator.size = BIG
    before = matcap_names()
    error = "No space left on device" if fault == "full_disk_dir" else "Read-only file system"
    with pytest.raises(RuntimeError, match=error) as raised:
        bpy.ops.matcap.bake_and_apply()
    assert str(folder) in str(raised.value) and ".part" not in str(raised.value)
    assert matcap_names() == before and scene.matcap_creator.installed_name == ""
    assert list(folder.iterdir()) == []


def test_a_missing_studio_folder_is_made_again_by_install(scene, addon, user_matcaps, tmp_path):
    aside = tmp_path / "aside"
    user_matcaps.rename(aside)  # the user deleted the folder while Blender ran
    try:
        scene.matcap_creator.size = 32
        assert bpy.ops.matcap.bake_and_apply() == {"FINISHED"}
        assert [p.name for p in user_matcaps.iterdir()] == [scene.matcap_creator.installed_name]
        assert scene.matcap_creator.installed_name in matcap_names()
    finally:
        for path in aside.iterdir():
            path.rename(user_matcaps / path.name)


def test_a_damaged_matcap_in_the_studio_folder_is_ignored_and_install_still_works(scene, addon, user_matcaps):
    damaged = user_matcaps / "mcc_broken_0123abcd_v001.exr"
    damaged.write_bytes(b"v/1\x01 not an OpenEXR file")
    try:
        bpy.context.preferences.studio_lights.refresh()
        addon.blender.studio.reconcile(after_undo=False)  # what loading a file runs
        scene.matcap_creator.size = 32
        assert bpy.ops.matcap.bake_and_apply() == {"FINISHED"}
        installed = scene.matcap_creator.installed_name
        assert installed in matcap_names() and installed != damaged.name
        bpy.context.preferences.studio_lights.refresh()
        assert installed in matcap_names()
    finally:
        damaged.unlink()
        bpy.context.preferences.studio_lights.refresh()


def test_a_file_saved_with_the_add_on_opens_without_it_and_keeps_its_recipe(scene, addon, tmp_path):
    scene.matcap_creator.material.shininess = 123.0
    scene.matcap_creator.name = "Kept"
    path = str(tmp_path / "with.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    addon_utils.disable(ADDON_MODULE, default_set=True, handle_error=raise_error)
    try:
        assert bpy.ops.wm.open_mainfile(filepath=path) == {"FINISHED"}
        assert not hasattr(bpy.context.scene, "matcap_creator")
        bpy.ops.wm.save_as_mainfile(filepath=path)  # saved again by a user without the add-on
    finally:
        addon_utils.enable(ADDON_MODULE, default_set=True, handle_error=raise_error)
    bpy.ops.wm.open_mainfile(filepath=path)
    settings = bpy.context.scene.matcap_creator
    assert (settings.material.shininess, settings.name) == (123.0, "Kept")


def test_a_file_from_a_newer_add_on_opens_with_a_report_and_its_settings_as_saved(scene, addon, tmp_path, capfd):
    settings = addon.blender.bake_service.settings_of(scene)
    newer = addon.core.recipe_convert.SETTINGS_VERSION + 1
    settings.version, settings.sampling = newer, "ADAPTIVE"
    settings.material.shininess = 77.0
    path = str(tmp_path / "newer.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    capfd.readouterr()
    bpy.ops.wm.open_mainfile(filepath=path)
    settings = bpy.context.scene.matcap_creator
    assert (settings.version, settings.sampling, settings.material.shininess) == (newer, "ADAPTIVE", 77.0)
    out = capfd.readouterr().out
    assert (f"MatCap Creator: scene 'Scene': Saved by a newer MatCap Creator (settings version {newer}; this one "
            f"reads up to {newer - 1}): kept as saved, update the add-on") in out
    assert addon.core.recipe_convert.newer_settings_message(settings).startswith("Saved by a newer MatCap Creator")


def _slow_bakes(monkeypatch, seconds=0.5):
    """Every native bake takes at least `seconds`: long enough to go away in the middle of one."""
    real = matcap_native.bake

    def slow(recipe, **keywords):
        time.sleep(seconds)
        return real(recipe, **keywords)

    monkeypatch.setattr(matcap_native, "bake", slow)


def test_unregistering_while_the_preview_bakes_leaves_no_thread_or_timer(scene, addon, monkeypatch):
    preview = addon.blender.preview
    preview_driver.run(preview)
    _slow_bakes(monkeypatch)
    scene.matcap_creator.material.shininess = 42.0
    preview_driver.unschedule(preview)
    preview.tick()  # the worker is baking now
    assert worker_threads()
    addon_utils.disable(ADDON_MODULE, default_set=True, handle_error=raise_error)
    try:
        assert worker_threads() == [], "the bake under way was waited for"
        assert not bpy.app.timers.is_registered(preview.tick)
    finally:
        addon_utils.enable(ADDON_MODULE, default_set=True, handle_error=raise_error)


@pytest.mark.parametrize("leave", ["unregister", "load"])
def test_leaving_while_the_live_viewport_bakes_leaves_no_thread_or_timer(scene, addon, monkeypatch, tmp_path, leave):
    live = addon.blender.live
    assert bpy.ops.matcap.live_toggle() == {"FINISHED"}
    preview_driver.run(live)
    folder = live.folder()
    _slow_bakes(monkeypatch)
    scene.matcap_creator.material.shininess = 43.0
    preview_driver.unschedule(live)
    live.tick()  # the worker is baking, then writing into the live folder
    assert worker_threads()
    if leave == "unregister":
        addon_utils.disable(ADDON_MODULE, default_set=True, handle_error=raise_error)
    else:
        bpy.ops.wm.read_homefile(use_empty=True)
    try:
        assert worker_threads() == [], "the bake under way was waited for"
        assert not bpy.app.timers.is_registered(live.tick)
        assert not os.path.exists(folder), "nothing was written after the folder went"
    finally:
        if leave == "unregister":
            addon_utils.enable(ADDON_MODULE, default_set=True, handle_error=raise_error)
        live.stop()
