"""What `matcap_native` makes of unusual but legal Python values, and of hostile ones: no
crash, no silent misreading, an error that names the field."""

import collections
import errno
import json
import os
import pathlib
import random
import re
import threading
import types

import matcap_native
import numpy as np
import pytest

ENTRY_POINTS = {
    "bake": lambda r: matcap_native.bake(r),
    "paint": lambda r: matcap_native.paint(r),
    "normalize_recipe": lambda r: matcap_native.normalize_recipe(r),
}


def nested(depth, make):
    value = 0.0
    for _ in range(depth):
        value = make(value)
    return value


@pytest.mark.parametrize("entry", ENTRY_POINTS)
@pytest.mark.parametrize(
    "hostile",
    [
        pytest.param(lambda: (lambda x: (x.append(x), x)[1])([]), id="list-in-itself"),
        pytest.param(lambda: (lambda d: (d.__setitem__("me", d), d)[1])({}), id="dict-in-itself"),
        pytest.param(lambda: nested(6000, lambda v: [v]), id="list-6000-deep"),
        pytest.param(lambda: nested(10000, lambda v: {"a": v}), id="dict-10000-deep"),
    ],
)
def test_self_reference_and_deep_nesting_raise_instead_of_crashing(entry, hostile):
    value = hostile()
    key = "rotation" if entry != "paint" else "background"
    with pytest.raises(ValueError, match=rf"^{key}(\[0\]|\.a|\.me)*: (contains itself|nested more than 32 levels deep)"):
        ENTRY_POINTS[entry]({key: value})


def test_deep_nesting_is_refused_on_a_thread_with_a_small_stack():
    # Blender's worker threads have smaller stacks than the main thread.
    outcome = []
    previous = threading.stack_size(256 * 1024)
    try:
        worker = threading.Thread(target=lambda: outcome.append(_raises(nested(5700, lambda v: [v]))))
        worker.start()
        worker.join()
    finally:
        threading.stack_size(previous)
    assert outcome == [True]


def _raises(value) -> bool:
    try:
        matcap_native.bake({"rotation": value})
    except ValueError:
        return True
    return False


def test_numpy_object_arrays_are_refused_even_inside_themselves():
    looped = np.empty((), dtype=object)
    looped[()] = looped
    deep = np.empty((), dtype=object)
    deep[()] = 1.0
    for _ in range(200):
        outer = np.empty((), dtype=object)
        outer[()] = deep
        deep = outer
    for value in (looped, deep, np.array(["a", "b"]), np.array([1, None], dtype=object)):
        for entry in ENTRY_POINTS.values():
            with pytest.raises(ValueError, match=r"^(rotation|background): numpy values must be numbers"):
                entry({"rotation": value, "background": value})


def test_json_text_nested_too_deep_is_an_error():
    with pytest.raises(ValueError, match=r"^recipe: not valid JSON at line 1, column 140: nested more than 128 levels deep$"):
        matcap_native.bake('{"rotation": ' + "[" * 6000 + "]" * 6000 + "}")


@pytest.mark.parametrize(
    "recipe, field",
    [
        ("[]", "recipe"),
        ([], "recipe"),
        ({"material": [2.0, 1, 0.5, 40]}, "material"),
        ({"lights": [[]]}, "lights[0]"),
        ({"texture": {"paint": {"shapes": [["circle", [5, 5], 3]]}}}, "texture.paint.shapes[0]"),
        ('{"texture": {"paint": {"shapes": [["circle", [5, 5], 3]]}}}', "texture.paint.shapes[0]"),
    ],
)
def test_structs_given_as_arrays_are_refused(recipe, field):
    with pytest.raises(ValueError) as error:
        matcap_native.bake(recipe)
    message = str(error.value)
    assert message.startswith(f"{field}: must be an object") or message.startswith(f"{field}: must be a mapping"), message


def test_a_painting_given_as_an_array_is_refused():
    with pytest.raises(ValueError, match=r"^shapes\[0\]: must be an object"):
        matcap_native.paint({"shapes": [["point", [5, 5]]]})
    with pytest.raises(ValueError, match="^painting: must be an object"):
        matcap_native.paint("[8, 4]")


def plain_painting(rng: random.Random) -> dict:
    """A legal painting of plain values in every form they may take: ints and floats for
    numbers, lists and tuples, fields left out for their defaults, a null edge colour."""
    number = lambda lo, hi: rng.choice([float, int])(rng.uniform(lo, hi))  # noqa: E731
    seq = lambda *values: rng.choice([list, tuple])(values)  # noqa: E731
    colour = lambda: seq(*(number(0, 1) for _ in range(3)))  # noqa: E731
    point = lambda: seq(number(-20, 84), number(-20, 52))  # noqa: E731
    optional = lambda shape, **fields: shape.update({k: v for k, v in fields.items() if rng.random() < 0.7})  # noqa: E731
    shapes = []
    for _ in range(rng.randrange(12)):
        kind = rng.choice(["point", "triangle", "circle", "sphere_circle"])
        shape = {"type": kind}
        if kind == "point":
            shape["position"] = point()
            optional(shape, size=number(0, 20), color=colour(), round=rng.random() < 0.5, opacity=number(0, 1))
        elif kind == "triangle":
            shape["points"] = seq(point(), point(), point())
            optional(shape, colors=seq(colour(), colour(), colour()), opacity=number(0, 1))
        elif kind == "circle":
            shape["center"] = point()
            optional(shape, radius=number(0, 40), color=colour(), edge_color=rng.choice([colour(), None]),
                     softness=number(0, 1), opacity=number(0, 1))
        else:
            optional(shape, longitude=number(-400, 400), latitude=number(-90, 90), angular_radius=number(0, 90),
                     color=colour(), edge_color=colour(), softness=number(0, 1), opacity=number(0, 1))
        shapes.append(shape)
    painting = {"width": rng.choice([64, 64.0]), "height": 32, "shapes": rng.choice([shapes, tuple(shapes)])}
    optional(painting, background=colour(), interpolation=rng.choice(["srgb", "linear"]))
    return painting


def test_a_painting_of_plain_values_is_read_as_its_json_text_is():
    # (A dict of plain values is read straight into the painting's types, JSON text through
    # the checked JSON value: the two must agree to the bit.)
    rng = random.Random(9)
    for _ in range(80):
        painting = plain_painting(rng)
        as_dict, as_text = matcap_native.paint(painting), matcap_native.paint(json.dumps(painting))
        assert np.array_equal(as_dict.view(np.uint32), as_text.view(np.uint32)), painting


@pytest.mark.parametrize(
    "painting",
    [
        {"width": 0},
        {"width": 64.5},
        {"width": True},
        {"width": 2**40},
        {"colour": [1, 1, 1]},
        {"background": [-1, 0, 0]},
        {"interpolation": "cmyk"},
        {"shapes": {"type": "point"}},
        {"shapes": [["point", [1, 2]]]},
        {"shapes": [{"type": "square"}]},
        {"shapes": [{"position": [1, 2]}]},
        {"shapes": [{"type": "point"}]},
        {"shapes": [{"type": "point", "position": [1, 2, 3]}]},
        {"shapes": [{"type": "point", "position": [1]}]},
        {"shapes": [{"type": "point", "position": [1, 2], "round": 1}]},
        {"shapes": [{"type": "point", "position": [1, 2], "size": "8"}]},
        {"shapes": [{"type": "point", "position": [1, 2], "radius": 3}]},
        {"shapes": [{"type": "point", "position": [1e30, 2]}]},
        {"shapes": [{"type": "circle", "center": [1, 2], "opacity": None}]},
        {"shapes": [{"type": "triangle", "points": [[0, 0], [1, 1]]}]},
        {"shapes": [{"type": "triangle", "points": [[0, 0], [1, 1], [2, 0]], "colors": [[1, 1, 1]] * 4}]},
        {"shapes": [{"type": "sphere_circle", "latitude": 91}]},
    ],
)
def test_a_wrong_painting_is_refused_in_the_same_words_as_a_dict_and_as_json_text(painting):
    with pytest.raises(ValueError) as as_dict:
        matcap_native.paint(painting)
    with pytest.raises(ValueError) as as_text:
        matcap_native.paint(json.dumps(painting))
    # (Text's errors may also say where in the text.)
    assert re.sub(r"; at line \d+, column \d+$", "", str(as_text.value)) == str(as_dict.value)


def test_non_finite_numbers_in_a_painting_are_refused_by_name():
    for bad in [float("nan"), float("inf")]:
        with pytest.raises(ValueError, match=r"^shapes\[0\]\.radius: must be a finite number"):
            matcap_native.paint({"shapes": [{"type": "circle", "center": [1, 2], "radius": bad}]})


@pytest.mark.parametrize(
    "value, message",
    [
        ({0, 30, 45}, "a set has no order"),
        (frozenset({1}), "a set has no order"),
        (b"abc", "bytes are not text"),
        (bytearray(b"abc"), "bytes are not text"),
        (memoryview(b"abc"), "bytes are not text"),
        ("x\ud800.png", "is not valid text"),
    ],
)
def test_sets_and_bytes_are_not_arrays(value, message):
    with pytest.raises(ValueError, match=rf"^rotation: {message}"):
        matcap_native.bake({"rotation": value})
    with pytest.raises(ValueError, match=rf"^texture\.image: {message}"):
        matcap_native.bake({"texture": {"image": value}})


def test_numpy_scalars_and_arrays_go_where_numbers_and_lists_go():
    plain = {"size": 16, "ambient_light": [0.1, 0.1, 0.1], "rotation": [0.0, 30.0, 0.0], "flip": True,
             "material": {"shininess": 40.0, "ks": 0.5}}
    with_numpy = {
        "size": np.int64(16),
        "ambient_light": np.array([0.1, 0.1, 0.1]),
        "rotation": np.array([0, 30, 0], dtype=np.float32),
        "flip": np.bool_(True),
        "material": {"shininess": np.array(40.0), "ks": np.float32(0.5)},
    }
    assert matcap_native.normalize_recipe(with_numpy) == matcap_native.normalize_recipe(plain)
    np.testing.assert_array_equal(matcap_native.bake(with_numpy).combined, matcap_native.bake(plain).combined)
    points = np.array([[1, 1], [30, 2], [10, 20]], dtype=np.float64)
    painted = matcap_native.paint({"width": 32, "height": 16, "shapes": [{"type": "triangle", "points": points}]})
    listed = matcap_native.paint({"width": 32, "height": 16, "shapes": [{"type": "triangle", "points": points.tolist()}]})
    np.testing.assert_array_equal(painted, listed)
    with pytest.raises(ValueError, match=r"^material\.shininess: must be a finite number"):
        matcap_native.bake({"material": {"shininess": np.float32("nan")}})


def test_any_mapping_is_a_mapping_nested_or_at_the_top():
    plain = {"size": 8, "material": {"ks": 0.25}}
    expected = matcap_native.normalize_recipe(plain)
    proxy = types.MappingProxyType({"size": 8, "material": types.MappingProxyType({"ks": 0.25})})
    user = collections.UserDict({"size": 8, "material": collections.UserDict({"ks": 0.25})})
    ordered = collections.OrderedDict(plain)
    for recipe in (proxy, user, ordered):
        assert matcap_native.normalize_recipe(recipe) == expected
    assert matcap_native.paint(types.MappingProxyType({"width": 4, "height": 2})).shape == (2, 4, 4)
    with pytest.raises(ValueError, match=r"^material: keys must be text"):
        matcap_native.bake({"material": {1: 0.5}})


def test_the_brightest_texture_with_the_largest_coefficients_stays_finite():
    level = 1e4
    recipe = {
        "size": 8,
        "material": {"ka": level, "kd": level, "ks": level, "shininess": 1.0,
                     "ambient": [level] * 3, "diffuse": [level] * 3, "specular": [level] * 3},
        "ambient_light": [level] * 3,
        "lights": [{"direction": [0.2, 0.3, 1.0], "color": [level] * 3, "intensity": level}] * 16,
    }
    texture = np.full((4, 8, 3), 1e24, dtype=np.float32)
    result = matcap_native.bake(recipe, texture=texture)
    for array in (result.diffuse, result.specular, result.combined):
        assert np.isfinite(array).all()


def test_resized_hdr_painting_backgrounds_keep_their_values(tmp_path):
    image = np.zeros((8, 16, 3), dtype=np.float32)
    image[..., 0] = 2.0
    image[..., 1] = 60000.0
    matcap_native.save_image(image, tmp_path / "rgb.exr", "exr")
    for interpolation in ("srgb", "linear"):
        for width, height in ((8, 4), (16, 8), (32, 16)):
            painted = matcap_native.paint({"width": width, "height": height, "interpolation": interpolation,
                                           "image": str(tmp_path / "rgb.exr")})
            np.testing.assert_allclose(painted[..., 0], 2.0, rtol=1e-5)
            np.testing.assert_allclose(painted[..., 1], 60000.0, rtol=1e-5)


def test_shapes_beyond_one_turn_are_drawn():
    def lit(shape):
        return matcap_native.paint({"width": 128, "height": 64, "background": [0, 0, 0], "interpolation": "linear",
                                    "shapes": [shape]})[..., 0].sum()

    cap = {"type": "sphere_circle", "angular_radius": 20, "latitude": 5}
    base = lit({**cap, "longitude": 0})
    assert base > 50
    for longitude in (360, 540, 720, -1080, 999720):
        assert lit({**cap, "longitude": longitude}) == pytest.approx(base, rel=1e-3), longitude
    for far, near in ((538.5, 178.5), (-901.25, 178.75)):
        assert lit({**cap, "longitude": far}) == pytest.approx(lit({**cap, "longitude": near}), rel=1e-3), far
    circle = {"type": "circle", "radius": 6}
    base = lit({**circle, "center": [10, 32]})
    for x in (128 + 10, 2 * 128 + 10, -5 * 128 + 10):
        assert lit({**circle, "center": [x, 32]}) == pytest.approx(base, rel=1e-6), x


def test_texture_files_whose_names_are_not_utf8_are_read(tmp_path):
    # (Linux and macOS file names are bytes; Python decodes the odd ones with surrogates.)
    name = os.fsdecode(b"x\xff.exr")
    texture = np.full((4, 8, 3), 0.5, dtype=np.float32)
    matcap_native.save_image(texture, tmp_path / name, "exr")
    assert os.path.exists(os.path.join(os.fsencode(tmp_path), b"x\xff.exr"))
    path = str(tmp_path / name)
    baked = matcap_native.bake({"size": 8, "texture": {"image": path}})
    by_array = matcap_native.bake({"size": 8}, texture=texture)
    np.testing.assert_array_equal(baked.combined, by_array.combined)
    by_pathlike = matcap_native.bake({"size": 8, "texture": {"image": pathlib.Path(path)}})
    np.testing.assert_array_equal(by_pathlike.combined, by_array.combined)

    class BytesPath:
        def __fspath__(self):
            return os.fsencode(path)

    by_bytes = matcap_native.bake({"size": 8, "texture": {"image": BytesPath()}})
    np.testing.assert_array_equal(by_bytes.combined, by_array.combined)
    painted = matcap_native.paint({"width": 8, "height": 4, "image": path})
    assert painted.shape == (4, 8, 4)
    with pytest.raises(ValueError, match=r"^texture\.image: .* not UTF-8"):
        matcap_native.normalize_recipe({"texture": {"image": path}})
    with pytest.raises(ValueError, match=r'^lights\[0\]\.type: must be "directional" or "point" \(got the text'):
        matcap_native.bake({"lights": [{"type": os.fsdecode(b"\xff")}]})
    matcap_native.bake({"size": 4}).save(tmp_path / os.fsdecode(b"m\xfe.png"))
    assert os.path.exists(os.path.join(os.fsencode(tmp_path), b"m\xfe.png"))


def test_file_errors_are_the_matching_os_error_subclasses(tmp_path, read_only_dir):
    with pytest.raises(FileNotFoundError) as missing:
        matcap_native.bake({"texture": {"image": str(tmp_path / "nope.png")}})
    assert missing.value.errno is not None and missing.value.filename == str(tmp_path / "nope.png")
    with pytest.raises(FileNotFoundError):
        matcap_native.read_recipe(tmp_path / "nope.json")
    result = matcap_native.bake({"size": 4})
    with pytest.raises(FileNotFoundError):
        result.save(tmp_path / "no" / "such" / "m.png")
    with pytest.raises(OSError) as read_only:
        result.save(read_only_dir / "m.png")
    assert read_only.value.errno == errno.EROFS and read_only.value.filename == str(read_only_dir / "m.png")
    assert "Read-only file system" in str(read_only.value) and ".part" not in str(read_only.value)
    with pytest.raises(IsADirectoryError, match="is a folder"):
        result.save(tmp_path)
    result.save(tmp_path / "m.png")
    with pytest.raises(FileExistsError):
        result.save(tmp_path / "m.png")


def test_a_full_disk_leaves_nothing_behind(full_disk_dir):
    result = matcap_native.bake({"size": 512, "samples": 1})
    with pytest.raises(OSError) as full:
        result.save(full_disk_dir / "m.exr", "exr")
    assert full.value.errno == errno.ENOSPC
    assert "No space left on device" in str(full.value) and ".part" not in str(full.value)
    assert list(full_disk_dir.iterdir()) == []


def test_a_texture_decoded_once_bakes_as_its_array_does(tmp_path):
    rgba = np.random.default_rng(3).random((32, 64, 4), dtype=np.float32)
    for srgb in (False, True):
        texture = matcap_native.Texture(rgba, srgb=srgb)
        assert (texture.width, texture.height) == (64, 32)
        by_object = matcap_native.bake({"size": 32}, texture=texture)
        by_array = matcap_native.bake({"size": 32}, texture=rgba, texture_srgb=srgb)
        np.testing.assert_array_equal(by_object.combined, by_array.combined)
    matcap_native.save_image(np.ascontiguousarray(rgba[..., :3]), tmp_path / "t.exr", "exr")
    loaded = matcap_native.Texture.load(tmp_path / "t.exr")
    by_file = matcap_native.bake({"size": 32, "texture": {"image": str(tmp_path / "t.exr")}})
    np.testing.assert_array_equal(matcap_native.bake({"size": 32}, texture=loaded).combined, by_file.combined)
    with pytest.raises(ValueError, match="^texture: "):
        matcap_native.Texture(rgba[..., :2])
    with pytest.raises(ValueError, match="^texture_srgb: a Texture is decoded already"):
        matcap_native.bake({"size": 8}, texture=texture, texture_srgb=True)
    with pytest.raises(FileNotFoundError):
        matcap_native.Texture.load(tmp_path / "missing.exr")


def test_a_texture_file_changed_on_disk_is_read_again(tmp_path):
    path = tmp_path / "t.exr"
    matcap_native.save_image(np.full((4, 8, 3), 0.25, dtype=np.float32), path, "exr")
    dark = matcap_native.bake({"size": 16, "texture": {"image": str(path)}}).diffuse
    matcap_native.save_image(np.full((4, 8, 3), 1.0, dtype=np.float32), path, "exr", overwrite=True)
    os.utime(path, ns=(0, 10**18))  # a different modification time, whatever the clock's resolution
    bright = matcap_native.bake({"size": 16, "texture": {"image": str(path)}}).diffuse
    assert bright.mean() > 3 * dark.mean()
