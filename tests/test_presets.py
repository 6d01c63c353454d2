"""Presets: seven shipped ones that bake visibly distinct matcaps, user presets, batch."""

import itertools
import json
import os
import pathlib

import bpy
import matcap_native
import numpy as np
import pytest

SHIPPED = {"clay", "glossy_plastic", "brushed_metal", "rim_light", "toon", "skin", "sunset_chrome"}


@pytest.fixture
def user_presets(addon):
    """The user's preset folder; presets a test writes there are removed after it."""
    folder = pathlib.Path(bpy.utils.user_resource("SCRIPTS", path=os.path.join("presets", addon.core.presets.SUBDIR), create=True))
    before = set(folder.iterdir())
    yield folder
    for path in set(folder.iterdir()) - before:
        path.unlink()


def shipped(addon, stem):
    return os.path.join(addon.core.presets.SHIPPED, stem + ".py")


def baked_preset(addon, scene, path):
    assert bpy.ops.matcap.apply_preset(filepath=path) == {"FINISHED"}
    scene.matcap_creator.size = 96
    return matcap_native.bake(addon.blender.bake_service.recipe_for_bake(scene)).combined


def test_shipped_presets_apply_and_bake_visibly_distinct_matcaps(addon, scene):
    files = {os.path.splitext(os.path.basename(p))[0]: p for p in addon.blender.presets.preset_files()}
    assert SHIPPED <= files.keys()
    images = {name: baked_preset(addon, scene, files[name]) for name in sorted(SHIPPED)}
    for a, b in itertools.combinations(sorted(images), 2):
        difference = np.abs(images[a] - images[b]).mean()
        assert difference > 0.02, f"{a} and {b} look alike (mean |Δ| {difference:.4f})"
    assert addon.blender.presets.menu_title(scene) == "Toon", "the menu shows the last preset chosen"


def test_users_add_their_own_presets(addon, scene, user_presets):
    settings = addon.blender.bake_service.settings_of(scene)
    settings.material.shininess = 321.0
    assert bpy.ops.matcap.add_preset(name="My Look") == {"FINISHED"}
    (mine,) = [p for p in addon.blender.presets.preset_files() if p.endswith("My_Look.py")]
    settings.material.shininess = 1.0
    bpy.ops.matcap.apply_preset(filepath=mine)
    assert settings.material.shininess == 321.0


def test_choosing_a_preset_names_the_matcap_in_one_undoable_operator(addon, scene):
    # The menu runs one operator with UNDO; the preset's nested apply_recipe pushes no step of
    # its own then. (Headless Blender has no undo stack to count the steps on.)
    assert bpy.types.MATCAP_MT_presets.preset_operator == "matcap.apply_preset"
    assert "UNDO" in addon.operators.presets.MATCAP_OT_apply_preset.bl_options
    settings = addon.blender.bake_service.settings_of(scene)
    for stem, name in (("glossy_plastic", "Glossy Plastic"), ("clay", "Clay")):
        assert bpy.ops.matcap.apply_preset(filepath=shipped(addon, stem)) == {"FINISHED"}
        assert settings.name == name and addon.blender.presets.menu_title(scene) == name
    assert settings.material.shininess == 6.0, "the recipe too, in the same call"
    bpy.ops.ed.undo_push(message="clay")
    assert bpy.ops.matcap.apply_preset(filepath=shipped(addon, "toon")) == {"FINISHED"}
    bpy.ops.ed.undo_push(message="toon")
    bpy.ops.ed.undo()
    settings = bpy.context.scene.matcap_creator
    assert (settings.name, settings.material.shininess) == ("Clay", 6.0), "one undo takes the whole preset back"
    assert addon.blender.presets.menu_title(bpy.context.scene) == "Clay", "and the menu's title with it"
    # − acts on what the title says: Clay, a shipped preset, not the undone Toon.
    with pytest.raises(RuntimeError, match="'Clay' is a shipped preset"):
        bpy.ops.matcap.add_preset(remove_active=True)
    bpy.ops.wm.read_homefile(use_empty=True)
    assert addon.blender.presets.menu_title(bpy.context.scene) == "Presets", "File > New starts with no preset"
    with pytest.raises(RuntimeError, match="No preset chosen"):
        bpy.ops.matcap.add_preset(remove_active=True)


def test_baking_presets_one_after_another_keeps_one_matcap_per_preset(addon, scene, user_matcaps):
    installed = {}
    for stem in ("clay", "toon", "clay", "toon"):
        bpy.ops.matcap.apply_preset(filepath=shipped(addon, stem))
        bpy.ops.matcap.bake_and_apply()
        installed[stem] = scene.matcap_creator.installed_name
    assert installed["clay"].startswith("mcc_clay_") and installed["toon"].startswith("mcc_toon_")
    owners = {addon.core.naming.parse(name).owner for name in installed.values()}
    assert len(owners) == 2, "each preset's matcap is its own"
    on_disk = sorted(p.name for p in user_matcaps.iterdir() if getattr(addon.core.naming.parse(p.name), "owner", None) in owners)
    assert on_disk == sorted(installed.values()), "one version each: the re-bakes replaced their own"


def test_a_preset_that_fails_is_reported_and_does_not_become_the_title(addon, scene, user_presets):
    bpy.ops.matcap.apply_preset(filepath=shipped(addon, "toon"))
    broken = user_presets / "Broken.py"
    broken.write_text(addon.core.presets.preset_text('{"size": 0}'))
    with pytest.raises(RuntimeError, match=r"Preset 'Broken' failed: .*size: "):
        bpy.ops.matcap.apply_preset(filepath=str(broken))
    assert addon.blender.presets.menu_title(scene) == "Toon"
    assert scene.matcap_creator.name == "Toon"


def test_removing_a_shipped_preset_says_why_it_cannot(addon, scene):
    bpy.ops.matcap.apply_preset(filepath=shipped(addon, "clay"))
    with pytest.raises(RuntimeError, match="'Clay' is a shipped preset: it cannot be removed"):
        bpy.ops.matcap.add_preset(remove_active=True)
    assert os.path.exists(shipped(addon, "clay"))
    assert addon.blender.presets.menu_title(scene) == "Clay"


def test_remove_takes_the_chosen_user_preset_not_a_shipped_one_of_the_same_name(addon, scene, user_presets):
    # A user's "Clay" made before user presets got their own file names.
    mine = user_presets / "Clay.py"
    mine.write_text(addon.core.presets.preset_text('{"material": {"shininess": 12}}'))
    assert addon.blender.presets.preset_name(str(mine)) == "Clay (user)"
    bpy.ops.matcap.apply_preset(filepath=str(mine))
    assert scene.matcap_creator.name == "Clay (user)"
    assert bpy.ops.matcap.add_preset(remove_active=True) == {"FINISHED"}
    assert not mine.exists() and os.path.exists(shipped(addon, "clay"))
    assert addon.blender.presets.menu_title(scene) == "Presets"
    with pytest.raises(RuntimeError, match="No preset chosen"):
        bpy.ops.matcap.add_preset(remove_active=True)


def test_a_user_preset_named_like_a_shipped_one_gets_its_own_file_and_batch_output(addon, scene, user_presets, tmp_path):
    assert bpy.ops.matcap.add_preset(name="Clay") == {"FINISHED"}
    (mine,) = [p for p in addon.blender.presets.preset_files() if not addon.core.presets.is_shipped(p)]
    assert os.path.basename(mine) == "Clay_user.py"
    assert addon.blender.presets.menu_title(scene) == addon.blender.presets.preset_name(mine) != "Clay"
    out = tmp_path / "presets"
    assert addon.cli.batch.execute(["presets", "--out", str(out), "--size", "16", "--format", "png"]) == 0
    assert {p.name for p in out.iterdir()} >= {"clay.png", "clay_user.png"}


def test_a_user_preset_copied_in_under_a_shipped_name_still_bakes_in_batch(addon, scene, user_presets, tmp_path):
    (user_presets / "Clay.py").write_text(addon.core.presets.preset_text('{"size": 16}'))
    out = tmp_path / "presets"
    assert addon.cli.batch.execute(["presets", "--out", str(out), "--format", "png"]) == 0
    assert {"clay.png", "clay_user.png"} <= {p.name for p in out.iterdir()}


def test_preset_recipes_are_read_without_running_them(addon, tmp_path):
    for path in addon.blender.presets.preset_files():
        matcap_native.normalize_recipe(addon.core.presets.read_preset(path))
    stray = tmp_path / "stray.py"
    stray.write_text("print('hello')\n")
    try:
        addon.core.presets.read_preset(str(stray))
    except ValueError as error:
        assert "not a MatCap Creator preset" in str(error)
    else:
        raise AssertionError("a file without a recipe is not a preset")


def test_batch_bakes_every_preset(addon, tmp_path, capsys):
    out = tmp_path / "presets"
    assert addon.cli.batch.execute(["presets", "--out", str(out), "--size", "32", "--format", "png"]) == 0
    assert {os.path.splitext(p.name)[0] for p in out.iterdir()} >= SHIPPED
    assert capsys.readouterr().out.count("\n") >= len(SHIPPED)


def test_apply_recipe_reports_a_bad_recipe_and_changes_nothing(addon, scene):
    settings = addon.blender.bake_service.settings_of(scene)
    settings.material.shininess = 55.0
    with pytest.raises(RuntimeError, match=r"^Error: size: "):
        bpy.ops.matcap.apply_recipe(recipe='{"size": 0, "material": {"shininess": 2}}')
    assert settings.material.shininess == 55.0
    assert bpy.ops.matcap.apply_recipe(recipe='{"material": {"shininess": 2}}') == {"FINISHED"}
    assert settings.material.shininess == 2.0


def _thumbnail(addon, path):
    size = addon.blender.presets.THUMBNAIL_SIZE
    (shown,) = addon.blender.presets.thumbnails([path], bpy.context.scene.matcap_creator.preview_shape).values()
    return np.array(shown.image_pixels_float[:], dtype=np.float32).reshape(size, size, 4)


def test_each_preset_has_a_thumbnail_of_its_matcap_as_the_preview_shows_it(addon, scene, user_presets, monkeypatch):
    scene.view_settings.view_transform = "Standard"  # compared with the sRGB-encoded bake below
    broken = user_presets / "Broken.py"
    broken.write_text(addon.core.presets.preset_text('{"texture": {"image": "/no/such/texture.png"}}'))
    paths = addon.blender.presets.preset_files()
    size = addon.blender.presets.THUMBNAIL_SIZE
    shown = addon.blender.presets.thumbnails(paths, "SPHERE")
    # The one that cannot bake has none (choosing it reports why).
    assert shown[str(broken)] is None
    assert all(shown[p].image_size[:] == (size, size) for p in paths if p != str(broken))
    # Bare (Preview On: Sphere): the preset's matcap itself, baked natively as the preview bakes.
    clay = shipped(addon, "clay")
    recipe = json.loads(matcap_native.normalize_recipe(addon.core.presets.read_preset(clay)))
    baked = matcap_native.bake({**recipe, "size": size, "samples": addon.blender.preview.SAMPLES}).combined
    # (Icons hold 8-bit values.)
    np.testing.assert_allclose(_thumbnail(addon, clay)[::-1, :, :3], matcap_native.linear_to_srgb(baked), atol=0.51 / 255)
    sphere = _thumbnail(addon, clay).copy()
    # Asked again, it bakes nothing that has not changed.
    bakes = []
    real_bake = matcap_native.bake
    monkeypatch.setattr(matcap_native, "bake", lambda *a, **k: bakes.append(1) or real_bake(*a, **k))
    addon.blender.presets.thumbnails(paths, "SPHERE")
    assert bakes == []
    # On Suzanne, as the sidebar's preview shows it: the background around a lit Suzanne.
    scene.matcap_creator.preview_shape = "SUZANNE"
    addon.blender.presets.thumbnails(paths, "SUZANNE")
    assert len(bakes) == len(paths), "every preset again, for its new look"
    suzanne = _thumbnail(addon, clay)
    assert abs(suzanne[2, 2, 0] - 0.2474) < 0.01 and suzanne[size // 2, size // 2, :3].max() > 0.3
    assert not np.allclose(suzanne, sphere)
    # An edited preset is baked again; the others are not.
    mine = user_presets / "Mine.py"
    mine.write_text(addon.core.presets.preset_text('{"material": {"shininess": 5}}'))
    before = _thumbnail(addon, str(mine)).copy()
    bakes.clear()
    mine.write_text(addon.core.presets.preset_text('{"material": {"shininess": 5, "diffuse": [1, 0, 0]}}'))
    os.utime(mine, ns=(os.stat(mine).st_atime_ns, os.stat(mine).st_mtime_ns + 10**9))
    addon.blender.presets.thumbnails(addon.blender.presets.preset_files(), "SUZANNE")
    assert len(bakes) == 1 and not np.allclose(_thumbnail(addon, str(mine)), before)
