"""Whose matcaps are whose: projects never delete each other's, clean-up spares what anything
points at, undo and reloading leave scenes, studio lights, files and views in agreement."""

import json
import os
import pathlib
import subprocess
import sys
import textwrap
import types

import bpy
import pytest


def matcap_names():
    return [light.name for light in bpy.context.preferences.studio_lights if light.type == "MATCAP"]


def bake(scene, **material):
    for key, value in material.items():
        setattr(scene.matcap_creator.material, key, value)
    assert bpy.ops.matcap.bake_and_apply() == {"FINISHED"}
    return scene.matcap_creator.installed_name


def test_two_projects_with_the_default_name_keep_each_others_matcaps(scene, user_matcaps, tmp_path, addon):
    assert scene.matcap_creator.name == "matcap", "every project starts so"
    first = bake(scene)
    blend = tmp_path / "a.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    # An unrelated new file, baked twice (its clean-up runs), then Remove Old Versions.
    bpy.ops.wm.read_homefile(use_empty=True)
    other = bpy.context.scene
    assert other.matcap_creator.name == "matcap"
    assert not bpy.ops.matcap.remove_old_versions.poll(), "a file that never baked has nothing to remove"
    bake(other)
    bake(other, shininess=3.0)
    assert other.matcap_creator.owner.id != "" and other.matcap_creator.installed_name != first
    if bpy.ops.matcap.remove_old_versions.poll():
        bpy.ops.matcap.remove_old_versions()
    assert (user_matcaps / first).is_file() and first in matcap_names()
    bpy.ops.wm.open_mainfile(filepath=str(blend))
    reopened = bpy.context.scene
    assert reopened.matcap_creator.installed_name == first
    assert reopened.display.shading.studio_light == first, "not Blender's fallback"


def test_another_process_baking_a_new_file_keeps_this_files_matcap(scene, user_matcaps, tmp_path):
    first = bake(scene)
    blend = tmp_path / "a.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    script = textwrap.dedent(f"""
        import os, sys
        os.environ["BLENDER_USER_RESOURCES"] = {str(user_matcaps.parents[2])!r}
        import bpy
        sys.path.insert(0, {str(pathlib.Path(__file__).resolve().parents[1] / "scripts")!r})
        import blender_dev
        blender_dev.enable_from_source()
        bpy.ops.wm.read_homefile(use_empty=True)
        for shininess in (5.0, 9.0):
            bpy.context.scene.matcap_creator.material.shininess = shininess
            bpy.ops.matcap.bake_and_apply()
        bpy.ops.matcap.remove_old_versions() if bpy.ops.matcap.remove_old_versions.poll() else None
        print("other:", bpy.context.scene.matcap_creator.installed_name)
    """)
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr[-2000:]
    assert "other: mcc_matcap_" in run.stdout
    bpy.context.preferences.studio_lights.refresh()
    assert (user_matcaps / first).is_file()
    bpy.ops.wm.open_mainfile(filepath=str(blend))
    assert bpy.context.scene.matcap_creator.installed_name == first
    assert bpy.context.scene.display.shading.studio_light == first


def test_save_as_and_a_saved_startup_file_start_a_new_owner(scene, user_matcaps, tmp_path, addon):
    first = bake(scene)
    owner = scene.matcap_creator.owner.id
    bpy.ops.wm.save_as_mainfile(filepath=str(tmp_path / "a.blend"))
    assert scene.matcap_creator.owner.file == str(tmp_path / "a.blend"), "the first save keeps the unsaved owner"
    assert addon.blender.studio.owner_of(scene) == owner
    bpy.ops.wm.save_as_mainfile(filepath=str(tmp_path / "copy.blend"))
    copy = bpy.context.scene
    assert addon.blender.studio.owner_of(copy) is None, "a copy owns nothing of the original's"
    assert not bpy.ops.matcap.remove.poll(), "nor may it remove the original's matcap"
    second = bake(copy, shininess=7.0)
    assert copy.matcap_creator.owner.id != owner
    assert (user_matcaps / first).is_file(), "the copy's bake left the original's matcap"
    assert addon.core.naming.parse(second).owner == copy.matcap_creator.owner.id

    # A startup file saved with an owner id: a later session's new file must not share it.
    bpy.ops.wm.read_homefile(use_empty=True)
    startup = bake(bpy.context.scene)
    bpy.ops.wm.save_homefile()
    try:
        session, addon.blender.studio.SESSION = addon.blender.studio.SESSION, "later1"
        bpy.ops.wm.read_homefile()
        assert addon.blender.studio.owner_of(bpy.context.scene) is None
        bake(bpy.context.scene, shininess=2.0)
        assert (user_matcaps / startup).is_file()
    finally:
        addon.blender.studio.SESSION = session
        os.remove(os.path.join(bpy.utils.user_resource("CONFIG"), "startup.blend"))
        bpy.ops.wm.read_homefile(use_empty=True)


def test_clean_up_spares_what_the_saved_file_and_other_scenes_show(scene, user_matcaps, tmp_path, addon):
    first = bake(scene)
    bpy.ops.wm.save_as_mainfile(filepath=str(tmp_path / "a.blend"))
    assert json.loads(scene.matcap_creator.owner.saved_names) == [first]
    second = bake(scene, shininess=4.0)
    assert (user_matcaps / first).is_file(), "the file on disk still points at it"
    # Another open scene showing the second keeps it through the third bake.
    other = bpy.data.scenes.new("other")
    other.matcap_creator.installed_name = second
    bpy.ops.wm.save_mainfile()
    third = bake(scene, shininess=6.0)
    assert not (user_matcaps / first).exists(), "no longer pointed at by the saved file"
    assert (user_matcaps / second).is_file() and (user_matcaps / third).is_file()


def test_renaming_keeps_ownership_of_earlier_versions(scene, user_matcaps, addon):
    scene.matcap_creator.name = "Before"
    first = bake(scene)
    scene.matcap_creator.name = "After"
    second = bake(scene, shininess=3.0)
    assert second.startswith("mcc_after_") and addon.core.naming.parse(second).version == 2
    assert not (user_matcaps / first).exists(), "the bake's clean-up found the renamed matcap's old version"
    # One left behind (as by a crash) is found by Remove Old Versions too.
    stale = user_matcaps / first
    stale.write_bytes((user_matcaps / second).read_bytes())
    assert bpy.ops.matcap.remove_old_versions() == {"FINISHED"}
    assert not (user_matcaps / first).exists() and (user_matcaps / second).is_file()


def test_undo_after_bake_and_apply_keeps_the_newer_matcap_everywhere(scene, user_matcaps, addon):
    bpy.ops.ed.undo_push(message="start")
    first = bake(scene)
    bpy.ops.ed.undo_push(message="first")
    second = bake(scene, shininess=9.0)
    bpy.ops.ed.undo_push(message="second")
    assert not (user_matcaps / first).exists()
    assert bpy.ops.ed.undo() == {"FINISHED"}
    undone = bpy.context.scene
    settings = undone.matcap_creator
    assert settings.material.shininess != 9.0, "the recipe is undone"
    # The newer bake is kept and recorded: scene, studio lights, files and views agree.
    assert settings.installed_name == second and (user_matcaps / second).is_file() and second in matcap_names()
    assert undone.display.shading.studio_light == second
    views = [s.shading for sc in bpy.data.screens for a in sc.areas for s in a.spaces if s.type == "VIEW_3D"]
    assert all(v.studio_light == second for v in views if (v.type, v.light) == ("SOLID", "MATCAP"))
    assert settings.owner.id == addon.core.naming.parse(second).owner, "undo did not orphan the owner id"
    # Remove Old Versions now has nothing to take away from the views.
    assert not bpy.ops.matcap.remove_old_versions.poll()
    assert (user_matcaps / second).is_file()


def test_the_installed_label_notices_a_missing_file(scene, user_matcaps, addon):
    name = bake(scene)
    assert addon.blender.studio.is_installed(name)
    (user_matcaps / name).unlink()
    assert not addon.blender.studio.is_installed(name)
    labels = []
    layout = _RecordingLayout(labels)
    addon.ui.panels.MATCAP_PT_main.draw(type("Panel", (), {"layout": layout})(), bpy.context)
    assert any("missing" in text and "Bake & Apply" in text for text in labels), labels


def panel_labels(addon) -> list[str]:
    labels = []
    addon.ui.panels.MATCAP_PT_main.draw(type("Panel", (), {"layout": _RecordingLayout(labels)})(), bpy.context)
    return labels


def assert_missing_and_made_again(addon, user_matcaps, removed: str) -> None:
    """The scene records `removed`, gone with all its versions: the panel says so, nothing
    shows it, and Bake & Apply installs it again."""
    scene = bpy.context.scene
    assert scene.matcap_creator.installed_name == removed and not addon.blender.studio.is_installed(removed)
    assert f"{removed} is missing: Bake & Apply again" in panel_labels(addon)
    assert scene.display.shading.studio_light != removed
    assert bpy.ops.matcap.bake_and_apply() == {"FINISHED"}
    again = scene.matcap_creator.installed_name
    assert addon.blender.studio.is_installed(again) and (user_matcaps / again).is_file()
    assert scene.display.shading.studio_light == again


def test_undo_after_remove_leaves_the_matcap_missing_not_a_traceback(scene, user_matcaps, preview, addon):
    import preview_driver

    removed = bake(scene)
    bpy.ops.ed.undo_push(message="baked")
    assert bpy.ops.matcap.remove() == {"FINISHED"}
    bpy.ops.ed.undo_push(message="removed")
    preview_driver.unschedule(preview)
    assert bpy.ops.ed.undo() == {"FINISHED"}
    # The handler ran to its end: the preview refresh after the reconcile was scheduled.
    assert scheduled(preview), "the undo handler ran to the preview refresh"
    preview_driver.unschedule(preview)
    addon.blender.studio.reconcile(after_undo=True)
    assert_missing_and_made_again(addon, user_matcaps, removed)


@pytest.mark.parametrize("gone_by", ["remove", "a cleaned folder"])
def test_opening_a_file_whose_matcap_is_gone_leaves_it_missing(scene, user_matcaps, tmp_path, preview, addon, gone_by):
    import preview_driver

    removed = bake(scene)
    bpy.ops.wm.save_as_mainfile(filepath=str(tmp_path / "a.blend"))
    if gone_by == "remove":
        assert bpy.ops.matcap.remove() == {"FINISHED"}
    else:
        for file in user_matcaps.iterdir():
            file.unlink()
        bpy.context.preferences.studio_lights.refresh()
    preview_driver.unschedule(preview)
    bpy.ops.wm.open_mainfile(filepath=str(tmp_path / "a.blend"))
    assert scheduled(preview), "the load handler ran to the preview refresh"
    preview_driver.unschedule(preview)
    assert_missing_and_made_again(addon, user_matcaps, removed)


def test_remove_says_what_it_removed(scene, user_matcaps, capfd):
    bake(scene)
    bake(scene, shininess=5.0)
    assert bpy.ops.matcap.remove() == {"FINISHED"}
    assert "Removed 1 version(s) of matcap" in capfd.readouterr().out


class _RecordingLayout:
    """A stand-in layout that records the labels a panel draws."""

    def __init__(self, labels):
        self.labels = labels

    def label(self, text="", **_):
        self.labels.append(text)

    def __getattr__(self, _name):
        return lambda *args, **kwargs: self


def test_the_default_lights_are_listed_from_the_start(scene):
    assert len(scene.matcap_creator.lights) == 2 and scene.matcap_creator.initialized
    bpy.ops.wm.read_homefile()
    assert len(bpy.context.scene.matcap_creator.lights) == 2


@pytest.fixture
def preview(addon):
    import preview_driver

    preview_driver.unschedule(addon.blender.preview)
    return addon.blender.preview


def scheduled(preview):
    return bpy.app.timers.is_registered(preview.tick)


def test_the_preview_refreshes_on_load_undo_and_scene_switch(scene, preview, tmp_path, addon):
    import preview_driver

    preview_driver.run(preview)
    preview_driver.unschedule(preview)
    bpy.ops.wm.read_homefile(use_empty=True)
    assert scheduled(preview), "File > New"
    preview_driver.run(preview)
    shown = preview.pixels()
    assert shown.max() > 0.1, "baked in the new file"
    bpy.ops.wm.save_as_mainfile(filepath=str(tmp_path / "p.blend"))
    preview_driver.unschedule(preview)
    bpy.ops.wm.open_mainfile(filepath=str(tmp_path / "p.blend"))
    assert scheduled(preview), "File > Open"
    bpy.ops.ed.undo_push(message="a")
    bpy.context.scene.matcap_creator.material.shininess = 3.0
    bpy.ops.ed.undo_push(message="b")
    preview_driver.unschedule(preview)
    bpy.ops.ed.undo()
    assert scheduled(preview), "Ctrl+Z"
    preview_driver.unschedule(preview)
    # Switching scenes evaluates the new scene's depsgraph; background Blender calls no
    # handler for it, so the test calls the add-on's as the window's switch would.
    other = bpy.data.scenes.new("other")
    bpy.context.window.scene = other
    addon.blender.session._after_depsgraph_update(other, types.SimpleNamespace(updates=[]))
    assert scheduled(preview), "a scene switch"
    preview_driver.unschedule(preview)
    addon.blender.session._after_depsgraph_update(other, types.SimpleNamespace(updates=[]))
    assert not scheduled(preview), "the same scene again: nothing to do"


def test_the_preview_follows_painting_into_its_image_and_refused_colour_spaces(scene, preview, addon):
    import numpy as np
    import preview_driver

    image = bpy.data.images.new("paint", 16, 8)
    settings = scene.matcap_creator
    settings.texture_source, settings.image = "IMAGE", image
    image.pixels.foreach_set(np.zeros(16 * 8 * 4, dtype=np.float32))
    preview_driver.run(preview)
    addon.blender.changes.watch_image()
    dark = preview.pixels().copy()
    # Painting: pixels change without any property of ours changing.
    image.pixels.foreach_set(np.ones(16 * 8 * 4, dtype=np.float32))
    preview_driver.unschedule(preview)
    addon.blender.changes.watch_image()
    assert scheduled(preview), "the timer saw the painted pixels"
    preview_driver.run(preview)
    assert preview.pixels().sum() > dark.sum() * 1.5, "the painted Image shows"
    image.colorspace_settings.name = "Filmic Log" if "Filmic Log" in _spaces(image) else "AgX Log"
    preview_driver.run(preview)
    assert preview.error.startswith("texture: the Image 'paint' is in colour space"), preview.error
    with pytest.raises(RuntimeError, match="is in colour space"):
        bpy.ops.matcap.bake_and_apply()


def _spaces(image):
    return [item.identifier for item in image.colorspace_settings.bl_rna.properties["name"].enum_items]


def test_a_full_copy_of_a_scene_parts_from_the_original_at_its_first_bake(scene, user_matcaps, addon):
    first = bake(scene)
    bpy.ops.scene.new(type="FULL_COPY")
    copy = bpy.context.scene
    assert copy != scene and copy.matcap_creator.owner.id == scene.matcap_creator.owner.id
    second = bake(copy, shininess=5.0)
    assert addon.core.naming.parse(second).owner != addon.core.naming.parse(first).owner, "the copy baked under its own id"
    assert (user_matcaps / first).is_file(), "the original still shows it"
    # Remove in the copy takes its own matcap only, never what the original points at.
    assert bpy.ops.matcap.remove() == {"FINISHED"}
    assert not (user_matcaps / second).exists() and (user_matcaps / first).is_file()
    assert scene.matcap_creator.installed_name == first


def test_remove_spares_a_version_another_scene_shows(scene, user_matcaps, addon):
    first = bake(scene)
    other = bpy.data.scenes.new("other")
    other.matcap_creator.installed_name = first
    second = bake(scene, shininess=5.0)
    assert (user_matcaps / first).is_file(), "the clean-up spared the other scene's"
    assert bpy.ops.matcap.remove() == {"FINISHED"}
    assert (user_matcaps / first).is_file() and not (user_matcaps / second).exists()


def test_undo_past_the_first_bake_keeps_it_recorded(scene, user_matcaps, addon):
    bpy.ops.ed.undo_push(message="start")
    first = bake(scene)
    bpy.ops.ed.undo_push(message="baked")
    bpy.ops.ed.undo()
    settings = bpy.context.scene.matcap_creator
    assert settings.installed_name == first and settings.owner.id == addon.core.naming.parse(first).owner
    assert bpy.ops.matcap.remove.poll(), "Remove sees the matcap the views show"


def test_undo_after_a_save_shows_the_newer_matcap_everywhere(scene, user_matcaps, tmp_path):
    bake(scene)
    bpy.ops.wm.save_as_mainfile(filepath=str(tmp_path / "a.blend"))
    bpy.ops.ed.undo_push(message="saved")
    second = bake(bpy.context.scene, shininess=5.0)
    bpy.ops.ed.undo_push(message="second")
    bpy.ops.ed.undo()
    undone = bpy.context.scene
    assert undone.matcap_creator.installed_name == second
    assert undone.display.shading.studio_light == second
    views = [s.shading for sc in bpy.data.screens for a in sc.areas for s in a.spaces if s.type == "VIEW_3D"]
    assert all(v.studio_light == second for v in views if (v.type, v.light) == ("SOLID", "MATCAP"))


def test_loading_a_file_keeps_its_saved_matcap_over_a_newer_unsaved_bake(scene, user_matcaps, tmp_path):
    first = bake(scene)
    bpy.ops.wm.save_as_mainfile(filepath=str(tmp_path / "a.blend"))
    second = bake(bpy.context.scene, shininess=5.0)
    bpy.ops.wm.open_mainfile(filepath=str(tmp_path / "a.blend"))
    assert bpy.context.scene.matcap_creator.installed_name == first, "the file's own recipe and matcap"
    assert (user_matcaps / second).is_file()


def test_save_copy_of_an_unsaved_file_keeps_the_open_files_owner(scene, tmp_path, addon):
    bake(scene)
    owner = scene.matcap_creator.owner.id
    bpy.ops.wm.save_as_mainfile(filepath=str(tmp_path / "backup.blend"), copy=True)
    assert bpy.data.filepath == "" and addon.blender.studio.owner_of(scene) == owner
    assert bpy.ops.matcap.remove.poll()


def test_after_a_preset_the_earlier_matcap_stays_the_scenes_own(scene, user_matcaps, addon):
    first = bake(scene)
    stale = user_matcaps / first.replace("_v001", "_v000")
    stale.write_bytes((user_matcaps / first).read_bytes())
    clay = addon.core.presets.os.path.join(addon.core.presets.SHIPPED, "clay.py")
    assert bpy.ops.matcap.apply_preset(filepath=clay) == {"FINISHED"}
    assert bpy.ops.matcap.remove.poll(), "the installed matcap is still this scene's"
    bake(scene)
    assert (user_matcaps / first).is_file(), "each matcap keeps its newest version"
    assert bpy.ops.matcap.remove_old_versions() == {"FINISHED"}
    assert not stale.exists(), "the earlier matcap's old version is found and removed"


def test_owner_ids_are_long_and_never_one_already_installed(addon, user_matcaps, monkeypatch):
    draws = iter(["deadbeef", "deadbeef", "0badf00d"])
    (user_matcaps / "mcc_x_deadbeef_v001.exr").write_bytes(b"")
    monkeypatch.setattr(addon.core.naming, "new_owner", lambda: next(draws))
    try:
        assert addon.blender.studio._new_owner() == "0badf00d"
    finally:
        (user_matcaps / "mcc_x_deadbeef_v001.exr").unlink()
    monkeypatch.undo()
    assert len(addon.core.naming.new_owner()) == 8


def test_settings_saved_in_degrees_are_migrated_to_radians(scene, addon, tmp_path):
    import math

    settings = scene.matcap_creator
    addon.core.recipe_convert.add_shape(settings.painting, {"type": "sphere_circle", "longitude": 30.0, "latitude": 45.0,
                                                       "angular_radius": 10.0, "color": [1, 1, 1], "softness": 0,
                                                       "opacity": 1})
    shape = settings.painting.shapes[0]
    # As a file from before angle properties holds it: the degrees themselves (written as raw
    # ID properties, past the radian limits that setting the property would clamp to).
    shape["longitude"], shape["latitude"], shape["angular_radius"] = 30.0, 45.0, 10.0
    settings.version = 0
    bpy.ops.wm.save_as_mainfile(filepath=str(tmp_path / "old.blend"))
    bpy.ops.wm.open_mainfile(filepath=str(tmp_path / "old.blend"))
    migrated = bpy.context.scene.matcap_creator
    assert migrated.version == addon.core.recipe_convert.SETTINGS_VERSION
    assert migrated.sampling == "FIXED", "a scene from before Sampling bakes its fixed count, as it did"
    shape = migrated.painting.shapes[0]
    assert (shape.longitude, shape.latitude, shape.angular_radius) == pytest.approx(
        (math.radians(30), math.radians(45), math.radians(10)))
    circle = addon.core.recipe_convert.painting(migrated.painting)["shapes"][0]
    assert (circle["longitude"], circle["latitude"], circle["angular_radius"]) == (30.0, 45.0, 10.0)


def test_the_preview_sees_the_first_stroke_into_a_clean_image(scene, preview, tmp_path, addon):
    import numpy as np
    import preview_driver

    image = bpy.data.images.new("clean", 16, 8)
    image.filepath_raw, image.file_format = str(tmp_path / "clean.png"), "PNG"
    image.save()
    assert not image.is_dirty
    scene.matcap_creator.texture_source, scene.matcap_creator.image = "IMAGE", image
    preview_driver.run(preview)
    addon.blender.changes.watch_image()
    preview_driver.unschedule(preview)
    image.pixels.foreach_set(np.ones(16 * 8 * 4, dtype=np.float32))
    addon.blender.changes.watch_image()
    assert scheduled(preview), "the first stroke"
    preview_driver.run(preview)
    addon.blender.changes.watch_image()
    assert not scheduled(preview), "nothing changed since"
    image.pixels.foreach_set(np.full(16 * 8 * 4, 0.5, dtype=np.float32))
    addon.blender.changes.watch_image()
    assert scheduled(preview), "a later stroke"
