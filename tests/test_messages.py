"""Errors in the user's words: a table of bad inputs across the recipe, the painting, the files
and the batch arguments, each with the message it must give. Every message names the field
(or file, or argument) by its full path and says what is wrong and what is allowed; none
speaks the parser's language."""

import json
import os

import bpy
import matcap_native
import numpy as np
import pytest
from matcap_native import MatcapFileExistsError, MatcapFileNotFoundError, MatcapIsADirectoryError, RecipeError

bake = matcap_native.bake
paint = matcap_native.paint

SHAPES = 'one of "point", "triangle", "circle" or "sphere_circle"'
TEXTURE = 'an object with "image" (a file path) or "paint" (a painting)'

# (case, the call, the exception, the message). Each exception is the module's own class, which is
# also the builtin a caller may catch (RecipeError a ValueError, MatcapFileNotFoundError a
# FileNotFoundError). `{d}` in a call's text or a message is the test's own folder.
RECIPES = [
    ("size negative", lambda d: bake({"size": -5}), RecipeError,
     "size: must be a whole number between 1 and 8192 (got -5)"),
    ("size zero", lambda d: bake({"size": 0}), RecipeError,
     "size: must be a whole number between 1 and 8192 (got 0)"),
    ("size too big", lambda d: bake({"size": 9000}), RecipeError,
     "size: must be a whole number between 1 and 8192 (got 9000)"),
    ("size fraction", lambda d: bake({"size": 1.5}), RecipeError,
     "size: must be a whole number between 1 and 8192 (got 1.5)"),
    ("size text", lambda d: bake({"size": "big"}), RecipeError,
     'size: must be a whole number between 1 and 8192 (got the text "big")'),
    ("size past 64 bits", lambda d: bake({"size": 10**30}), RecipeError,
     "size: must be a whole number between 1 and 8192 (got 1e+30)"),
    ("size numpy", lambda d: bake({"size": np.int64(-4)}), RecipeError,
     "size: must be a whole number between 1 and 8192 (got -4)"),
    ("samples zero", lambda d: bake({"samples": 0}), RecipeError,
     'samples: must be "adaptive" or a whole number between 1 and 16 (got 0)'),
    ("samples word", lambda d: bake({"samples": "fast"}), RecipeError,
     'samples: must be "adaptive" or a whole number between 1 and 16 (got the text "fast")'),
    ("rotation short", lambda d: bake({"rotation": [1, 2]}), RecipeError,
     "rotation: must be 3 numbers (degrees about X, Y, Z), got 2"),
    ("rotation object", lambda d: bake({"rotation": {"x": 1}}), RecipeError,
     "rotation: must be 3 numbers (degrees about X, Y, Z), got an object"),
    ("flip text", lambda d: bake({"flip": "yes"}), RecipeError,
     'flip: must be true or false (got the text "yes")'),
    ("unknown field", lambda d: bake({"colour": 1}), RecipeError,
     "colour: unknown field; the recipe has version, size, samples, rotation, flip, texture, material, "
     "ambient_light, lights, environment"),
    ("environment without an image", lambda d: bake({"environment": {"strength": 2}}), RecipeError,
     'environment: needs exactly one of "image" (a file path) or "world" (a Blender world HDRI\'s name)'),
    ("missing environment image", lambda d: bake({"environment": {"image": f"{d}/sky.exr"}}), MatcapFileNotFoundError,
     "[Errno 2] cannot open the environment image: No such file or directory: '{d}/sky.exr'"),
    ("material as a list", lambda d: bake({"material": [1, 1, 0.5]}), RecipeError,
     "material: must be an object (the material, a dict in Python), got a list of 3 items"),
    ("shininess negative", lambda d: bake({"material": {"shininess": -1}}), RecipeError,
     "material.shininess: must be a number between 0 and 1000000 (got -1)"),
    ("shininess text", lambda d: bake({"material": {"shininess": "shiny"}}), RecipeError,
     'material.shininess: must be a number (got the text "shiny")'),
    ("ks infinite", lambda d: bake({"material": {"ks": float("inf")}}), RecipeError,
     "material.ks: must be a finite number (got inf)"),
    ("material colour short", lambda d: bake({"material": {"diffuse": [1, 1]}}), RecipeError,
     "material.diffuse: must be 3 numbers (red, green, blue), got 2"),
    ("ambient light negative", lambda d: bake({"ambient_light": [0, -1, 0]}), RecipeError,
     "ambient_light[1]: must be a number between 0 and 10000 (got -1)"),
    ("lights as an object", lambda d: bake({"lights": {"type": "point"}}), RecipeError,
     "lights: must be a list of lights (got an object)"),
    ("too many lights", lambda d: bake({"lights": [{}] * 17}), RecipeError,
     "lights: at most 16 lights (got 17)"),
    ("light type", lambda d: bake({"lights": [{"type": "spot"}]}), RecipeError,
     'lights[0].type: must be "directional" or "point" (got the text "spot")'),
    ("light direction zero", lambda d: bake({"lights": [{"direction": [0, 0, 0]}]}), RecipeError,
     "lights[0].direction: must be non-zero"),
    ("light direction word", lambda d: bake({"lights": [{"direction": "up"}]}), RecipeError,
     'lights[0].direction: must be 3 numbers (x, y, z towards the light), got the text "up"'),
    ("light direction element", lambda d: bake({"lights": [{"direction": [1, "up", 0]}]}), RecipeError,
     'lights[0].direction[1]: must be a number (got the text "up")'),
    ("position on a directional light", lambda d: bake({"lights": [{"position": [0, 0, 2]}]}), RecipeError,
     "lights[0].position: only point lights have a position (a directional light has a direction)"),
    ("intensity negative", lambda d: bake({"lights": [{}, {"intensity": -1}]}), RecipeError,
     "lights[1].intensity: must be a number between 0 and 10000 (got -1)"),
    ("light field slip", lambda d: bake({"lights": [{"colour": [1, 1, 1]}]}), RecipeError,
     'lights[0].colour: unknown field (did you mean "color"?); a light has type, direction, position, falloff, '
     "color, intensity"),
    ("newer version", lambda d: bake({"version": 3, "glow": 1}), RecipeError,
     "version: the recipe is version 3, from a newer MatCap Creator; this one reads versions up to 2: update "
     "the add-on to use it"),
    ("texture as text", lambda d: bake({"texture": "a.png"}), RecipeError,
     f'texture: must be {TEXTURE}, got the text "a.png"'),
    ("texture empty", lambda d: bake({"texture": {}}), RecipeError,
     f"texture: must be {TEXTURE}, got an empty object"),
    ("texture both", lambda d: bake({"texture": {"image": "a.png", "paint": {}}}), RecipeError,
     'texture: must have just one field, "image" (a file path) or "paint" (a painting), not 2'),
    ("texture unknown source", lambda d: bake({"texture": {"video": "a.mp4"}}), RecipeError,
     "texture.video: unknown field; a texture has image, paint"),
    ("shape inside a recipe", lambda d: bake({"texture": {"paint": {"shapes": [{"type": "circle", "center": [1, 1],
                                                                                  "radius": "big"}]}}}), RecipeError,
     'texture.paint.shapes[0].radius: must be a number (got the text "big")'),
    ("recipe not a mapping", lambda d: bake(3), RecipeError,
     "recipe: must be a mapping (a dict) or JSON text"),
    ("recipe JSON with NaN", lambda d: bake('{"size": 64, "material": {"ks": NaN}}'), RecipeError,
     "recipe: not valid JSON at line 1, column 33: NaN and infinity are not numbers JSON can hold: write a "
     "finite number"),
    ("recipe JSON value", lambda d: bake('{\n  "size": -5\n}'), RecipeError,
     "size: must be a whole number between 1 and 8192 (got -5); at line 2, column 11"),
    ("recipe JSON single quotes", lambda d: bake("{'size': 3}"), RecipeError,
     "recipe: not valid JSON at line 1, column 2: field names must be text in double quotes"),
    ("recipe JSON Python words", lambda d: bake('{"flip": True}'), RecipeError,
     "recipe: not valid JSON at line 1, column 10: JSON writes true, false and null in lower case"),
    ("recipe JSON trailing comma", lambda d: bake('{"size": 5,}'), RecipeError,
     "recipe: not valid JSON at line 1, column 12: a comma before a closing bracket (JSON allows none there)"),
    ("recipe JSON cut short", lambda d: bake('{"size": 5'), RecipeError,
     "recipe: not valid JSON at line 1, column 10: the text ends too soon (a closing bracket or quote is "
     "missing)"),
    ("recipe JSON top-level list", lambda d: bake("[]"), RecipeError,
     "recipe: must be an object (the recipe, a dict in Python), got an empty list"),
    ("backend", lambda d: bake({"size": 8}, backend="GPU"), RecipeError,
     'backend: must be "auto", "gpu" or "cpu" (got "GPU")'),
]

PAINTINGS = [
    ("colour with alpha", lambda d: paint({"shapes": [{"type": "circle", "center": [1, 2], "color": [1, 0.2, 0.1, 1]}]}),
     RecipeError, "shapes[0].color: must be 3 numbers (red, green, blue), got 4"),
    ("painting null", lambda d: paint("null"), RecipeError,
     "painting: must be an object (a painting, a dict in Python), got null"),
    ("painting not a mapping", lambda d: paint([1, 2]), RecipeError,
     "painting: must be a mapping (a dict) or JSON text"),
    ("shape without a type", lambda d: paint({"shapes": [{"center": [1, 1]}]}), RecipeError,
     f"shapes[0].type: is missing: a shape needs a type, {SHAPES}"),
    ("shape of no kind", lambda d: paint({"shapes": [{"type": "spiral"}]}), RecipeError,
     f'shapes[0].type: must be {SHAPES} (got the text "spiral")'),
    ("circle without a centre", lambda d: paint({"shapes": [{"type": "circle"}]}), RecipeError,
     "shapes[0].center: is missing: a circle needs it, 2 numbers (x, y in canvas pixels)"),
    ("shape field slip", lambda d: paint({"shapes": [{"type": "circle", "center": [1, 1], "colour": [1, 1, 1]}]}),
     RecipeError, 'shapes[0].colour: unknown field (did you mean "color"?); a circle has type, center, radius, color, '
     "edge_color, softness, opacity"),
    ("centre not a number", lambda d: paint({"shapes": [{"type": "circle", "center": [float("nan"), 1]}]}),
     RecipeError, "shapes[0].center[0]: must be a finite number (got NaN)"),
    ("softness over 1", lambda d: paint({"shapes": [{"type": "circle", "center": [1, 1], "softness": 2}]}),
     RecipeError, "shapes[0].softness: must be a number between 0 and 1 (got 2)"),
    ("width zero", lambda d: paint({"width": 0}), RecipeError,
     "width: must be a whole number between 1 and 8192 (got 0)"),
    ("background short", lambda d: paint({"background": [1, 2]}), RecipeError,
     "background: must be 3 numbers (red, green, blue), got 2"),
    ("interpolation", lambda d: paint({"interpolation": "RGB"}), RecipeError,
     'interpolation: must be "srgb" or "linear" (got the text "RGB")'),
    ("shapes as an object", lambda d: paint({"shapes": {"type": "point"}}), RecipeError,
     "shapes: must be a list of shapes (got an object)"),
    ("triangle of two points", lambda d: paint({"shapes": [{"type": "triangle", "points": [[0, 0], [1, 1]]}]}),
     RecipeError, "shapes[0].points: must be 3 points, each 2 numbers (x, y in canvas pixels), got 2"),
    ("point round as text", lambda d: paint({"shapes": [{"type": "point", "position": [0, 0], "round": "yes"}]}),
     RecipeError, 'shapes[0].round: must be true or false (got the text "yes")'),
    ("latitude past the pole", lambda d: paint({"shapes": [{"type": "sphere_circle", "latitude": 95}]}),
     RecipeError, "shapes[0].latitude: must be a number between -90 and 90 (got 95)"),
    ("shapes as a set", lambda d: paint({"shapes": {1, 2}}), RecipeError,
     "shapes: a set has no order: give a list"),
    ("image empty", lambda d: paint({"image": ""}), RecipeError,
     "image: must be a file path, not empty"),
    ("painting JSON", lambda d: paint('{"shapes": [{"type": "circle", "center": [1, 1], "radius": "big"}]}'), RecipeError,
     'shapes[0].radius: must be a number (got the text "big"); at line 1, column 60'),
]


def _write(d, name, content):
    path = os.path.join(d, name)
    with open(path, "w", encoding="utf-8") as f:
        f.write(content)
    return path


def _result():
    return bake({"size": 8, "samples": 1, "lights": []})


def _mesh():
    return matcap_native.Mesh(np.eye(3, dtype=np.float32), None, np.array([[0, 1, 2]]))


def _preview(matcap, **keywords):
    view, projection = matcap_native.frame(_mesh(), (16, 16))
    return matcap_native.render_preview(_mesh(), matcap, view, projection, **keywords)


# What an attacker's inputs made the module say in the parser's or the system's words before.
HOSTILE = [
    ("preview size negative", lambda d: _preview(_result(), size=(-1, 16)), RecipeError,
     "size[0]: must be a whole number of at least 1 (got -1)"),
    ("preview samples past 64 bits", lambda d: _preview(_result(), samples=10**30), RecipeError,
     "samples: must be a whole number of at least 1 (got 1000000000000000000000000000000)"),
    ("sheet cell negative", lambda d: matcap_native.contact_sheet(_mesh(), [_result()], cell=(8, -3)), RecipeError,
     "cell[1]: must be a whole number of at least 1 (got -3)"),
    ("sheet columns negative", lambda d: matcap_native.contact_sheet(_mesh(), [_result()], columns=-2), RecipeError,
     "columns: must be a whole number of at least 1 (got -2)"),
    ("frame size of text", lambda d: matcap_native.frame(_mesh(), "big"), RecipeError,
     "size: must be two whole numbers (width, height)"),
    ("JSON text with a lone surrogate", lambda d: bake('{"size": "\ud800"}'), RecipeError,
     "recipe: is not valid text: the JSON holds a lone surrogate"),
    ("painting text with a lone surrogate", lambda d: paint('{"shapes": "\udfff"}'), RecipeError,
     "painting: is not valid text: the JSON holds a lone surrogate"),
    ("a number of 301 digits", lambda d: bake({"material": {"shininess": 1e300}}), RecipeError,
     "material.shininess: must be a number between 0 and 1000000 (got 1e300)"),
    ("an unknown field of 10 MB", lambda d: bake({"x" * 10_000_000: 1}), RecipeError,
     "x" * 40 + "…: unknown field; the recipe has version, size, samples, rotation, flip, texture, material, "
     "ambient_light, lights, environment"),
    ("a matcap's file", lambda d: _preview(_write(d, "m.png", "hello")), matcap_native.FileContentError,
     "{d}/m.png: not a readable matcap: the file is damaged or not a PNG image (the decoder says: Invalid PNG "
     "signature.)"),
    ("an environment image cut short", lambda d: bake({"environment": {"image": _write(d, "e.hdr", "#?RADIANCE\n")}}),
     matcap_native.FileContentError,
     "{d}/e.hdr: not a readable environment image: the file is damaged or not a Radiance HDR image (the decoder "
     "says: EOF in header)"),
    ("a matcap that is a folder", lambda d: _preview(d), MatcapIsADirectoryError,
     "[Errno 21] cannot open the matcap: it is a folder: '{d}'"),
    ("an empty image", lambda d: matcap_native.save_image(np.zeros((0, 0, 4), np.float32), os.path.join(d, "i.exr"),
                                                          "exr"), RecipeError,
     "image: is empty (0×0): an image needs a pixel at least"),
    ("an image of NaN", lambda d: matcap_native.save_image(np.full((2, 2, 3), np.nan, np.float32),
                                                           os.path.join(d, "i.exr"), "exr"), RecipeError,
     "image: holds NaN or infinite values (the first at row 0, column 0)"),
]

FILES = [
    ("save to nothing", lambda d: _result().save("", "png"), RecipeError,
     "path: is empty: name the file to write"),
    ("save onto a folder", lambda d: _result().save(d, "png"), MatcapIsADirectoryError,
     "[Errno 21] is a folder, not a file: '{d}'"),
    ("save onto a folder, overwriting", lambda d: _result().save(d, "png", overwrite=True), MatcapIsADirectoryError,
     "[Errno 21] is a folder, not a file: '{d}'"),
    ("save over a file", lambda d: _result().save(_write(d, "e.png", "x"), "png"), MatcapFileExistsError,
     "{d}/e.png: already exists (pass overwrite=True to replace it)"),
    ("save in a missing folder", lambda d: _result().save(os.path.join(d, "no", "a.png"), "png"), MatcapFileNotFoundError,
     "[Errno 2] cannot create a file in {d}/no: No such file or directory: '{d}/no/a.png'"),
    ("save as tiff", lambda d: _result().save(os.path.join(d, "a.tif"), "tiff"), RecipeError,
     'format: must be one of "png", "png16", "exr" or "exr2" (got "tiff")'),
    ("texture missing", lambda d: bake({"size": 8, "texture": {"image": os.path.join(d, "nope.png")}}),
     MatcapFileNotFoundError, "[Errno 2] cannot open the texture: No such file or directory: '{d}/nope.png'"),
    ("texture not an image", lambda d: bake({"size": 8, "texture": {"image": _write(d, "x.png", "hello")}}),
     matcap_native.FileContentError, "{d}/x.png: not a readable texture: the file is damaged or not a PNG image (the decoder says: "
     "Invalid PNG signature.)"),
    ("texture of no format", lambda d: bake({"size": 8, "texture": {"image": _write(d, "x.txt", "hello")}}),
     matcap_native.FileContentError, "{d}/x.txt: not a readable texture: not an image this build reads (PNG, JPEG, OpenEXR or "
     "Radiance HDR)"),
    ("recipe file missing", lambda d: matcap_native.read_recipe(os.path.join(d, "none.json")), MatcapFileNotFoundError,
     "[Errno 2] cannot open the recipe: No such file or directory: '{d}/none.json'"),
    ("recipe file with a slip", lambda d: matcap_native.read_recipe(
        _write(d, "r.json", '{\n  "size": 64,\n  "lights": [{"colour": [1, 1, 1]}]\n}')), RecipeError,
     'lights[0].colour: unknown field (did you mean "color"?); a light has type, direction, position, falloff, '
     "color, intensity; at line 3, column 25"),
    ("recipe file with a byte-order mark reads", lambda d: json.loads(matcap_native.read_recipe(
        _write(d, "bom.json", '\ufeff{"size": 64, "version": 3}'))), RecipeError,
     "version: the recipe is version 3, from a newer MatCap Creator; this one reads versions up to 2: update "
     "the add-on to use it; at line 1, column 25"),
    ("mesh missing", lambda d: matcap_native.load_mesh(os.path.join(d, "none.glb")), MatcapFileNotFoundError,
     "[Errno 2] cannot open the mesh: No such file or directory: '{d}/none.glb'"),
    ("mesh not a mesh", lambda d: matcap_native.load_mesh(_write(d, "x.png", "hello")), matcap_native.FileContentError,
     "{d}/x.png: not a glTF or OBJ file"),
    ("mesh index past the end", lambda d: matcap_native.load_mesh(_write(d, "m.obj", "v 0 0 0\nf 1 2 3\n")), matcap_native.FileContentError,
     "{d}/m.obj: line 2: face index 3 refers past the last of 1 vertices"),
    ("image of two channels", lambda d: matcap_native.save_image(np.zeros((4, 4, 2), np.float32),
                                                                 os.path.join(d, "i.png"), "png"), RecipeError,
     "image: must have 3 (RGB) or 4 (RGBA) channels (got 2)"),
]

TABLE = RECIPES + PAINTINGS + FILES + HOSTILE
# Whatever the parser would have said: none of it may reach the user.
JARGON = ("u32", "u64", "f64", "invalid type", "invalid value", "invalid length", "expected", "struct ",
          "variant", "map with", "sequence", "`")


@pytest.mark.parametrize("case, call, exception, message", TABLE, ids=[case for case, *_ in TABLE])
def test_each_bad_input_says_what_is_wrong_in_our_words(tmp_path, case, call, exception, message):
    d = str(tmp_path)
    with pytest.raises(exception) as raised:
        call(d)
    assert type(raised.value) is exception
    assert str(raised.value) == message.replace("{d}", d)
    assert not any(word in str(raised.value) for word in JARGON), str(raised.value)


BATCH = [
    ("no --out", ["bake", "x.json"], "matcap_creator: the following arguments are required: --out"),
    ("--size text", ["bake", "x.json", "--out", "{d}", "--size", "abc"],
     "matcap_creator: argument --size: must be a whole number between 1 and 8192 (got 'abc')"),
    ("--size negative", ["bake", "x.json", "--out", "{d}", "--size=-5"],
     "matcap_creator: argument --size: must be a whole number between 1 and 8192 (got '-5')"),
    ("--size too big", ["bake", "x.json", "--out", "{d}", "--size", "9000"],
     "matcap_creator: argument --size: must be a whole number between 1 and 8192 (got '9000')"),
    ("--format", ["bake", "x.json", "--out", "{d}", "--format", "tiff"],
     "matcap_creator: argument --format: must be \"exr\", \"exr2\", \"png\" or \"png16\" (got 'tiff')"),
    ("--backend", ["bake", "x.json", "--out", "{d}", "--backend", "GPU"],
     "matcap_creator: argument --backend: must be \"auto\", \"gpu\" or \"cpu\" (got 'GPU')"),
    ("--cell zero", ["contact-sheet", "--mesh", "m.obj", "--matcaps", "{d}", "--out", "s.png", "--cell", "0"],
     "matcap_creator: argument --cell: must be a whole number between 1 and 8192 (got '0')"),
    ("--out a file", ["bake", "{d}/r.json", "--out", "{d}/r.json"],
     "matcap_creator: --out {d}/r.json: is a file, not a folder"),
    ("recipe size negative", ["bake", "{d}/r.json", "--out", "{d}/out"],
     "[1/1] {d}/r.json: FAILED: size: must be a whole number between 1 and 8192 (got -5); at line 1, column 10"),
    ("recipe missing", ["bake", "{d}/none.json", "--out", "{d}/out"],
     "[1/1] {d}/none.json: FAILED: {d}/none.json: cannot open the recipe: No such file or directory"),
]


@pytest.mark.parametrize("case, argv, message", BATCH, ids=[case for case, *_ in BATCH])
def test_each_bad_batch_argument_exits_1_in_our_words(addon, tmp_path, capsys, case, argv, message):
    d = str(tmp_path)
    _write(d, "r.json", '{"size": -5}')
    capsys.readouterr()
    assert addon.cli.batch.execute([a.replace("{d}", d) for a in argv]) == 1
    assert capsys.readouterr().err.strip() == message.replace("{d}", d)


def test_a_content_error_names_its_file_as_an_oserror_does(tmp_path):
    path = _write(str(tmp_path), "x.png", "hello")
    with pytest.raises(OSError) as raised:
        matcap_native.Texture.load(path)
    assert type(raised.value) is matcap_native.FileContentError
    assert (raised.value.errno, raised.value.filename) == (None, path)
    assert raised.value.strerror.startswith("not a readable texture: ")
    assert str(raised.value) == f"{path}: {raised.value.strerror}"


def test_the_table_is_the_size_the_issue_asks():
    assert len(TABLE) + len(BATCH) >= 60


def test_the_add_on_reports_a_file_error_by_its_path_not_pythons_errno(addon, tmp_path):
    with pytest.raises(RuntimeError) as raised:
        bpy.ops.matcap.load_recipe(filepath=str(tmp_path / "none.json"))
    assert str(raised.value).strip() == f"Error: {tmp_path}/none.json: cannot open the recipe: No such file or directory"
    message = addon.core.native_errors.message
    assert message(FileNotFoundError(2, "No such file or directory", "/x/y.png")) == "/x/y.png: No such file or directory"
    assert message(OSError("disk on fire")) == "disk on fire", "no file: the error's own words"
    assert message(ValueError("size: must be a whole number")) == "size: must be a whole number"
    assert message(KeyError("k")) == "KeyError: 'k'", "a bug says what it is"
