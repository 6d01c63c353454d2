"""Paint to Image, Preview Render and Use Scene Lights."""

import math

import bpy
import matcap_native
import numpy as np
import pytest
import workbench


def test_paint_to_image_makes_a_float_image_the_right_way_up(scene, addon):
    settings = addon.blender.bake_service.settings_of(scene)
    settings.name = "painted"
    settings.texture_source = "PAINT"
    painting = settings.painting
    painting.width, painting.height, painting.background = 64, 32, (0.0, 0.0, 1.0)
    shape = painting.shapes.add()
    shape.type, shape.position, shape.radius, shape.color = "CIRCLE", (32.0, 4.0), 3.0, (1.0, 0.0, 0.0)
    assert bpy.ops.matcap.paint_to_image(pack=True) == {"FINISHED"}
    image = bpy.data.images["painted texture"]
    assert tuple(image.size) == (64, 32) and image.is_float and image.packed_file is not None
    pixels = np.empty(64 * 32 * 4, dtype=np.float32)
    image.pixels.foreach_get(pixels)
    rows = pixels.reshape(32, 64, 4)[::-1]  # row 0 = the canvas's top
    assert rows[3, 31, 0] > 0.9 and rows[28, 31, 2] > 0.9, "the dot near the top stays at the top"
    # Painting again updates the same image.
    shape.color = (0.0, 1.0, 0.0)
    bpy.ops.matcap.paint_to_image()
    assert len([i for i in bpy.data.images if i.name.startswith("painted texture")]) == 1


def test_preview_render_renders_through_workbench_and_restores_the_scene(scene, addon):
    workbench.add_sphere(scene)
    scene.render.resolution_x = scene.render.resolution_y = 48
    scene.render.engine = "CYCLES"
    scene.matcap_creator.name = "preview"
    assert bpy.ops.matcap.preview_render() == {"FINISHED"}
    image = bpy.data.images["preview preview render"]
    assert tuple(image.size) == (48, 48)
    assert scene.render.engine == "CYCLES", "the scene's own settings come back"
    pixels = np.empty(48 * 48 * 4, dtype=np.float32)
    image.pixels.foreach_get(pixels)
    centre = pixels.reshape(48, 48, 4)[24, 24, :3]
    assert centre.sum() > 0.3, "the sphere is lit by the matcap"
    # Rendering changes neither the scene's shading nor any 3D view.
    scene.display.shading.light = "FLAT"
    views = [s.shading for screen in bpy.data.screens for a in screen.areas for s in a.spaces if s.type == "VIEW_3D"]
    for view in views:
        view.type = "WIREFRAME"
    assert bpy.ops.matcap.preview_render() == {"FINISHED"}
    assert scene.display.shading.light == "FLAT"
    assert views and all(v.type == "WIREFRAME" for v in views)


def test_preview_render_natively_matches_its_workbench_render(scene, addon):
    workbench.add_sphere(scene)
    scene.render.resolution_x = scene.render.resolution_y = 48
    scene.matcap_creator.name = "native"
    # Display values as they are, one sample a pixel: what the native image holds, encoded.
    scene.view_settings.view_transform = "Standard"
    scene.display.render_aa = "OFF"
    assert bpy.ops.matcap.preview_render() == {"FINISHED"}
    name = "native preview render"
    through_workbench = np.empty(48 * 48 * 4, dtype=np.float32)
    bpy.data.images[name].pixels.foreach_get(through_workbench)
    engine = scene.render.engine
    assert bpy.ops.matcap.preview_render(native=True) == {"FINISHED"}
    assert scene.render.engine == engine, "no render engine was touched"
    image = bpy.data.images[name]
    assert tuple(image.size) == (48, 48) and image.is_float
    native = np.empty(48 * 48 * 4, dtype=np.float32)
    image.pixels.foreach_get(native)
    # The Workbench render is an 8-bit PNG in display values; on the sphere both agree to a
    # few code values.
    on_sphere = workbench.sphere_normals(48)[1][::-1].ravel()
    encoded = matcap_native.linear_to_srgb(np.ascontiguousarray(native.reshape(-1, 4)[:, :3]))
    difference = np.abs(encoded - through_workbench.reshape(-1, 4)[:, :3])[on_sphere].max(axis=-1)
    assert np.mean(difference <= 3 / 255) > 0.97, np.percentile(difference * 255, [50, 99])


def test_preview_render_needs_a_camera(scene):
    assert not bpy.ops.matcap.preview_render.poll()


def test_use_scene_lights_converts_sun_and_point_lights_to_view_space(scene, addon):
    workbench.add_sphere(scene)
    bpy.context.view_layer.objects.active = scene.objects["sphere"]
    sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", "SUN"))
    sun.data.energy, sun.data.color = 3.0, (1.0, 0.5, 0.25)
    sun.rotation_euler = (0.0, math.radians(90.0), 0.0)  # shines along −x: the light is at +x
    point = bpy.data.objects.new("point", bpy.data.lights.new("point", "POINT"))
    point.data.energy, point.location = 100.0, (0.0, 2.0, 0.0)
    for obj in (sun, point):
        scene.collection.objects.link(obj)
    bpy.context.view_layer.update()
    assert bpy.ops.matcap.use_scene_lights() == {"FINISHED"}
    recipe = addon.blender.bake_service.recipe_for_file(scene)
    directional, positional = recipe["lights"]
    # In Cycles' units over π (docs/conventions.md#scene-lights; tests/test_scene_lights.py
    # renders them): a sun's strength, a point's irradiance at the sphere's radius.
    assert directional["type"] == "directional" and directional["intensity"] == pytest.approx(3.0 / math.pi)
    np.testing.assert_allclose(directional["direction"], [1.0, 0.0, 0.0], atol=1e-6)
    np.testing.assert_allclose(directional["color"], [1.0, 0.5, 0.25], atol=1e-6)
    assert positional["type"] == "point" and positional["falloff"] == "inverse_square"
    np.testing.assert_allclose(positional["position"], [0.0, 2.0, 0.0], atol=1e-5)
    assert positional["intensity"] == pytest.approx(100.0 / (4 * math.pi * math.pi), rel=1e-5)


def test_use_scene_lights_without_lights_is_reported(scene):
    workbench.add_sphere(scene)
    with pytest.raises(RuntimeError, match="The scene renders no light that reaches the sphere"):
        bpy.ops.matcap.use_scene_lights()
