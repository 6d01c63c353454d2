"""The `matcap_native` module as Python sees it: shapes, errors, files, the GIL."""

import json
import threading
import time

import matcap_native
import numpy as np
import pytest


def test_bake_returns_three_read_only_float32_passes():
    result = matcap_native.bake({"size": 64, "samples": 2})
    assert result.size == 64
    for array in (result.diffuse, result.specular, result.combined):
        assert array.shape == (64, 64, 3) and array.dtype == np.float32
        assert np.isfinite(array).all()
        with pytest.raises(ValueError):
            array[0, 0, 0] = 1.0
    np.testing.assert_array_equal(result.combined, result.diffuse + result.specular)


def test_dict_and_json_text_are_the_same_recipe():
    recipe = {"size": 32, "material": {"shininess": 12.0}}
    a = matcap_native.bake(recipe).combined
    b = matcap_native.bake(json.dumps(recipe)).combined
    np.testing.assert_array_equal(a, b)
    assert json.loads(matcap_native.normalize_recipe("{}")) == json.loads(matcap_native.default_recipe())


def test_row_zero_is_the_top():
    light_from_above = {"size": 32, "lights": [{"direction": [0, 1, 0.2]}], "ambient_light": [0, 0, 0]}
    combined = matcap_native.bake(light_from_above).combined
    assert combined[4].sum() > 10 * combined[-5].sum()


@pytest.mark.parametrize(
    "recipe, field",
    [
        ({"material": {"shininess": float("nan")}}, "material.shininess"),
        ({"material": {"shininess": -1}}, "material.shininess"),
        ({"lights": [{}, {"direction": [0.0, 0.0, 0.0]}]}, "lights[1].direction"),
        ({"lights": [{"color": [1, float("inf"), 1]}]}, "lights[0].color[1]"),
        ({"size": 0}, "size"),
        ({"size": 9000}, "size"),
        ({"colour": [1, 1, 1]}, "colour"),
        ({"material": {"specularity": 1}}, "material.specularity"),
        ({"lights": [{"type": "spot"}]}, "lights[0].type"),
        ({"rotation": [0, "a", 0]}, "rotation[1]"),
        ("{not json", "recipe"),
        (42, "recipe"),
    ],
)
def test_bad_recipes_raise_value_error_naming_the_field(recipe, field):
    with pytest.raises(ValueError) as error:
        matcap_native.bake(recipe)
    assert str(error.value).startswith(f"{field}: "), str(error.value)
    # The session goes on.
    assert matcap_native.bake({"size": 8}).size == 8


@pytest.mark.parametrize("content", [b"", b"\x89PNG\r\n\x1a\n\x00\x00\x00\x0dIHDR", b"not an image at all"])
def test_corrupt_texture_files_raise_os_error_naming_the_file(tmp_path, content):
    path = tmp_path / "broken.png"
    path.write_bytes(content)
    with pytest.raises(OSError) as error:
        matcap_native.bake({"size": 8, "texture": {"image": str(path)}})
    assert str(path) in str(error.value)


def test_missing_texture_is_an_os_error(tmp_path):
    with pytest.raises(OSError, match="cannot open the texture"):
        matcap_native.bake({"texture": {"image": str(tmp_path / "nope.png")}})


@pytest.mark.parametrize("format, magic", [("png", b"\x89PNG"), ("png16", b"\x89PNG"), ("exr", b"\x76\x2f\x31\x01"), ("exr2", b"\x76\x2f\x31\x01")])
def test_every_format_saves_and_never_overwrites_unasked(tmp_path, format, magic):
    result = matcap_native.bake({"size": 16})
    path = tmp_path / f"m.{format}"
    result.save(path, format)
    assert path.read_bytes()[:4] == magic
    path.write_bytes(b"mine")
    with pytest.raises(FileExistsError):
        result.save(path, format)
    assert path.read_bytes() == b"mine"
    result.save(str(path), format, overwrite=True)
    assert path.read_bytes()[:4] == magic
    assert sorted(p.name for p in tmp_path.iterdir()) == [path.name]


def test_unknown_format_and_bad_folder(tmp_path):
    result = matcap_native.bake({"size": 4})
    with pytest.raises(ValueError, match="^format: "):
        result.save(tmp_path / "m.tif", "tiff")
    with pytest.raises(OSError):
        result.save(tmp_path / "no" / "such" / "dir.png")


def test_read_recipe_resolves_textures_next_to_the_file(tmp_path):
    (tmp_path / "r.json").write_text('{"texture": {"image": "tex.png"}}')
    recipe = json.loads(matcap_native.read_recipe(tmp_path / "r.json"))
    assert recipe["texture"]["image"] == str(tmp_path / "tex.png")


# (2²⁸ sub-samples: hundreds of 1 ms ticks on any machine this runs on; a 1024² bake at 4×4
# can end within the 20 ticks asked for.)
@pytest.mark.parametrize(
    "bake_1024",
    [
        lambda folder: matcap_native.bake({"size": 1024, "samples": 16}),
        lambda folder: matcap_native.bake_to_file({"size": 1024, "samples": 16}, folder / "m.exr", "exr2"),
    ],
    ids=["bake", "bake_to_file"],
)
def test_the_gil_is_released_while_baking(tmp_path, bake_1024):
    ticks = 0
    done = threading.Event()

    def bake():
        bake_1024(tmp_path)
        done.set()

    thread = threading.Thread(target=bake)
    thread.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    thread.join()
    assert ticks > 20, "the main thread should run while the bake does"


def test_module_metadata():
    assert matcap_native.__version__ == "0.1.0"
    assert matcap_native.FORMATS == ("png", "png16", "exr", "exr2")
    assert matcap_native.MAX_SIZE == 8192


def test_a_texture_array_replaces_the_recipes_texture(tmp_path):
    # The same texture as a file and as the array an 8-bit Image gives: the same bake.
    rng = np.random.default_rng(7)
    codes = rng.integers(0, 256, size=(16, 32, 3), dtype=np.uint8)
    linear = np.where(codes / 255 <= 0.04045, codes / 255 / 12.92, ((codes / 255 + 0.055) / 1.055) ** 2.4)
    exr = tmp_path / "t.exr"
    matcap_native.save_image(linear.astype(np.float32), exr, "exr")
    recipe = {"size": 48, "samples": 2}
    from_file = matcap_native.bake({**recipe, "texture": {"image": str(exr)}}).diffuse
    srgb = np.concatenate([codes / 255, np.ones((16, 32, 1))], axis=-1).astype(np.float32)
    from_srgb = matcap_native.bake({**recipe, "texture": {"image": "/missing.png"}}, texture=srgb, texture_srgb=True).diffuse
    from_linear = matcap_native.bake(recipe, texture=linear.astype(np.float32)).diffuse
    # The EXR holds half floats: equal to 1e-3.
    np.testing.assert_allclose(from_srgb, from_file, atol=2e-3)
    np.testing.assert_allclose(from_linear, from_srgb, atol=1e-5)
    # Rows may come in any order of strides (a flipped view of Blender's bottom-up rows).
    flipped = np.ascontiguousarray(linear[::-1].astype(np.float32))
    np.testing.assert_array_equal(matcap_native.bake(recipe, texture=flipped[::-1]).diffuse, from_linear)
    # Rows that are not contiguous themselves (column-major) are made contiguous first.
    column_major = np.asfortranarray(linear.astype(np.float32))
    np.testing.assert_array_equal(matcap_native.bake(recipe, texture=column_major).diffuse, from_linear)
    assert not np.array_equal(matcap_native.bake(recipe).diffuse, from_linear)


@pytest.mark.parametrize(
    "texture",
    [
        np.zeros((4, 4), np.float32),
        np.zeros((4, 4, 2), np.float32),
        np.zeros((4, 4, 3), np.float64),
        np.full((4, 4, 3), np.nan, np.float32),
        "not an array",
    ],
)
def test_bad_texture_arrays_name_the_texture(texture):
    with pytest.raises(ValueError, match=r"^texture: "):
        matcap_native.bake({"size": 8}, texture=texture)


def test_linear_to_srgb_is_the_exact_clamped_curve():
    linear = np.array([[-1.0, 0.0, 0.0031308], [0.2158605, 1.0, 7.5]], np.float32)
    encoded = matcap_native.linear_to_srgb(linear)
    assert encoded.shape == linear.shape and encoded.dtype == np.float32
    np.testing.assert_allclose(encoded, [[0.0, 0.0, 0.04045], [128 / 255, 1.0, 1.0]], atol=2e-6)
    with pytest.raises(ValueError, match="^linear: "):
        matcap_native.linear_to_srgb([0.5])
