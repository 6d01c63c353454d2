"""Hostile inputs from an attacker's review: each ends as a clear error naming the input (or a
documented result), never a panic across the boundary, an abort, a hang or memory past the
bounds docs/reliability.md states. Memory cases run in a child process under an address-space
limit; cases that could block run in one under a time limit."""

import os

import hostile
import matcap_native
import numpy as np
import pytest

GIB = 1 << 30


def _finite(result) -> bool:
    return all(np.isfinite(a).all() for a in (result.diffuse, result.specular, result.combined))


# Panics


def test_environments_at_the_half_float_clamp_bake_to_finite_values(tmp_path):
    clamp = tmp_path / "clamp.exr"
    matcap_native.save_image(np.full((4, 8, 3), 65504, np.float32), str(clamp), "exr")
    sky = np.full((128, 256, 3), 0.5, np.float32)
    yy, xx = np.mgrid[:128, :256]
    sky[(yy - 40) ** 2 + (xx - 128) ** 2 < 30 ** 2] = 1e5
    disc = tmp_path / "disc.exr"
    matcap_native.save_image(sky, str(disc), "exr")
    for path in (clamp, hostile.hdr_with_exponent_255(tmp_path / "sun.hdr"), disc):
        for shininess in (1, 50, 5000):
            recipe = {"size": 16, "environment": {"image": str(path)}, "material": {"shininess": shininess}}
            assert _finite(matcap_native.bake(recipe)), (path.name, shininess)


@pytest.mark.parametrize("in_job", [False, True], ids=["direct", "long work"])
def test_a_panic_is_an_ordinary_exception_and_the_module_goes_on(in_job):
    with pytest.raises(matcap_native.InternalError, match="internal error, please report it .*a fault the tests"):
        matcap_native._panic_for_tests(in_job)
    assert issubclass(matcap_native.InternalError, RuntimeError)
    assert matcap_native.bake({"size": 4}).size == 4


# Aborts and memory bombs, under an address-space limit


@pytest.mark.parametrize("call, message", [
    ('matcap_native.bake({"lights": range(10**10)})', "lights: has 10000000000 items: the recipe holds more than"),
    ('matcap_native.bake({"rotation": range(10**8)})', "rotation: has 100000000 items: the recipe holds more than"),
    ('matcap_native.paint({"shapes": range(10**10)})', "shapes: has 10000000000 items: the painting holds more"),
    ('matcap_native.bake({"texture": {"paint": {"shapes": [{"type": "point", "position": range(10**9)}]}}})',
     "texture.paint.shapes[0].position: has 1000000000 items"),
    ("matcap_native.contact_sheet(MESH, range(10**10))", "matcaps: has 10000000000 items; a sheet has at most 4096"),
    ("matcap_native.contact_sheet(MESH, [matcap_native.bake({'size': 8})], labels=range(10**10))",
     "labels: has 10000000000 items; a sheet has at most 4096"),
], ids=["lights", "rotation", "shapes", "nested", "sheet matcaps", "sheet labels"])
def test_a_sequence_is_checked_against_its_bound_before_room_is_made_for_it(call, message):
    code = hostile.TRY + f"""
MESH = matcap_native.Mesh(np.eye(3, dtype=np.float32), None, np.array([[0, 1, 2]]))
attempt(lambda: {call})
"""
    done = hostile.outcome(hostile.run_limited(code, 1.5, timeout=60))
    assert done.get("error") == "RecipeError", done
    assert done["message"].startswith(message), done


@pytest.mark.parametrize("rows", [2 * 10**8, 10**9])
def test_a_mesh_s_arrays_are_checked_before_they_are_copied(rows):
    code = hostile.TRY + f"""
positions = np.broadcast_to(np.zeros(3, np.float32), ({rows}, 3))
attempt(lambda: matcap_native.Mesh(positions, None, np.array([[0, 1, 2]])))
"""
    done = hostile.outcome(hostile.run_limited(code, 1.5))
    assert done == {"error": "RecipeError",
                    "message": f"mesh.positions: has {rows} rows, over the 134217728 a mesh may have"}, done


def test_mesh_indices_must_be_whole_numbers():
    positions = np.eye(3, dtype=np.float32)
    with pytest.raises(ValueError, match=r"^mesh.indices: must be whole numbers, vertex indices \(got 2.5 in row 0\)$"):
        matcap_native.Mesh(positions, None, [[0, 1, 2.5]])
    assert matcap_native.Mesh(positions, None, np.array([[0.0, 1.0, 2.0]])).indices.tolist() == [[0, 1, 2]]


def test_a_grey_float_exr_of_16384_squared_stays_within_its_bound(tmp_path):
    # 1 MB on disk, 1 GiB of floats decoded: the decoder's buffer and the texels it is averaged
    # down to (4096², 192 MiB), not three copies of the channel besides (4.3 GB before).
    grey = hostile.exr_of_zeros(tmp_path / "grey.exr", 16384, 16384, ["Y"])
    rgb = hostile.exr_of_zeros(tmp_path / "rgb.exr", 16384, 5461, ["R", "G", "B"])
    assert os.path.getsize(grey) < 2_000_000
    code = hostile.TRY + f"""
for path in [{str(grey)!r}, {str(rgb)!r}]:
    attempt(lambda: matcap_native.Texture.load(path))
"""
    done = hostile.run_limited(code, 2.25, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.split("\n")[:2] == ['{"ok": "<Texture 4096\\u00d74096>"}', '{"ok": "<Texture 8192\\u00d72731>"}']


def test_an_exr_of_many_parts_is_bounded_over_all_of_them(tmp_path):
    # Six ZIP parts of 8192² half-float RGB zeros: each under the bound, 4.5 GiB together
    # (9.3 GB of memory before, as a matcap).
    parts = hostile.exr_of_zeros(tmp_path / "parts.exr", 8192, 8192, ["diffuse.B", "diffuse.G", "diffuse.R"], parts=6,
                                 pixel_type=1)
    assert os.path.getsize(parts) < 8_000_000
    code = hostile.TRY + f"""
MESH = matcap_native.Mesh(np.eye(3, dtype=np.float32), None, np.array([[0, 1, 2]]))
view, projection = matcap_native.frame(MESH, (16, 16))
attempt(lambda: matcap_native.render_preview(MESH, {str(parts)!r}, view, projection, (16, 16)))
attempt(lambda: matcap_native.Texture.load({str(parts)!r}))
"""
    done = hostile.run_limited(code, 1.5)
    assert done.returncode == 0, done.stderr[-2000:]
    for line, what in zip(done.stdout.strip().split("\n"), ["matcap", "texture"]):
        assert line == ('{"error": "FileContentError", "message": "' + str(parts) + f': not a readable {what}: too large: '
                        'at most 16384 pixels a side and 1024 MiB decoded are read"}'), line


# Hangs


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="FIFOs are a POSIX thing")
def test_a_fifo_named_as_any_input_is_refused_at_once(tmp_path):
    fifo = tmp_path / "pipe.exr"
    os.mkfifo(fifo)
    gltf = tmp_path / "m.gltf"
    os.mkfifo(tmp_path / "buffer.bin")
    gltf.write_text('{"asset": {"version": "2.0"}, "buffers": [{"uri": "buffer.bin", "byteLength": 36}],'
                    ' "bufferViews": [{"buffer": 0, "byteLength": 36}],'
                    ' "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],'
                    ' "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],'
                    ' "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0}')
    code = hostile.TRY + f"""
fifo = {str(fifo)!r}
MESH = matcap_native.Mesh(np.eye(3, dtype=np.float32), None, np.array([[0, 1, 2]]))
view, projection = matcap_native.frame(MESH, (16, 16))
attempt(lambda: matcap_native.Texture.load(fifo))
attempt(lambda: matcap_native.bake({{"size": 8, "texture": {{"image": fifo}}}}))
attempt(lambda: matcap_native.bake({{"size": 8, "environment": {{"image": fifo}}}}))
attempt(lambda: matcap_native.render_preview(MESH, fifo, view, projection, (16, 16)))
attempt(lambda: matcap_native.contact_sheet(MESH, [fifo]))
attempt(lambda: matcap_native.load_mesh(fifo))
attempt(lambda: matcap_native.load_mesh({str(gltf)!r}))
attempt(lambda: matcap_native.read_recipe(fifo))
attempt(lambda: matcap_native.environment_warnings(fifo))
"""
    done = hostile.run_limited(code, 4, timeout=60)
    lines = done.stdout.strip().split("\n")
    assert len(lines) == 9, done.stderr[-2000:]
    import json
    said = [json.loads(line) for line in lines]
    nouns = ["texture", "texture", "environment image", "matcap", "matcap", "mesh", "glTF buffer", "recipe",
             "environment image"]
    for outcome, noun in zip(said, nouns):
        assert outcome.get("error") == "FileContentError", outcome
        assert outcome["message"].endswith(f"cannot open the {noun}: it is a pipe (FIFO)"), outcome


def test_a_recipe_file_is_bounded(tmp_path):
    big = tmp_path / "big.json"
    with open(big, "wb") as f:
        f.write(b'{"size": 64, "pad": "')
        f.truncate(65 << 20)
    with pytest.raises(matcap_native.FileContentError) as raised:
        matcap_native.read_recipe(str(big))
    assert str(raised.value) == f"{big}: the file is {65 << 20} bytes, over the 64 MiB a recipe file may have"
    assert raised.value.filename == str(big) and raised.value.errno is None


# Environments


def test_a_strip_of_an_environment_bakes_at_once():
    # 1×16384: its lobe maps read a level of at most 1024 rows (10.7 s before, all 16384).
    strip = np.full((16384, 1, 3), 0.25, np.float32)
    path = os.path.join(os.environ.get("TMPDIR", "/tmp"), f"strip-{os.getpid()}.exr")
    matcap_native.save_image(strip, path, "exr", overwrite=True)
    try:
        result = matcap_native.bake({"size": 16, "environment": {"image": path}, "material": {"shininess": 1e5}})
        assert _finite(result)
        assert (result.diffuse[4:12, 4:12] > 0).all()
    finally:
        os.remove(path)
