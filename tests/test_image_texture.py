"""An Image datablock as the texture: baked from its pixels as Blender holds them."""

import json

import bpy
import matcap_native
import numpy as np
import preview_driver
import pytest


def pattern(width=64, height=32):
    """RGBA rows from the bottom (Blender's order): red rises to the right, green to the top."""
    x = (np.arange(width) + 0.5) / width
    y = (np.arange(height) + 0.5) / height
    rgba = np.ones((height, width, 4), np.float32)
    rgba[..., 0] = x[None, :]
    rgba[..., 1] = y[:, None]
    rgba[..., 2] = 0.25
    return rgba


def byte_image(name, tmp_path, colorspace="sRGB"):
    image = bpy.data.images.new(name, 64, 32, alpha=True, float_buffer=False)
    image.pixels.foreach_set(pattern().ravel())
    image.filepath_raw = str(tmp_path / f"{name}.png")
    image.file_format = "PNG"
    image.save()
    # Saving resets the colour space to the file's default.
    image.colorspace_settings.name = colorspace
    return image


def use_image(scene, addon, image):
    settings = addon.blender.bake_service.settings_of(scene)
    settings.size, settings.sampling, settings.samples = 64, "FIXED", 2
    settings.texture_source = "IMAGE"
    settings.image = image
    return settings


def test_an_image_bakes_as_its_file_does_until_it_is_painted(scene, addon, tmp_path):
    image = byte_image("tex", tmp_path)
    settings = use_image(scene, addon, image)
    from_image = addon.blender.bake_service.bake_scene(scene).diffuse
    settings.texture_source = "FILE"
    settings.image_path = image.filepath_raw
    from_file = addon.blender.bake_service.bake_scene(scene).diffuse
    np.testing.assert_allclose(from_image, from_file, atol=1e-6)
    # The top of the texture is the north pole: green (rising upwards) is larger at the top.
    assert from_image[8, 32, 1] > from_image[56, 32, 1]
    # Unsaved painting counts: the bake follows the pixels, not the file.
    pixels = pattern()
    pixels[..., 2] = 1.0
    image.pixels.foreach_set(pixels.ravel())
    settings.texture_source = "IMAGE"
    painted = addon.blender.bake_service.bake_scene(scene).diffuse
    assert painted[32, 32, 2] > 2 * from_file[32, 32, 2]


def test_float_and_non_color_images_are_linear(scene, addon, tmp_path):
    linear = pattern()
    expected = matcap_native.bake({"size": 64, "samples": 2}, texture=np.ascontiguousarray(linear[::-1, :, :3])).diffuse
    floats = bpy.data.images.new("float", 64, 32, alpha=True, float_buffer=True)
    floats.pixels.foreach_set(linear.ravel())
    use_image(scene, addon, floats)
    np.testing.assert_allclose(addon.blender.bake_service.bake_scene(scene).diffuse, expected, atol=1e-6)
    data = byte_image("data", tmp_path, colorspace="Non-Color")
    use_image(scene, addon, data)
    # 8-bit quantisation of the pattern: within half a code.
    np.testing.assert_allclose(addon.blender.bake_service.bake_scene(scene).diffuse, expected, atol=2.5e-3)


def test_recipe_files_refer_to_the_images_file(scene, addon, tmp_path):
    image = byte_image("tex", tmp_path)
    use_image(scene, addon, image)
    path = tmp_path / "look.json"
    assert bpy.ops.matcap.save_recipe(filepath=str(path)) == {"FINISHED"}
    assert json.loads(path.read_text())["texture"] == {"image": image.filepath_raw}
    generated = bpy.data.images.new("generated", 8, 8)
    use_image(scene, addon, generated)
    with pytest.raises(RuntimeError, match="texture: the Image 'generated' has no file"):
        bpy.ops.matcap.save_recipe(filepath=str(tmp_path / "other.json"))
    assert not (tmp_path / "other.json").exists()
    presets_before = addon.blender.presets.preset_files()
    with pytest.raises(RuntimeError, match="texture: the Image 'generated' has no file"):
        bpy.ops.matcap.add_preset(name="Generated Look")
    assert addon.blender.presets.preset_files() == presets_before, "no preset written"
    # A generated image still bakes: from its pixels.
    assert bpy.ops.matcap.bake_and_apply() == {"FINISHED"}


def test_a_missing_or_undecodable_image_is_reported(scene, addon, tmp_path):
    settings = use_image(scene, addon, None)
    with pytest.raises(RuntimeError, match="texture: pick an Image"):
        bpy.ops.matcap.bake_and_apply()
    image = byte_image("log", tmp_path, colorspace="Filmic Log" if "Filmic Log" in _spaces() else "AgX Log")
    settings.image = image
    with pytest.raises(RuntimeError, match="texture: the Image 'log' is in colour space"):
        bpy.ops.matcap.bake_and_apply()
    assert settings.installed_name == ""


def _spaces():
    return {item.identifier for item in bpy.types.ColorManagedInputColorspaceSettings.bl_rna.properties["name"].enum_items}


def test_the_preview_follows_the_image(scene, addon):
    scene.view_settings.view_transform = "Standard"  # the preview's values below are sRGB-encoded
    preview = addon.blender.preview
    red = bpy.data.images.new("red", 16, 8, float_buffer=True)
    red.pixels.foreach_set(np.tile([1.0, 0.0, 0.0, 1.0], 16 * 8).astype(np.float32))
    use_image(scene, addon, red)
    preview_driver.run(preview)
    shown = preview.pixels().reshape(preview.SIZE, preview.SIZE, 4)
    centre = shown[preview.SIZE // 2, preview.SIZE // 2]
    assert preview.error == "" and centre[0] > 0.3 and centre[1] < 0.1 and centre[2] < 0.1
    scene.matcap_creator.image = None
    preview_driver.run(preview)
    assert preview.error.startswith("texture: pick an Image")


def test_picking_an_image_refreshes_the_preview_and_is_saved_with_the_blend(scene, addon, tmp_path):
    preview = addon.blender.preview
    image = byte_image("tex", tmp_path)
    settings = use_image(scene, addon, None)
    preview_driver.unschedule(preview)
    settings.image = image
    assert bpy.app.timers.is_registered(preview.tick)
    blend = tmp_path / "scene.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    bpy.ops.wm.read_homefile(use_empty=True)
    bpy.ops.wm.open_mainfile(filepath=str(blend))
    settings = bpy.context.scene.matcap_creator
    assert settings.texture_source == "IMAGE" and settings.image.name == "tex"
    assert addon.blender.bake_service.bake_scene(bpy.context.scene).size == 64
