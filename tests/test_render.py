"""End to end: bake → install → Workbench render of a smooth sphere (orthographic, AA off,
Standard view transform), compared with what the conventions promise."""

import bpy
import matcap_native
import numpy as np
import pytest
import workbench

SIZE = 128


def install(addon, scene, recipe, name):
    result = matcap_native.bake(recipe)
    return result, addon.blender.studio.install(result, name, addon.blender.studio.owner_of(scene, create=True), scene)


@pytest.fixture
def sphere_scene(scene):
    workbench.add_sphere(scene)
    return scene


def test_light_from_the_upper_left_lights_the_upper_left(addon, sphere_scene):
    recipe = {"lights": [{"type": "directional", "direction": [-1, 1, 0.6]}], "ambient_light": [0, 0, 0]}
    _, name = install(addon, sphere_scene, recipe, "upper left")
    image = workbench.render(sphere_scene, name, SIZE)
    _, on_sphere = workbench.sphere_normals(SIZE)
    means = workbench.quadrant_means(image, on_sphere)
    assert max(means, key=means.get) == "upper left", means
    assert means["upper left"] > 2 * means["lower right"], means
    lum = np.where(on_sphere, image.sum(axis=-1), -1)
    row, col = np.unravel_index(np.argmax(lum), lum.shape)
    assert row < SIZE / 2 and col < SIZE / 2, (row, col)


def test_texture_left_half_of_the_front_shows_on_the_left(addon, sphere_scene, tmp_path):
    # u in [0.25, 0.5): the front's left half, red; u in [0.5, 0.75): its right half, blue.
    width, height = 64, 32
    texture = bpy.data.images.new("halves", width, height)
    pixels = np.zeros((height, width, 4), dtype=np.float32)
    pixels[..., 3] = 1.0
    pixels[:, : width // 2, 0] = 1.0
    pixels[:, width // 2 :, 2] = 1.0
    texture.pixels.foreach_set(pixels.ravel())
    texture.filepath_raw = str(tmp_path / "halves.png")
    texture.file_format = "PNG"
    texture.save()
    recipe = {
        "texture": {"image": str(tmp_path / "halves.png")},
        "material": {"ks": 0},
        "lights": [{"direction": [0, 0, 1]}],
    }
    _, name = install(addon, sphere_scene, recipe, "halves")
    image = workbench.render(sphere_scene, name, SIZE)
    normals, on_sphere = workbench.sphere_normals(SIZE)
    left = on_sphere & (normals[..., 0] < -0.1)
    right = on_sphere & (normals[..., 0] > 0.1)
    assert (image[left][:, 0] > 0.02).all() and (image[left][:, 2] < 1e-3).all(), "left is red"
    assert (image[right][:, 2] > 0.02).all() and (image[right][:, 0] < 1e-3).all(), "right is blue"


def load_single_layer(result, user_matcaps, file_name):
    """Install one image of a bake as a plain (single-pass) matcap."""
    path = user_matcaps / file_name
    result.save(path, "exr")
    assert bpy.context.preferences.studio_lights.load(str(path), "MATCAP") is not None
    return file_name


def test_two_pass_render_is_diffuse_times_base_plus_untinted_specular(addon, sphere_scene, user_matcaps):
    base = np.array([1.0, 0.5, 0.0], dtype=np.float32)
    material = {"shininess": 30, "ks": 1.0, "diffuse": [0.3, 0.6, 0.9]}
    lights = [{"direction": [-0.4, 0.5, 1]}, {"type": "point", "position": [1.5, -1, 2], "color": [0.2, 1, 0.4]}]
    recipe = {"size": 256, "material": material, "lights": lights}
    result, name = install(addon, sphere_scene, recipe, "two pass")
    two_pass = workbench.render(sphere_scene, name, SIZE, base=tuple(base))

    # The same bake's passes as Blender shows them one at a time (white base, no specular
    # layer): the diffuse pass alone (ks = 0) and the specular pass alone (ka = kd = 0).
    diffuse_only = matcap_native.bake({**recipe, "material": {**material, "ks": 0}})
    specular_only = matcap_native.bake({**recipe, "material": {**material, "ka": 0, "kd": 0}})
    np.testing.assert_array_equal(diffuse_only.combined, result.diffuse)
    np.testing.assert_array_equal(specular_only.combined, result.specular)
    d = workbench.render(sphere_scene, load_single_layer(diffuse_only, user_matcaps, "t_diffuse.exr"), SIZE)
    s = workbench.render(sphere_scene, load_single_layer(specular_only, user_matcaps, "t_specular.exr"), SIZE)

    normals, on_sphere = workbench.sphere_normals(SIZE)
    error = np.abs(two_pass - (d * base + s))[on_sphere]
    assert error.max() < 1e-2, f"max |render − (D⊙base + S)| = {error.max():.4f}"
    # Untinted specular: base blue is 0, so blue is the specular pass alone, and it is bright.
    assert two_pass[on_sphere][:, 2].max() > 0.5
    np.testing.assert_allclose(two_pass[on_sphere][:, 2], s[on_sphere][:, 2], atol=1e-2)
    # Specular Lighting off: the tinted diffuse alone.
    no_specular = workbench.render(sphere_scene, name, SIZE, base=tuple(base), specular=False)
    assert np.abs(no_specular - d * base)[on_sphere].max() < 1e-2

    # And against our own arrays looked up at the exact sphere normal (docs/preview.md#what-it-draws). The
    # mesh's interpolated normals and Workbench's half-float normal buffer put about ±1e-3
    # in N, worth up to 1.5e-2 on this highlight's slope.
    expected = workbench.matcap_lookup(result.diffuse, normals) * base + workbench.matcap_lookup(result.specular, normals)
    assert np.abs(two_pass - expected)[on_sphere].max() < 2.5e-2
    assert np.abs(two_pass - expected)[on_sphere].mean() < 2e-3
