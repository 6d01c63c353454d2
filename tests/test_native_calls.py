"""One road per job: the native calls each job makes, counted. A recipe is read once and baked
once, a bake travels to its file without a round trip through Python, and the install and the
preview use the bake in memory rather than baking again or reading the file back."""

import collections
import json
import types

import bpy
import matcap_native
import pytest
from test_batch import OBJ_QUAD


@pytest.fixture
def native_calls(monkeypatch):
    """A Counter of the calls made to `matcap_native`'s functions from here on, by name."""
    calls = collections.Counter()

    def counted(name, function):
        def call(*args, **kwargs):
            calls[name] += 1
            return function(*args, **kwargs)
        return call

    for name, value in vars(matcap_native).copy().items():
        if isinstance(value, types.BuiltinFunctionType) and not name.startswith("_"):
            monkeypatch.setattr(matcap_native, name, counted(name, value))
    return calls


@pytest.fixture
def world_recipes(tmp_path):
    """Two recipe files lit by Blender's bundled worlds, which the native layer finds by name."""
    paths = []
    for name, world in (("forest", "forest.exr"), ("city", "City.exr")):
        path = tmp_path / f"{name}.json"
        path.write_text(json.dumps({"size": 32, "environment": {"world": world}}))
        paths.append(str(path))
    return paths


def test_a_batch_reads_and_bakes_each_recipe_once_straight_into_its_file(addon, world_recipes, tmp_path, native_calls):
    assert addon.cli.batch.execute(["bake", *world_recipes, "--out", str(tmp_path / "out")]) == 0
    assert native_calls == {"read_recipe": 2, "bake_to_file": 2}
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["city.exr", "forest.exr"]


def test_install_and_preview_use_the_one_bake_in_memory(addon, world_recipes, tmp_path, user_matcaps, native_calls):
    mesh = tmp_path / "quad.obj"
    mesh.write_text(OBJ_QUAD)
    out = tmp_path / "out"
    argv = ["bake", *world_recipes, "--out", str(out), "--install", "--preview", str(mesh)]
    assert addon.cli.batch.execute(argv) == 0
    assert native_calls == {"load_mesh": 1, "frame": 1, "read_recipe": 2, "bake": 2, "render_preview": 2, "save_image": 2}
    assert sorted(p.name for p in out.iterdir()) == ["city.exr", "city_preview.png", "forest.exr", "forest_preview.png"]
    installed = sorted(p for p in user_matcaps.iterdir() if p.name.startswith(("mcc_forest_", "mcc_city_")))
    assert len(installed) == 2
    by_stem = {p.name.split("_")[1]: p for p in installed}
    for stem in ("forest", "city"):
        assert by_stem[stem].read_bytes() == (out / f"{stem}.exr").read_bytes(), "the install is the bake written"


def test_bake_and_apply_bakes_straight_into_the_studio_light_file(addon, scene, user_matcaps, native_calls):
    addon.blender.bake_service.settings_of(scene).size = 32
    assert bpy.ops.matcap.bake_and_apply() == {"FINISHED"}
    assert native_calls == {"bake_to_file": 1}, "the passes never travel through Python"
    name = scene.matcap_creator.installed_name
    assert (user_matcaps / name).is_file() and scene.display.shading.studio_light == name
