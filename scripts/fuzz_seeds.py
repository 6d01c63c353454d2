"""Write the fuzz targets' seed corpora (fuzz/corpus/<target>/seed_*) from the project's own
inputs: the shipped presets and the tests' recipes and paintings, the painter's reference
PNGs, small bakes saved in every matcap format, and a mesh exported by Blender's own glTF and
OBJ exporters. Run with the dev venv's Python (bpy and matcap_native): `.venv/bin/python
scripts/fuzz_seeds.py`. The fuzzers add what they find beside the seeds (docs/reliability.md)."""

import base64
import json
import pathlib
import re
import struct
import tempfile

import bpy
import matcap_native

ROOT = pathlib.Path(__file__).resolve().parent.parent
CORPUS = ROOT / "fuzz" / "corpus"

# Test inputs (tests/test_paint.py, tests/test_messages.py, native/core/src/schema.rs).
PAINTINGS = [
    {"width": 64, "height": 32, "background": [0, 0, 1],
     "shapes": [{"type": "circle", "center": [32, 16], "radius": 6, "color": [1, 0, 0]}]},
    {"width": 40, "height": 20, "shapes": [{"type": "triangle", "points": [[0, 0], [40, 5], [10, 20]],
                                           "colors": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}]},
    {"width": 16, "height": 8, "background": [0.5, 0.5, 0.5], "interpolation": "linear", "shapes": [
        {"type": "point", "position": [1, 2], "size": 3, "color": [1, 0, 0], "round": False, "opacity": 0.5},
        {"type": "circle", "center": [48, 24], "radius": 20, "color": [1, 0.9, 0.2], "edge_color": [0.6, 0, 0.4],
         "softness": 0.6, "opacity": 0.8},
        {"type": "sphere_circle", "longitude": 40, "latitude": 68, "angular_radius": 25, "color": [0.9, 0.9, 1],
         "edge_color": [0, 0.5, 1], "softness": 0.2},
    ]},
]
RECIPES = [
    {},
    {"size": 64, "samples": 4, "rotation": [10, 20, 30], "flip": True,
     "lights": [{"type": "point", "position": [0, 0, 1], "intensity": 2}, {"direction": [0, 0, -1]}]},
    {"size": 32, "material": {"shininess": 0}, "lights": [{"direction": [0, 1, 0], "color": [2, 2, 2]}]},
    {"size": 32, "material": {"shininess": 1e4, "ks": 1}, "ambient_light": [0, 0, 0]},
    {"size": 32, "texture": {"paint": PAINTINGS[2]}},
    {"size": 32, "texture": {"image": "checker.png"}},
]


def write(target: str, name: str, data: bytes) -> None:
    folder = CORPUS / target
    folder.mkdir(parents=True, exist_ok=True)
    (folder / f"seed_{name}").write_bytes(data)


def presets():
    for path in sorted((ROOT / "addon" / "presets").glob("*.py")):
        yield path.stem, re.search(r"r'''(.*?)'''", path.read_text(), re.S).group(1)


def image_file(path: pathlib.Path, file_format: str) -> bytes:
    """A 8×4 gradient saved by Blender as `file_format`."""
    image = bpy.data.images.new("seed", 8, 4, float_buffer=file_format in ("OPEN_EXR", "HDR"))
    image.pixels = [v for i in range(32) for v in (i / 32, 1 - i / 32, (i % 8) / 8, 1.0)]
    image.filepath_raw = str(path)
    image.file_format = file_format
    image.save()
    bpy.data.images.remove(image)
    return path.read_bytes()


def embedded_gltf(glb: bytes) -> str:
    """The .gltf of a GLB, its binary chunk as the buffer's data: URI (Blender 5.0's exporter
    writes no embedded .gltf)."""
    json_length = struct.unpack_from("<I", glb, 12)[0]
    document = json.loads(glb[20:20 + json_length])
    binary = glb[20 + json_length + 8:]
    document["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(binary).decode()
    return json.dumps(document)


def main():
    for name, text in presets():
        write("recipe_json", f"preset_{name}", text.encode())
    for i, recipe in enumerate(RECIPES):
        write("recipe_json", f"test_{i}", matcap_native.normalize_recipe(recipe).encode())
    for i, painting in enumerate(PAINTINGS):
        write("painting_json", f"test_{i}", json.dumps(painting, indent=1).encode())
    with tempfile.TemporaryDirectory() as out:
        out = pathlib.Path(out)
        # texture_file: the first byte picks the extension (png, jpg, exr, hdr).
        for png in sorted((ROOT / "tests" / "data" / "paint").glob("*.png"))[:2]:
            write("texture_file", png.stem, b"\0" + png.read_bytes())
        for pick, (extension, file_format) in enumerate([("png", "PNG"), ("jpg", "JPEG"), ("exr", "OPEN_EXR"),
                                                         ("hdr", "HDR")]):
            write("texture_file", f"blender_{extension}", bytes([pick]) + image_file(out / f"t.{extension}", file_format))
        bake = matcap_native.bake({"size": 8, "samples": 1})
        for file_format in ("exr2", "exr", "png"):
            bake.save(out / f"m.{file_format}", file_format)
            write("matcap_file", file_format, (out / f"m.{file_format}").read_bytes())
        # mesh_file: the first byte picks the extension (glb, gltf, obj).
        bpy.ops.wm.read_factory_settings(use_empty=True)
        bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=1)
        bpy.ops.export_scene.gltf(filepath=str(out / "s.glb"), export_format="GLB")
        (out / "s.gltf").write_text(embedded_gltf((out / "s.glb").read_bytes()))
        bpy.ops.wm.obj_export(filepath=str(out / "s.obj"), export_materials=False)
        for pick, extension in enumerate(("glb", "gltf", "obj")):
            write("mesh_file", extension, bytes([pick]) + (out / f"s.{extension}").read_bytes())


if __name__ == "__main__":
    main()
