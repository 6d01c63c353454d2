"""The recipe as scene properties: defaults, conversion both ways, recipe files, .blend files."""

import json
import math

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
    recipe = addon.blender.bake_service.recipe_for_file(scene)
    assert_same_recipe(recipe, json.loads(matcap_native.default_recipe()))
    # The default lights are added once, not on every use.
    addon.blender.bake_service.recipe_for_file(scene)
    assert len(scene.matcap_creator.lights) == 2


def test_a_recipe_survives_the_properties_both_ways(scene, addon):
    settings = scene.matcap_creator
    addon.core.recipe_convert.from_recipe(settings, normalized(FULL))
    assert settings.texture_source == "PAINT" and len(settings.painting.shapes) == 4
    assert_same_recipe(addon.core.recipe_convert.to_recipe(settings), FULL)


def test_recipe_files_save_and_load(scene, addon, tmp_path):
    settings = scene.matcap_creator
    addon.core.recipe_convert.from_recipe(settings, normalized(FULL))
    path = tmp_path / "look.json"
    assert bpy.ops.matcap.save_recipe(filepath=str(path)) == {"FINISHED"}
    assert_same_recipe(json.loads(path.read_text()), FULL)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["look.json"], "no temporary file left"
    settings.material.shininess = 3.0
    settings.lights.clear()
    assert bpy.ops.matcap.load_recipe(filepath=str(path)) == {"FINISHED"}
    assert_same_recipe(addon.core.recipe_convert.to_recipe(settings), FULL)


def test_a_saved_recipe_holds_the_decimals_typed_not_float32_noise(scene, addon, tmp_path):
    settings = scene.matcap_creator
    addon.core.recipe_convert.from_recipe(settings, normalized(FULL))
    path = tmp_path / "look.json"
    assert bpy.ops.matcap.save_recipe(filepath=str(path)) == {"FINISHED"}
    text = path.read_text()
    saved = json.loads(text)
    assert saved["material"]["kd"] == 0.9 and saved["material"]["diffuse"] == [0.7, 0.5, 0.3]
    assert saved["ambient_light"] == [0.02, 0.03, 0.04] and saved["lights"][0]["color"] == [1.0, 0.5, 0.25]
    assert "0.8999999761581421" not in text and "0.699999988079071" not in text and "0.0299999" not in text
    # The decimals are the same float32s: reading the file back changes no property.
    before = addon.core.recipe_convert.to_recipe(settings)
    assert bpy.ops.matcap.load_recipe(filepath=str(path)) == {"FINISHED"}
    assert addon.core.recipe_convert.to_recipe(settings) == before
    assert [settings.material.kd, *settings.material.diffuse] == [pytest.approx(v, abs=0) for v in
                                                                 (0.8999999761581421, 0.699999988079071, 0.5, 0.30000001192092896)]


def test_a_bad_recipe_file_is_reported_and_changes_nothing(scene, addon, tmp_path):
    settings = addon.blender.bake_service.settings_of(scene)
    settings.material.shininess = 77.0
    bad = tmp_path / "bad.json"
    bad.write_text('{"material": {"shininess": -4}}')
    with pytest.raises(RuntimeError, match=r"material\.shininess: "):
        bpy.ops.matcap.load_recipe(filepath=str(bad))
    assert settings.material.shininess == 77.0


def test_the_recipe_is_saved_with_the_blend_file(scene, addon, tmp_path):
    addon.core.recipe_convert.from_recipe(scene.matcap_creator, normalized(FULL))
    blend = tmp_path / "scene.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    bpy.ops.wm.read_homefile(use_empty=True)
    assert len(bpy.context.scene.matcap_creator.lights) == 2, "a new file's scene has the default lights"
    bpy.ops.wm.open_mainfile(filepath=str(blend))
    assert_same_recipe(addon.blender.bake_service.recipe_for_file(bpy.context.scene), FULL)


def test_angles_are_stored_in_radians_and_shown_in_degrees(addon):
    shape = addon.blender.properties.MATCAP_PG_shape.bl_rna.properties
    light = addon.blender.properties.MATCAP_PG_light.bl_rna.properties
    settings = addon.blender.properties.MATCAP_PG_settings.bl_rna.properties
    limits = {"longitude": math.radians(1e6), "latitude": math.pi / 2, "angular_radius": math.pi}
    for name, limit in limits.items():
        assert shape[name].subtype == "ANGLE", name
        low = 0.0 if name == "angular_radius" else -limit
        assert (shape[name].hard_min, shape[name].hard_max) == pytest.approx((low, limit), rel=1e-6), name
    assert settings["rotation"].subtype == "EULER"
    # Canvas pixels are 2-D and have no scene unit; the point light is in 3-D view space.
    assert {shape[n].subtype for n in ("position", "point_b", "point_c")} == {"COORDINATES"}
    assert (light["position"].subtype, light["direction"].subtype) == ("XYZ", "DIRECTION")


@pytest.mark.parametrize("degrees", [(30.0, 60.0, 12.0), (-1e6, -90.0, 0.0), (1e6, 90.0, 180.0), (725.5, -45.25, 0.5)])
def test_sphere_circle_angles_round_trip_in_degrees(scene, addon, degrees):
    names = ("longitude", "latitude", "angular_radius")
    painting = scene.matcap_creator.painting
    cap = {"type": "sphere_circle", **dict(zip(names, degrees)), "color": [1.0, 1.0, 1.0], "softness": 0.0, "opacity": 1.0}
    addon.core.recipe_convert.add_shape(painting, cap)
    shape = painting.shapes[0]
    assert [getattr(shape, n) for n in names] == pytest.approx([math.radians(d) for d in degrees], rel=1e-6)
    back = addon.core.recipe_convert.painting(painting)["shapes"][0]
    assert [back[n] for n in names] == pytest.approx(list(degrees), rel=1e-6)
    # At the limits too: 90° in a float32 of radians reads back a hair above 90°.
    matcap_native.normalize_recipe({"texture": {"paint": addon.core.recipe_convert.painting(painting)}})


def test_path_fields_declare_that_they_take_blend_relative_paths_where_blender_can(addon):
    classes = (*addon.blender.properties.classes, *addon.blender.preferences.classes)
    paths = {f"{cls.__name__}.{prop.identifier}": prop for cls in classes for prop in cls.bl_rna.properties
             if prop.type == "STRING" and prop.subtype in {"FILE_PATH", "DIR_PATH"}}
    assert paths.keys() == {"MATCAP_PG_painting.image_path", "MATCAP_PG_settings.image_path",
                            "MATCAP_PG_settings.environment_image", "MATCAP_AP_preferences.output_folder"}
    # The option, and the warning it silences, came with Blender 4.5 (measured on 4.4.0 and
    # 4.5.18): where Blender has it, every path field declares it.
    has_option = "is_path_supports_blend_relative" in bpy.types.StringProperty.bl_rna.properties
    assert has_option == (bpy.app.version >= (4, 5, 0))
    if has_option:
        assert [name for name, prop in paths.items() if not prop.is_path_supports_blend_relative] == []
    else:
        assert not any(hasattr(prop, "is_path_supports_blend_relative") for prop in paths.values())


def test_blend_relative_texture_paths_resolve_next_to_the_blend_file(scene, addon, tmp_path):
    image = bpy.data.images.new("tex", 8, 4)
    image.filepath_raw, image.file_format = str(tmp_path / "tex.png"), "PNG"
    image.save()
    bpy.ops.wm.save_as_mainfile(filepath=str(tmp_path / "scene.blend"))
    scene = bpy.context.scene
    settings = addon.blender.bake_service.settings_of(scene)
    settings.size, settings.texture_source, settings.image_path = 16, "FILE", "//tex.png"
    assert addon.blender.bake_service.recipe_for_file(scene)["texture"] == {"image": str(tmp_path / "tex.png")}
    addon.blender.bake_service.bake_scene(scene)
    settings.texture_source = "PAINT"
    settings.painting.use_image, settings.painting.image_path = True, "//tex.png"
    assert addon.blender.bake_service.recipe_for_file(scene)["texture"]["paint"]["image"] == str(tmp_path / "tex.png")
    assert bpy.ops.matcap.paint_to_image() == {"FINISHED"}


def test_sampling_is_adaptive_unless_fixed(scene, addon):
    settings = addon.blender.bake_service.settings_of(scene)
    assert settings.sampling == "ADAPTIVE"
    assert addon.blender.bake_service.recipe_for_file(scene)["samples"] == "adaptive"
    assert json.loads(matcap_native.normalize_recipe({}))["samples"] == "adaptive", "the native default"
    settings.sampling, settings.samples = "FIXED", 6
    assert addon.blender.bake_service.recipe_for_file(scene)["samples"] == 6
    addon.core.recipe_convert.from_recipe(settings, json.loads(matcap_native.normalize_recipe({"samples": "adaptive"})))
    assert settings.sampling == "ADAPTIVE"
    addon.core.recipe_convert.from_recipe(settings, json.loads(matcap_native.normalize_recipe({"samples": 4})))
    assert (settings.sampling, settings.samples) == ("FIXED", 4), "an old file's 4 keeps meaning 4×4"
