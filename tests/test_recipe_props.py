"""The recipe as scene properties: defaults, conversion both ways, recipe files, .blend files."""

import json

import bpy
import matcap_native
import pytest

FULL = {
    "size": 300,
    "samples": 3,
    "rotation": [10.0, -20.0, 30.0],
    "flip": True,
    "material": {"ka": 0.5, "kd": 0.9, "ks": 0.7, "shininess": 120.0, "ambient": [0.1, 0.2, 0.3], "diffuse": [0.7, 0.5, 0.3], "specular": [1.0, 0.9, 0.8]},
    "ambient_light": [0.02, 0.03, 0.04],
    "lights": [
        {"type": "directional", "direction": [-1.0, 1.0, 0.5], "color": [1.0, 0.5, 0.25], "intensity": 2.0},
        {"type": "point", "position": [0.5, -2.0, 3.0], "color": [0.25, 0.5, 1.0], "intensity": 0.5},
    ],
    "texture": {"paint": {
        "width": 256, "height": 128, "background": [0.2, 0.3, 0.4], "interpolation": "linear", "image": None,
        "shapes": [
            {"type": "point", "position": [10.0, 20.0], "size": 6.0, "color": [1.0, 0.0, 0.0], "round": False, "opacity": 0.5},
            {"type": "triangle", "points": [[1.0, 2.0], [30.0, 4.0], [5.0, 60.0]], "colors": [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], "opacity": 1.0},
            {"type": "circle", "center": [100.0, 64.0], "radius": 20.0, "color": [1.0, 1.0, 0.0], "edge_color": [0.0, 0.0, 0.0], "softness": 0.5, "opacity": 0.75},
            {"type": "sphere_circle", "longitude": 30.0, "latitude": 60.0, "angular_radius": 12.0, "color": [0.0, 1.0, 1.0], "softness": 0.0, "opacity": 1.0},
        ]}},
}


def normalized(recipe) -> dict:
    return json.loads(matcap_native.normalize_recipe(recipe))


def assert_same_recipe(a: dict, b: dict):
    """Equal up to the float32 precision of Blender properties."""
    def close(x, y, at):
        if isinstance(x, dict):
            assert x.keys() == y.keys(), at
            for k in x:
                close(x[k], y[k], f"{at}.{k}")
        elif isinstance(x, list):
            assert len(x) == len(y), at
            for i, (u, v) in enumerate(zip(x, y)):
                close(u, v, f"{at}[{i}]")
        elif isinstance(x, float):
            assert y == pytest.approx(x, rel=1e-5, abs=1e-5), at
        else:
            assert x == y, at
    close(normalized(a), normalized(b), "recipe")


def test_an_untouched_scene_bakes_the_default_recipe(scene, addon):
    recipe = addon.operators.recipe_of(scene)
    assert_same_recipe(recipe, json.loads(matcap_native.default_recipe()))
    # The default lights are added once, not on every use.
    addon.operators.recipe_of(scene)
    assert len(scene.matcap_creator.lights) == 2


def test_a_recipe_survives_the_properties_both_ways(scene, addon):
    settings = scene.matcap_creator
    addon.recipe_convert.from_recipe(settings, normalized(FULL))
    assert settings.texture_source == "PAINT" and len(settings.painting.shapes) == 4
    assert_same_recipe(addon.recipe_convert.to_recipe(settings), FULL)


def test_recipe_files_save_and_load(scene, addon, tmp_path):
    settings = scene.matcap_creator
    addon.recipe_convert.from_recipe(settings, normalized(FULL))
    path = tmp_path / "look.json"
    assert bpy.ops.matcap.save_recipe(filepath=str(path)) == {"FINISHED"}
    assert_same_recipe(json.loads(path.read_text()), FULL)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["look.json"], "no temporary file left"
    settings.material.shininess = 3.0
    settings.lights.clear()
    assert bpy.ops.matcap.load_recipe(filepath=str(path)) == {"FINISHED"}
    assert_same_recipe(addon.recipe_convert.to_recipe(settings), FULL)


def test_a_bad_recipe_file_is_reported_and_changes_nothing(scene, addon, tmp_path):
    settings = addon.operators.settings_of(scene)
    settings.material.shininess = 77.0
    bad = tmp_path / "bad.json"
    bad.write_text('{"material": {"shininess": -4}}')
    with pytest.raises(RuntimeError, match=r"material\.shininess: "):
        bpy.ops.matcap.load_recipe(filepath=str(bad))
    assert settings.material.shininess == 77.0


def test_the_recipe_is_saved_with_the_blend_file(scene, addon, tmp_path):
    addon.recipe_convert.from_recipe(scene.matcap_creator, normalized(FULL))
    blend = tmp_path / "scene.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    bpy.ops.wm.read_homefile(use_empty=True)
    assert len(bpy.context.scene.matcap_creator.lights) == 0
    bpy.ops.wm.open_mainfile(filepath=str(blend))
    assert_same_recipe(addon.operators.recipe_of(bpy.context.scene), FULL)
