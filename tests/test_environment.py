"""Light from an environment (docs/conventions.md, Environment): the recipe's fields in the
scene properties, Blender's bundled world HDRIs by name, From World, the batch command, and
Cycles' mirror ball agreeing with the matcap on where the bright spots are."""

import json
import math
import os

import bpy
import matcap_native
import numpy as np
import pytest
from mathutils import Euler, Matrix, Vector


def normalized(recipe) -> dict:
    return json.loads(matcap_native.normalize_recipe(recipe))


@pytest.fixture
def worlds_folder(addon):
    """Blender's folder of world HDRIs, which the add-on gave the native layer; given back to
    it after a test that sets another."""
    yield addon.blender.worlds.folder()
    matcap_native.set_worlds_folder(addon.blender.worlds.folder())


def baked(recipe) -> np.ndarray:
    return np.asarray(matcap_native.bake({"size": 16, **recipe}).combined)


def test_blender_ships_the_world_hdris_a_recipe_may_name(worlds_folder):
    names = matcap_native.world_names()
    assert {"forest.exr", "sunset.exr", "studio.exr", "city.exr"} <= set(names)
    assert names == sorted(n for n in os.listdir(worlds_folder) if n.endswith((".exr", ".hdr"))), "the add-on gave Blender's folder"
    matcap_native.set_worlds_folder("/no/such/folder")
    assert matcap_native.world_names() == []


def test_a_world_name_bakes_blenders_file_and_an_unknown_one_is_refused(worlds_folder):
    by_name = baked({"environment": {"world": "forest.exr", "strength": 2.0}})
    by_file = baked({"environment": {"image": os.path.join(worlds_folder, "forest.exr"), "strength": 2.0}})
    np.testing.assert_array_equal(by_name, by_file)
    with pytest.raises(matcap_native.RecipeError, match=r"^environment.world: Blender has no studio-light world HDRI 'moon.exr' \(it has city.exr, "):
        baked({"environment": {"world": "moon.exr"}})
    matcap_native.set_worlds_folder(None)
    with pytest.raises(ValueError, match=r"^environment.world: \"forest.exr\" names one of Blender's bundled world HDRIs, but no folder of them is set"):
        baked({"environment": {"world": "forest.exr"}})


def test_a_world_name_is_matched_whatever_its_case_and_picked_from_a_menu(worlds_folder, scene):
    np.testing.assert_array_equal(baked({"environment": {"world": "Forest.EXR"}}), baked({"environment": {"world": "forest.exr"}}))
    # The field's menu lists the bundled worlds and takes no other text.
    settings = scene.matcap_creator
    search = type(settings).__annotations__["environment_world"].keywords
    assert search["search"](settings, bpy.context, "") == matcap_native.world_names()
    assert search["search_options"] == {"SORT"}


@pytest.mark.parametrize("environment", [
    {"world": "city.exr", "strength": 0.5, "rotation": [0.0, 10.0, 200.0]},
    {"image": "/tmp/sky.hdr", "strength": 3.0, "rotation": [45.0, 0.0, -30.0]},
])
def test_the_environment_round_trips_through_the_properties(addon, scene, environment):
    settings = scene.matcap_creator
    sent = normalized({"environment": environment})
    addon.core.recipe_convert.from_recipe(settings, sent)
    back = normalized(addon.core.recipe_convert.to_recipe(settings))["environment"]
    assert back.keys() == sent["environment"].keys()
    assert back["strength"] == pytest.approx(environment["strength"])
    assert back["rotation"] == pytest.approx(environment["rotation"], abs=1e-4)
    assert back.get("world") == environment.get("world") and back.get("image") == environment.get("image")
    addon.core.recipe_convert.from_recipe(settings, normalized({}))
    assert settings.environment_source == "NONE" and "environment" not in normalized(addon.core.recipe_convert.to_recipe(settings))


def test_a_scene_bakes_lit_by_a_bundled_world(addon, scene):
    settings = addon.blender.bake_service.settings_of(scene)
    settings.size = 64
    unlit = addon.blender.bake_service.bake_scene(scene).combined
    settings.environment_source, settings.environment_world = "WORLD", "sunset.exr"
    assert addon.blender.bake_service.recipe_for_file(scene)["environment"]["world"] == "sunset.exr", "saved recipes keep the name"
    lit = addon.blender.bake_service.bake_scene(scene).combined
    assert np.isfinite(lit).all() and (lit > unlit).mean() > 0.95
    settings.environment_world = "moon.exr"
    with pytest.raises(ValueError, match="environment.world: Blender has no"):
        addon.blender.bake_service.bake_scene(scene)


def _world_with_image(path, rotation=None, vector_type="POINT"):
    world = bpy.data.worlds.new("Sky")
    if bpy.app.version < (5, 0):
        world.use_nodes = True
    nodes, links = world.node_tree.nodes, world.node_tree.links
    texture = nodes.new("ShaderNodeTexEnvironment")
    texture.image = bpy.data.images.load(path, check_existing=True)
    background = next(n for n in nodes if n.type == "BACKGROUND")
    links.new(texture.outputs["Color"], background.inputs["Color"])
    if rotation is not None:
        mapping = nodes.new("ShaderNodeMapping")
        mapping.vector_type = vector_type
        mapping.inputs["Rotation"].default_value = rotation
        coordinates = nodes.new("ShaderNodeTexCoord")
        links.new(coordinates.outputs["Generated"], mapping.inputs["Vector"])
        links.new(mapping.outputs["Vector"], texture.inputs["Vector"])
    return world


def test_from_world_takes_the_scene_worlds_image_and_its_mapping_rotation(addon, scene):
    settings = addon.blender.bake_service.settings_of(scene)
    sunset = os.path.join(addon.blender.worlds.folder(), "sunset.exr")
    for vector_type, expected in (("POINT", (0.0, 0.0, 30.0)), ("TEXTURE", (0.0, 0.0, -30.0))):
        scene.world = _world_with_image(sunset, (0.0, 0.0, math.radians(30.0)), vector_type)
        assert bpy.ops.matcap.from_world(source="SCENE") == {"FINISHED"}
        assert settings.environment_source == "FILE" and settings.environment_image == sunset
        assert [math.degrees(a) for a in settings.environment_rotation] == pytest.approx(expected, abs=1e-4)
    assert addon.blender.bake_service.bake_scene(scene).size == settings.size


def test_from_world_without_an_image_is_a_report_that_changes_nothing(addon, scene):
    settings = addon.blender.bake_service.settings_of(scene)
    scene.world = bpy.data.worlds.new("Plain")
    assert bpy.ops.matcap.from_world(source="SCENE") == {"CANCELLED"}
    assert settings.environment_source == "NONE"


def test_from_world_picks_a_bundled_hdri_by_name(addon, scene):
    assert bpy.ops.matcap.from_world(source="forest.exr") == {"FINISHED"}
    settings = scene.matcap_creator
    assert (settings.environment_source, settings.environment_world) == ("WORLD", "forest.exr")
    assert tuple(settings.environment_rotation) == pytest.approx((0.0, 0.0, 0.0), abs=1e-6), "headless: the front view"


def test_the_rotation_follows_the_view_it_is_taken_from(addon):
    # Right view (numpad 3): view x → world +Y, view y → world +Z, view z → world +X.
    right = Matrix(((0.0, 0.0, 1.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)))
    lookup = Euler((0.0, 0.0, math.radians(15.0)), "XYZ").to_matrix()
    rotation = Euler(addon.blender.worlds.environment_rotation(lookup, right), "XYZ").to_matrix()
    # The recipe's R·B must take view directions where the world's lookup does: lookup·V2W.
    for v in (Vector((1, 0, 0)), Vector((0, 1, 0)), Vector((0, 0, 1))):
        assert (rotation @ addon.blender.worlds.FRONT_VIEW @ v - lookup @ right @ v).length < 1e-6


def test_a_bundled_world_recipe_bakes_in_batch_with_a_warning_for_odd_images(addon, tmp_path, capsys):
    recipe = tmp_path / "sunset.json"
    recipe.write_text(json.dumps({"size": 32, "environment": {"world": "sunset.exr"}}))
    square = tmp_path / "square.png"
    bpy.data.images.new("square", 16, 16).save(filepath=str(square))
    odd = tmp_path / "odd.json"
    odd.write_text(json.dumps({"size": 32, "environment": {"image": "square.png"}}))
    out = tmp_path / "out"
    assert addon.cli.batch.execute(["bake", str(recipe), str(odd), "--out", str(out), "--format", "png"]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["odd.png", "sunset.png"]
    assert "[2/2] " in (err := capsys.readouterr().err) and "16×16, not 2:1" in err
    assert matcap_native.environment_warnings(os.path.join(addon.blender.worlds.folder(), "sunset.exr")) == ()


def test_cycles_mirror_ball_and_the_matcap_agree_on_where_the_bright_spots_are(addon, scene, tmp_path):
    """A mirror sphere rendered by Cycles in the sunset world from the front, orthographic,
    and our mirror-like environment matcap: the brightest directions match."""
    sunset = os.path.join(addon.blender.worlds.folder(), "sunset.exr")
    scene.world = _world_with_image(sunset)
    from workbench import add_sphere

    add_sphere(scene)
    mirror = bpy.data.materials.new("mirror")
    if bpy.app.version < (5, 0):
        mirror.use_nodes = True
    bsdf = next(n for n in mirror.node_tree.nodes if n.type == "BSDF_PRINCIPLED")
    bsdf.inputs["Metallic"].default_value, bsdf.inputs["Roughness"].default_value = 1.0, 0.0
    bsdf.inputs["Base Color"].default_value = (1.0, 1.0, 1.0, 1.0)
    scene.objects["sphere"].data.materials.append(mirror)
    # Blender's front view, orthographic, the sphere filling the frame.
    camera = scene.camera
    camera.data.ortho_scale = 2.0
    camera.location, camera.rotation_euler = (0.0, -5.0, 0.0), (math.radians(90.0), 0.0, 0.0)
    render = scene.render
    render.engine, render.resolution_x, render.resolution_y, render.resolution_percentage = "CYCLES", 96, 96, 100
    scene.cycles.samples, scene.cycles.use_denoising, scene.cycles.device = 16, False, "CPU"
    scene.view_settings.view_transform = "Standard"
    render.image_settings.file_format = "OPEN_EXR"
    render.filepath = str(tmp_path / "ball.exr")
    bpy.ops.render.render(write_still=True)
    shot = bpy.data.images.load(render.filepath)
    cycles = np.array(shot.pixels[:], dtype=np.float32).reshape(96, 96, 4)[::-1, :, :3].sum(axis=2)

    baked = matcap_native.bake({
        "size": 512, "lights": [], "ambient_light": [0, 0, 0],
        "material": {"ka": 0, "kd": 0, "ks": 1, "shininess": 1e5, "specular": [1, 1, 1]},
        "environment": {"image": sunset},
    }).combined.sum(axis=2)
    # The ball's pixel (x, y) shows normal m = 2·((x, y) + ½)/96 − 1 (orthographic, the
    # sphere filling the frame); the matcap shows it at (½ + 0.496·m)·512.
    coords = (np.arange(96) + 0.5) / 96 * 2.0 - 1.0
    mx, my = np.meshgrid(coords, -coords)
    inside = mx * mx + my * my < 0.9
    column = np.clip(((0.5 + 0.496 * mx) * 512).astype(int), 0, 511)
    row = np.clip(((0.5 - 0.496 * my) * 512).astype(int), 0, 511)
    ours = baked[row, column]

    def brightest(image):
        at = np.unravel_index(np.argmax(np.where(inside, image, -1.0)), image.shape)
        n = np.array([mx[at], my[at], math.sqrt(max(0.0, 1 - mx[at] ** 2 - my[at] ** 2))])
        return n, at

    (n_cycles, at_cycles), (n_ours, at_ours) = brightest(cycles), brightest(ours)
    angle = math.degrees(math.acos(min(1.0, float(n_cycles @ n_ours))))
    print(f"brightest: Cycles {at_cycles}, ours {at_ours}, {angle:.2f}° apart")
    assert angle < 4.0, f"Cycles' brightest pixel {at_cycles}, ours {at_ours}: {angle:.1f}° apart"
    # And the whole reflection agrees, in log light (the sun dominates a linear comparison).
    correlation = np.corrcoef(np.log(cycles[inside] + 1e-3), np.log(ours[inside] + 1e-3))[0, 1]
    print(f"log-light correlation {correlation:.4f}")
    assert correlation > 0.97, correlation


def test_bake_and_apply_warns_of_an_environment_image_that_is_not_2_to_1(addon, scene, user_matcaps, tmp_path, capfd):
    square = tmp_path / "square.png"
    bpy.data.images.new("square", 16, 16).save(filepath=str(square))
    settings = scene.matcap_creator
    settings.environment_source, settings.environment_image = "FILE", str(square)
    assert bpy.ops.matcap.bake_and_apply() == {"FINISHED"}
    assert "16×16, not 2:1" in capfd.readouterr().out
    settings.environment_source, settings.environment_world = "WORLD", "sunset.exr"
    assert bpy.ops.matcap.bake_and_apply() == {"FINISHED"}
    assert "not 2:1" not in capfd.readouterr().out
