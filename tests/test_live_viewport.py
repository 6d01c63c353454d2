"""The live viewport: with Live on, the 3D views show the recipe as it is edited, through
temporary studio lights that never outlive Live, the add-on or the open file."""

import glob
import os
import tempfile

import addon_utils
import bpy
import matcap_native
import numpy as np
import preview_driver
import pytest
from blender_dev import ADDON_MODULE, raise_error
from test_ui_expectations import drawn

LIVE_FOLDERS = os.path.join(tempfile.gettempdir(), "matcap-live-*")


def studio_lights():
    return {light.name: light.path for light in bpy.context.preferences.studio_lights if light.type == "MATCAP"}


def temporary_lights(addon):
    return {name: path for name, path in studio_lights().items()
            if addon.core.naming.is_live(name) or path.startswith(tempfile.gettempdir() + os.sep + "matcap-live-")}


def preferences():
    return bpy.context.preferences.addons[ADDON_MODULE].preferences


def view_shadings():
    return [s.shading for screen in bpy.data.screens for a in screen.areas for s in a.spaces if s.type == "VIEW_3D"]


def files_in(folder):
    return sorted(os.listdir(folder))


@pytest.fixture
def live(scene, addon):
    """The live module, with Live off and the Live Size as it was after the test."""
    size = preferences().live_size
    yield addon.blender.live
    addon.blender.live.stop()
    # Looked up again: a test that disables the add-on leaves the old object dangling.
    preferences().live_size = size


class Views(dict):
    """The `views` fixture's value. Its repr (in a failure report) touches no Blender data: a
    test that loads a file leaves the shadings dangling."""

    def __repr__(self):
        return "<the test's 3D views>"


@pytest.fixture
def views(scene, addon):
    """The home file's 3D views set up as a user might have them: two showing Blender's own
    matcaps, one in Material Preview, the rest lit by studio lights."""
    shadings = view_shadings()
    bundled = sorted(n for n in addon.blender.studio.matcap_names() if not n.startswith("mcc_"))
    for shading in shadings:
        shading.type, shading.light = "SOLID", "STUDIO"
    first, second, material = shadings[:3]
    first.light, second.light = "MATCAP", "MATCAP"
    first.studio_light, second.studio_light = bundled[1], bundled[2]
    material.type = "MATERIAL"
    return Views(matcap=[first, second], material=material, studio=shadings[3:], bundled=bundled)


def turn_on(live):
    assert bpy.ops.matcap.live_toggle() == {"FINISHED"} and live.is_on()
    preview_driver.run(live)
    assert live.error() == "" and live.light(), "the first live matcap is shown"


def expected_file_bytes(addon, scene, tmp_path, size=512):
    """The two-pass EXR of the scene's recipe at `size`, written as the native bake writes it
    (the same recipe gives the same bytes)."""
    path = tmp_path / f"expected-{len(list(tmp_path.iterdir()))}.exr"
    matcap_native.bake({**addon.blender.bake_service.recipe_for_bake(scene), "size": size}).save(path, "exr2")
    return path.read_bytes()


def test_live_shows_a_temporary_matcap_in_the_matcap_views_and_follows_the_recipe(
        live, views, addon, scene, user_matcaps, tmp_path):
    user_files = files_in(user_matcaps)
    turn_on(live)
    name, folder = live.light(), live.folder()
    assert addon.core.naming.is_live(name) and addon.core.naming.parse(name) is None
    assert studio_lights()[name] == os.path.join(folder, name), "loaded in place from the temporary folder"
    assert os.path.dirname(folder) == tempfile.gettempdir() and folder != str(user_matcaps)
    assert files_in(folder) == [name]
    assert open(os.path.join(folder, name), "rb").read() == expected_file_bytes(addon, scene, tmp_path)
    assert [v.studio_light for v in views["matcap"]] == [name, name]
    assert views["material"].type == "MATERIAL", "Material Preview is never switched"
    assert all(v.light == "STUDIO" for v in views["studio"]), "views lit otherwise keep their lighting"
    assert scene.display.shading.light != "MATCAP", "renders are Bake & Apply's"

    preview_driver.unschedule(live)
    scene.matcap_creator.material.shininess = 7.0
    assert bpy.app.timers.is_registered(live.tick), "the change scheduled an update"
    preview_driver.run(live)
    newer = live.light()
    assert newer != name and addon.core.naming.is_live(newer)
    assert [v.studio_light for v in views["matcap"]] == [newer, newer]
    assert name not in studio_lights() and files_in(folder) == [newer], "the previous light and file are gone"
    assert open(os.path.join(folder, newer), "rb").read() == expected_file_bytes(addon, scene, tmp_path)
    assert files_in(user_matcaps) == user_files, "nothing written to the user's studio-light folder"


def test_live_bakes_at_the_live_size_with_the_recipes_sampling(live, views, addon, scene, tmp_path):
    preferences().live_size = 48
    settings = scene.matcap_creator
    settings.sampling, settings.samples, settings.size = "FIXED", 3, 1024
    turn_on(live)
    assert live.live_recipe(scene)["samples"] == 3
    live_file = os.path.join(live.folder(), live.light())
    assert open(live_file, "rb").read() == expected_file_bytes(addon, scene, tmp_path, size=48)
    preview_driver.unschedule(live)
    preferences().live_size = 40
    assert bpy.app.timers.is_registered(live.tick), "a new Live Size shows at once"
    preview_driver.run(live)
    live_file = os.path.join(live.folder(), live.light())
    assert open(live_file, "rb").read() == expected_file_bytes(addon, scene, tmp_path, size=40)


def test_a_view_the_user_put_on_another_matcap_is_left_alone(live, views, scene):
    turn_on(live)
    followed, chosen = views["matcap"]
    chosen.studio_light = views["bundled"][0]
    scene.matcap_creator.material.shininess = 9.0
    preview_driver.run(live)
    assert followed.studio_light == live.light()
    assert chosen.studio_light == views["bundled"][0]
    bpy.ops.matcap.live_toggle()
    assert chosen.studio_light == views["bundled"][0]
    assert followed.studio_light == views["bundled"][1], "the live view shows what it showed before Live"


def test_with_no_view_showing_a_matcap_the_active_view_goes_live_and_back(live, views, addon):
    for shading in views["matcap"]:
        shading.light = "STUDIO"
    active = addon.blender.studio.matcap_views()
    assert len(active) == 1
    pointer = active[0].as_pointer()
    turn_on(live)
    live_views = [v for v in view_shadings() if addon.blender.studio.shown(v) == live.light()]
    assert [v.as_pointer() for v in live_views] == [pointer]
    bpy.ops.matcap.live_toggle()
    assert all(v.light == "STUDIO" for v in view_shadings() if v.type == "SOLID"), "the studio lighting is back"


def test_a_hundred_live_updates_and_live_off_leave_no_temporary_light_or_file(live, views, addon, scene, user_matcaps):
    # The update path at any size is the same; a small one keeps 100 bakes quick.
    preferences().live_size = 32
    folders_before, user_files = set(glob.glob(LIVE_FOLDERS)), files_in(user_matcaps)
    turn_on(live)
    folder, shown = live.folder(), {live.light()}
    for step in range(100):
        scene.matcap_creator.material.shininess = 10.0 + step
        preview_driver.run(live)
        assert live.error() == ""
        shown.add(live.light())
        assert list(temporary_lights(addon)) == [live.light()], "one temporary light at a time"
        assert files_in(folder) == [live.light()], "one file at a time"
    assert len(shown) == 101, "each update is a new light under a new name"
    assert bpy.ops.matcap.live_toggle() == {"FINISHED"} and not live.is_on()
    assert temporary_lights(addon) == {}
    assert not os.path.exists(folder) and set(glob.glob(LIVE_FOLDERS)) == folders_before
    assert files_in(user_matcaps) == user_files
    assert [v.studio_light for v in views["matcap"]] == views["bundled"][1:3], "the views show their matcaps again"


def test_live_off_waits_for_a_bake_under_way_and_keeps_nothing_of_it(live, views, addon, scene):
    turn_on(live)
    folder = live.folder()
    scene.matcap_creator.material.shininess = 3.0
    preview_driver.unschedule(live)
    live.tick()  # submitted: the worker bakes and writes while Live is turned off
    bpy.ops.matcap.live_toggle()
    assert temporary_lights(addon) == {} and not os.path.exists(folder)


def test_unregistering_the_add_on_removes_every_temporary_light_and_file(live, views, addon):
    turn_on(live)
    folder = live.folder()
    addon_utils.disable(ADDON_MODULE, default_set=True, handle_error=raise_error)
    try:
        assert temporary_lights(addon) == {} and not os.path.exists(folder)
        assert [v.studio_light for v in views["matcap"]] == views["bundled"][1:3]
    finally:
        addon_utils.enable(ADDON_MODULE, default_set=True, handle_error=raise_error)


@pytest.mark.parametrize("load", ["read_homefile", "open_mainfile"])
def test_loading_a_file_removes_every_temporary_light_and_file(live, views, addon, tmp_path, load):
    blend = tmp_path / "other.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend), copy=True)
    turn_on(live)
    folder = live.folder()
    if load == "read_homefile":
        bpy.ops.wm.read_homefile(use_empty=True)
    else:
        bpy.ops.wm.open_mainfile(filepath=str(blend))
    assert not live.is_on()
    assert temporary_lights(addon) == {} and not os.path.exists(folder)


def test_a_file_saved_with_live_on_points_at_no_temporary_light(live, views, addon, tmp_path):
    turn_on(live)
    name = live.light()
    blend = tmp_path / "saved.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    assert [v.studio_light for v in views["matcap"]] == [name, name], "live again after the save"
    bpy.ops.wm.open_mainfile(filepath=str(blend))
    shown = [addon.blender.studio.shown(v) for v in view_shadings()]
    assert not any(addon.core.naming.is_live(n) for n in shown)
    assert shown.count(views["bundled"][1]) == 1 and shown.count(views["bundled"][2]) == 1, "as before Live"


def test_bake_and_apply_with_live_on_installs_the_permanent_version(live, views, addon, scene, user_matcaps):
    user_files = files_in(user_matcaps)
    turn_on(live)
    name = live.light()
    scene.matcap_creator.name = "Lively"
    assert bpy.ops.matcap.bake_and_apply() == {"FINISHED"}
    installed = scene.matcap_creator.installed_name
    parsed = addon.core.naming.parse(installed)
    assert parsed is not None and (parsed.slug, parsed.version) == ("lively", 1)
    assert files_in(user_matcaps) == sorted([*user_files, installed]), "only the permanent version is added there"
    assert studio_lights()[installed] == str(user_matcaps / installed)
    assert scene.display.shading.studio_light == installed, "renders show the permanent version"
    assert [v.studio_light for v in views["matcap"]] == [name, name], "the live views stay live"
    scene.matcap_creator.material.shininess = 11.0
    preview_driver.run(live)
    assert views["matcap"][0].studio_light == live.light() != name
    bpy.ops.matcap.live_toggle()
    assert [v.studio_light for v in views["matcap"]] == [installed, installed], "Live off: the newest bake"
    assert files_in(user_matcaps) == sorted([*user_files, installed]) and installed in studio_lights()


def test_errors_are_shown_and_the_last_good_matcap_stays(live, views, addon, scene):
    turn_on(live)
    good = live.light()
    settings = addon.blender.bake_service.settings_of(scene)
    settings.lights[0].direction = (0.0, 0.0, 0.0)
    preview_driver.run(live)
    assert live.error().startswith("lights[0].direction: must be non-zero")
    assert live.light() == good and views["matcap"][0].studio_light == good
    settings.texture_source = "IMAGE"
    preview_driver.run(live)
    assert live.error().startswith("texture: pick an Image")
    settings.texture_source, settings.lights[0].direction = "NONE", (0.0, 0.0, 1.0)
    preview_driver.run(live)
    assert live.error() == "" and live.light() != good


def test_a_textured_recipe_decodes_its_image_once_while_the_recipe_changes(live, views, addon, scene, monkeypatch):
    settings = scene.matcap_creator
    settings.texture_source, settings.image = "IMAGE", bpy.data.images.new("tex", 64, 32)
    reads = []
    real = addon.blender.bake_service.texture_of
    monkeypatch.setattr(addon.blender.bake_service, "texture_of", lambda s: reads.append(1) or real(s))
    turn_on(live)
    for shininess in (10.0, 20.0):
        settings.material.shininess = shininess
        preview_driver.run(live)
    assert len(reads) == 1 and live.error() == ""


def test_while_live_is_on_the_preview_shows_the_live_bake_and_bakes_none_of_its_own(live, views, addon, scene):
    scene.view_settings.view_transform = "Standard"  # compared with the sRGB-encoded bake below
    preview, settings = addon.blender.preview, addon.blender.bake_service.settings_of(scene)
    turn_on(live)
    preview_driver.unschedule(preview)
    settings.material.shininess = 13.0
    assert not bpy.app.timers.is_registered(preview.tick), "one bake serves both"
    preview_driver.run(live)
    live_bake = matcap_native.bake({**addon.blender.bake_service.recipe_for_bake(scene), "size": 512})
    averaged = live_bake.combined.reshape(256, 2, 256, 2, 3).mean(axis=(1, 3))
    shown = preview.pixels().reshape(preview.SIZE, preview.SIZE, 4)[::-1, :, :3]
    # The preview icon holds 8-bit values.
    assert np.abs(shown - matcap_native.linear_to_srgb(averaged)).max() <= 1 / 255 and preview.error == ""
    settings.lights[0].direction = (0.0, 0.0, 0.0)
    preview_driver.run(live)
    assert preview.error.startswith("lights[0].direction: must be non-zero") and preview.error == live.error()
    settings.lights[0].direction = (0.0, 0.0, 1.0)
    bpy.ops.matcap.live_toggle()
    assert bpy.app.timers.is_registered(preview.tick), "Live off: the preview bakes its own again"
    preview_driver.run(preview)
    assert preview.error == "" and preview.pixels().size == preview.SIZE * preview.SIZE * 4


def test_the_toggle_says_why_it_cannot_start_and_the_panel_shows_its_state(live, views, addon, scene):
    for shading in view_shadings():
        shading.type = "MATERIAL"
    assert not bpy.ops.matcap.live_toggle.poll()
    with pytest.raises(RuntimeError, match="No 3D view in Solid mode to show a live matcap in"):
        bpy.ops.matcap.live_toggle()
    views["matcap"][0].type = "SOLID"

    def toggle():
        calls = drawn(bpy.types.MATCAP_PT_main.draw, scene=scene)
        return next(kw for method, args, kw, _ in calls if method == "operator" and args == ("matcap.live_toggle",))

    assert toggle()["depress"] is False
    turn_on(live)
    assert toggle()["depress"] is True
