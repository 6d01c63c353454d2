"""Presets: six shipped ones that bake visibly distinct matcaps, user presets, batch."""

import itertools
import os

import bpy
import matcap_native
import numpy as np
import pytest

SHIPPED = {"clay", "glossy_plastic", "brushed_metal", "rim_light", "toon", "skin"}


def baked_preset(addon, scene, path):
    assert bpy.ops.script.execute_preset(filepath=path, menu_idname="MATCAP_MT_presets") == {"FINISHED"}
    scene.matcap_creator.size = 96
    return matcap_native.bake(addon.operators.recipe_of(scene)).combined


def test_shipped_presets_apply_and_bake_visibly_distinct_matcaps(addon, scene):
    files = {os.path.splitext(os.path.basename(p))[0]: p for p in addon.presets.preset_files()}
    assert SHIPPED <= files.keys()
    images = {name: baked_preset(addon, scene, files[name]) for name in sorted(SHIPPED)}
    for a, b in itertools.combinations(sorted(images), 2):
        difference = np.abs(images[a] - images[b]).mean()
        assert difference > 0.02, f"{a} and {b} look alike (mean |Δ| {difference:.4f})"
    assert bpy.types.MATCAP_MT_presets.bl_label == "toon", "the menu shows the last preset chosen"


def test_users_add_their_own_presets(addon, scene):
    settings = addon.operators.settings_of(scene)
    settings.material.shininess = 321.0
    assert bpy.ops.matcap.add_preset(name="My Look") == {"FINISHED"}
    (mine,) = [p for p in addon.presets.preset_files() if p.endswith("My_Look.py")]
    settings.material.shininess = 1.0
    bpy.ops.script.execute_preset(filepath=mine, menu_idname="MATCAP_MT_presets")
    assert settings.material.shininess == 321.0
    os.remove(mine)


def test_preset_recipes_are_read_without_running_them(addon, tmp_path):
    for path in addon.presets.preset_files():
        matcap_native.normalize_recipe(addon.presets.read_preset(path))
    stray = tmp_path / "stray.py"
    stray.write_text("print('hello')\n")
    try:
        addon.presets.read_preset(str(stray))
    except ValueError as error:
        assert "not a MatCap Creator preset" in str(error)
    else:
        raise AssertionError("a file without a recipe is not a preset")


def test_batch_bakes_every_preset(addon, tmp_path, capsys):
    out = tmp_path / "presets"
    assert addon.batch.execute(["presets", "--out", str(out), "--size", "32", "--format", "png"]) == 0
    assert {os.path.splitext(p.name)[0] for p in out.iterdir()} >= SHIPPED
    assert capsys.readouterr().out.count("\n") >= len(SHIPPED)


def test_apply_recipe_reports_a_bad_recipe_and_changes_nothing(addon, scene):
    settings = addon.operators.settings_of(scene)
    settings.material.shininess = 55.0
    with pytest.raises(RuntimeError, match=r"^Error: size: "):
        bpy.ops.matcap.apply_recipe(recipe='{"size": 0, "material": {"shininess": 2}}')
    assert settings.material.shininess == 55.0
    assert bpy.ops.matcap.apply_recipe(recipe='{"material": {"shininess": 2}}') == {"FINISHED"}
    assert settings.material.shininess == 2.0
