"""`matcap_native.bake_to_file`: a recipe baked straight into a file, a band of rows at a time."""

import errno

import matcap_native
import numpy as np
import pytest

RECIPE = {"size": 40, "lights": [{"direction": [0.3, 0.5, 1.0], "intensity": 40.0}]}


@pytest.mark.parametrize("format", matcap_native.FORMATS)
@pytest.mark.parametrize("size", [1, 17, 40, 300])
def test_the_file_is_the_one_bake_and_save_write(tmp_path, format, size):
    # Sizes of one row, of less than a band and of several (a band is 4 rows a thread or more).
    recipe = {**RECIPE, "size": size}
    matcap_native.bake(recipe).save(tmp_path / "saved", format)
    matcap_native.bake_to_file(recipe, tmp_path / "baked", format)
    assert (tmp_path / "baked").read_bytes() == (tmp_path / "saved").read_bytes()


@pytest.mark.parametrize("srgb", [False, True])
def test_a_texture_replaces_the_recipes_own_as_in_bake(tmp_path, srgb):
    rgba = np.random.default_rng(5).random((16, 32, 4), dtype=np.float32)
    recipe = {**RECIPE, "texture": {"image": str(tmp_path / "missing.png")}}
    matcap_native.bake(recipe, texture=rgba, texture_srgb=srgb).save(tmp_path / "saved.exr", "exr2")
    matcap_native.bake_to_file(recipe, tmp_path / "array.exr", "exr2", texture=rgba, texture_srgb=srgb)
    decoded = matcap_native.Texture(rgba, srgb=srgb)
    matcap_native.bake_to_file(recipe, tmp_path / "texture.exr", "exr2", texture=decoded)
    for name in ("array.exr", "texture.exr"):
        assert (tmp_path / name).read_bytes() == (tmp_path / "saved.exr").read_bytes(), name


def test_existing_files_are_refused_unless_overwrite(tmp_path):
    path = tmp_path / "m.png"
    path.write_bytes(b"mine")
    with pytest.raises(FileExistsError, match="already exists"):
        matcap_native.bake_to_file(RECIPE, path)
    assert path.read_bytes() == b"mine"
    matcap_native.bake_to_file(RECIPE, str(path), overwrite=True)
    assert path.read_bytes()[:4] == b"\x89PNG"
    assert [p.name for p in tmp_path.iterdir()] == ["m.png"]


@pytest.mark.parametrize(
    "arguments, field",
    [
        ({"recipe": {"material": {"shininess": -1}}}, "material.shininess"),
        ({"recipe": {"size": 9000}}, "size"),
        ({"recipe": "{not json"}, "recipe"),
        ({"format": "tiff"}, "format"),
        ({"path": ""}, "path"),
        ({"texture": np.zeros((4, 4, 2), np.float32)}, "texture"),
        ({"texture": "not an array"}, "texture"),
        ({"texture": matcap_native.Texture(np.zeros((2, 2, 3), np.float32)), "texture_srgb": True}, "texture_srgb"),
    ],
)
def test_bad_inputs_raise_value_error_naming_the_field(tmp_path, arguments, field):
    call = {"recipe": RECIPE, "path": tmp_path / "m.exr", "format": "exr2", **arguments}
    with pytest.raises(ValueError) as error:
        matcap_native.bake_to_file(**call)
    assert str(error.value).startswith(f"{field}: "), str(error.value)
    assert list(tmp_path.iterdir()) == []


def test_system_refusals_are_the_matching_os_errors(tmp_path, read_only_dir):
    with pytest.raises(FileNotFoundError):
        matcap_native.bake_to_file(RECIPE, tmp_path / "no" / "such" / "m.png")
    with pytest.raises(FileNotFoundError) as missing:
        matcap_native.bake_to_file({"texture": {"image": str(tmp_path / "nope.png")}}, tmp_path / "m.png")
    assert missing.value.filename == str(tmp_path / "nope.png")
    with pytest.raises(OSError) as read_only:
        matcap_native.bake_to_file(RECIPE, read_only_dir / "m.exr", "exr2")
    assert read_only.value.errno == errno.EROFS and read_only.value.filename == str(read_only_dir / "m.exr")
    with pytest.raises(IsADirectoryError, match="is a folder"):
        matcap_native.bake_to_file(RECIPE, tmp_path)
    assert [p.name for p in tmp_path.iterdir()] == ["read-only"] and list(read_only_dir.iterdir()) == []


@pytest.mark.parametrize("format", matcap_native.FORMATS)
def test_a_disk_filling_up_mid_write_leaves_nothing_behind(full_disk_dir, format):
    # A noise texture keeps even a PNG from compressing into 64 KiB: the header and the first
    # bands are written, then the disk refuses.
    noise = np.random.default_rng(9).random((256, 512, 3), dtype=np.float32)
    with pytest.raises(OSError) as full:
        matcap_native.bake_to_file({**RECIPE, "size": 1024, "samples": 1}, full_disk_dir / "m", format, texture=noise)
    assert full.value.errno == errno.ENOSPC and full.value.filename == str(full_disk_dir / "m")
    assert "No space left on device" in str(full.value) and ".part" not in str(full.value)
    assert list(full_disk_dir.iterdir()) == []

