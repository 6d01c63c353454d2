"""The GPU path as Python sees it (inside bpy): the backends listed, the choice honoured and
reported, the GPU's bake close to the CPU's. `make test` sets MATCAP_REQUIRE_GPU, under which a
machine without an adapter fails these tests instead of skipping them (lavapipe in CI)."""

import json
import os
import time

import matcap_native
import numpy as np
import pytest

RECIPE = {"size": 96, "samples": 3, "material": {"shininess": 60.0}, "lights": [{"direction": [-0.5, 0.6, 0.6]}]}


def _share_within_one_code(a: np.ndarray, b: np.ndarray) -> float:
    """The share of pixels of two RGBA pictures whose every channel is within 1/255, display
    encoded (sRGB colour, alpha as it is)."""
    codes = lambda rgba: np.concatenate(  # noqa: E731
        [matcap_native.linear_to_srgb(np.ascontiguousarray(rgba[..., :3])), rgba[..., 3:]], -1
    ) * 255
    return float((np.abs(codes(a) - codes(b)) <= 1.0).all(-1).mean())


@pytest.fixture(scope="module")
def adapter():
    """The first GPU adapter found; a failure under MATCAP_REQUIRE_GPU where there is none."""
    found = [b for b in matcap_native.backends() if b["backend"] == "gpu"]
    if not found:
        if os.environ.get("MATCAP_REQUIRE_GPU"):
            pytest.fail("MATCAP_REQUIRE_GPU is set but no GPU adapter was found")
        pytest.skip("no GPU adapter (set MATCAP_REQUIRE_GPU=1 to fail instead)")
    print("GPU adapter:", found[0])
    return found[0]


def test_backends_list_the_cpu_then_each_adapter(adapter):
    listed = matcap_native.backends()
    assert listed[0] == {"backend": "cpu", "name": "CPU", "type": "cpu", "driver": "", "api": "", "hardware": True}
    for entry in listed[1:]:
        assert set(entry) == {"backend", "name", "type", "driver", "api", "hardware"}
        assert entry["type"] in {"discrete", "integrated", "virtual", "cpu", "other"}
        assert entry["hardware"] == (entry["type"] in {"discrete", "integrated", "virtual"})
        assert entry["name"] and entry["api"] in {"vulkan", "dx12", "metal", "gl"}


def test_the_gpu_bake_says_so_and_matches_the_cpu(adapter):
    on_gpu = matcap_native.bake(RECIPE, backend="gpu")
    on_cpu = matcap_native.bake(RECIPE, backend="cpu")
    assert on_gpu.backend == f"gpu: {adapter['name']} ({adapter['type']}, {adapter['api']})"
    assert on_cpu.backend == "cpu"
    for g, c in [(on_gpu.diffuse, on_cpu.diffuse), (on_gpu.specular, on_cpu.specular)]:
        assert g.shape == c.shape == (96, 96, 3) and g.dtype == np.float32
        assert not g.flags.writeable
        np.testing.assert_allclose(g, c, rtol=1e-4, atol=1e-5)


def test_a_texture_bakes_on_the_gpu(adapter):
    texture = np.random.default_rng(1).random((32, 64, 3), dtype=np.float32)
    on_gpu = matcap_native.bake(RECIPE, texture=matcap_native.Texture(texture), backend="gpu")
    on_cpu = matcap_native.bake(RECIPE, texture=texture, backend="cpu")
    np.testing.assert_allclose(on_gpu.combined, on_cpu.combined, rtol=1e-4, atol=1e-5)


def test_auto_never_picks_a_software_adapter(adapter):
    large = {**RECIPE, "size": 512, "samples": 4}
    made_by = matcap_native.bake(large, backend="auto").backend
    hardware = [b for b in matcap_native.backends()[1:] if b["hardware"]]
    assert made_by.startswith("gpu: ") if hardware else made_by == "cpu"


def test_a_bad_backend_names_the_field():
    with pytest.raises(ValueError, match=r'^backend: must be "auto", "gpu" or "cpu" \(got "metal"\)'):
        matcap_native.bake(RECIPE, backend="metal")
    with pytest.raises(ValueError, match=r"^backend:"):
        matcap_native.warm_up("fast")
    matcap_native.warm_up("auto")


def test_the_addon_bakes_on_the_chosen_backend(scene, addon, adapter):
    import bpy
    from blender_dev import ADDON_MODULE

    prefs = bpy.context.preferences.addons[ADDON_MODULE].preferences
    settings = addon.blender.bake_service.settings_of(scene)
    settings.size = 64
    try:
        prefs.backend = "GPU"
        assert addon.blender.bake_service.bake_scene(scene).backend.startswith(f"gpu: {adapter['name']}")
        # The live preview's worker thread bakes on the backend read when the recipe was given.
        background = addon.blender.bake_service.BackgroundBake("matcap-test")
        background.submit(scene, addon.blender.bake_service.recipe_for_bake(scene))
        deadline = time.monotonic() + 30
        while (result := background.take()) is None and time.monotonic() < deadline:
            time.sleep(0.01)
        assert result is not None and result.backend.startswith("gpu: ")
        prefs.backend = "CPU"
        assert addon.blender.bake_service.bake_scene(scene).backend == "cpu"
    finally:
        prefs.backend = "AUTO"


def test_the_preferences_show_the_adapter(addon, adapter):
    described = addon.blender.preferences.describe(adapter)
    assert adapter["name"] in described and adapter["api"] in described
    assert ("software" in described) == (adapter["type"] == "cpu")
    assert adapter in addon.blender.preferences.backends_found()


def test_a_preview_draws_on_the_gpu_as_on_the_cpu(adapter):
    from test_native_preview import _sphere

    mesh = matcap_native.Mesh(*_sphere())
    matcap = matcap_native.bake({"size": 64, "samples": 2})
    view, projection = matcap_native.frame(mesh, (160, 120))
    arguments = dict(size=(160, 120), samples=2, report_backend=True)
    on_gpu, gpu_made_it = matcap_native.render_preview(mesh, matcap, view, projection, backend="gpu", **arguments)
    on_cpu, cpu_made_it = matcap_native.render_preview(mesh, matcap, view, projection, backend="cpu", **arguments)
    assert gpu_made_it.startswith(f"gpu: {adapter['name']}") and cpu_made_it == "cpu"
    assert on_gpu.shape == on_cpu.shape == (120, 160, 4) and on_gpu.dtype == np.float32
    within = _share_within_one_code(on_gpu, on_cpu)
    assert within >= 0.995, f"{within:.2%} of pixels within 1/255"
    assert (on_cpu[..., :3] != (0.05, 0.05, 0.05)).any(-1).mean() > 0.1, "the sphere is in the picture"
    plain = matcap_native.render_preview(mesh, matcap, view, projection, size=(160, 120), samples=2, backend="cpu")
    assert isinstance(plain, np.ndarray) and np.array_equal(plain, on_cpu)


def test_exports_and_the_batch_bake_on_the_chosen_backend(addon, adapter, tmp_path, capsys):
    recipe = {**RECIPE, "size": 64}
    made_by = matcap_native.bake_to_file(recipe, tmp_path / "gpu.exr", "exr2", backend="gpu")
    assert made_by.startswith(f"gpu: {adapter['name']}")
    assert matcap_native.bake_to_file(recipe, tmp_path / "cpu.exr", "exr2", backend="cpu") == "cpu"
    with pytest.raises(FileExistsError):
        matcap_native.bake_to_file(recipe, tmp_path / "gpu.exr", "exr2", backend="gpu")
    file = tmp_path / "clay.json"
    file.write_text(json.dumps(recipe))
    mesh = tmp_path / "tri.obj"
    mesh.write_text("v 0 0 0\nv 1 0 0\nv 0 0 1\nf 1 2 3\n")
    argv = ["bake", str(file), "--out", str(tmp_path / "out"), "--backend", "gpu", "--preview", str(mesh)]
    assert addon.cli.batch.execute(argv) == 0
    line = capsys.readouterr().out.splitlines()[0]
    assert f", gpu: {adapter['name']}" in line and (tmp_path / "out" / "clay.exr").is_file(), line
    assert (tmp_path / "out" / "clay_preview.png").is_file()
    assert addon.cli.batch.execute(["bake", str(file), "--out", str(tmp_path / "o2"), "--backend", "cpu"]) == 0
    assert capsys.readouterr().out.splitlines()[0].endswith(" ms, cpu)")


@pytest.mark.parametrize("projection", ["perspective", "orthographic"])
def test_the_preview_issues_scenes_draw_on_the_gpu_as_on_the_cpu(scene, addon, adapter, projection):
    """The GPU preview on the CPU preview's scenes (tests/test_preview_mesh.py: a sphere, Suzanne
    subdivided, a torus, Suzanne turned and squashed, flat faces), through the add-on's
    hand-over, with a detailed bundled matcap: ≥ 99.5 % of pixels within 1/255."""
    import importlib

    import bpy
    import test_preview_mesh as scenes

    mesh_arrays = importlib.import_module(f"{addon.__name__}.blender.mesh_arrays")
    matcap = scenes._bundled("metal_carpaint.exr")
    for name, add in sorted(scenes.MESHES.items()):
        bpy.ops.wm.read_homefile(use_empty=True)
        scene = bpy.context.scene
        add(scene)
        camera = scenes._camera(scene, projection == "orthographic")
        depsgraph = bpy.context.evaluated_depsgraph_get()
        entries = [mesh_arrays.object_entry(o, depsgraph) for o in scene.objects if o.type == "MESH"]
        view, projection_matrix = mesh_arrays.camera_matrices(camera, depsgraph, *scenes.SIZE)
        drawn = {
            backend: matcap_native.render_preview(
                entries, matcap, view, projection_matrix, size=scenes.SIZE, base_color=scenes.BASE,
                background=(0, 0, 0, 0), samples=2, backend=backend, workbench=mesh_arrays.WORKBENCH,
            )
            for backend in ("gpu", "cpu")
        }
        within = _share_within_one_code(drawn["gpu"], drawn["cpu"])
        assert (drawn["cpu"][..., 3] > 0.5).mean() > 0.05, f"{name}: the mesh is in the picture"
        assert within >= 0.995, f"{name}, {projection}: {within:.3%} of pixels within 1/255"


def test_without_an_adapter_auto_bakes_on_the_cpu_and_gpu_says_why():
    """No adapter (WGPU_BACKEND names an API this machine has none of): the CPU is all
    `backends()` lists, "auto" bakes there, "gpu" raises BackendError (a RuntimeError) naming
    the field."""
    import subprocess
    import sys

    script = (
        "import matcap_native\n"
        "print([b['backend'] for b in matcap_native.backends()])\n"
        "print(matcap_native.bake({'size': 600}, backend='auto').backend)\n"
        "try:\n"
        "    matcap_native.bake({'size': 16}, backend='gpu')\n"
        "except RuntimeError as e:\n"
        "    print('RuntimeError', type(e).__name__, e)\n"
    )
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120,
                         env={**os.environ, "WGPU_BACKEND": "dx12"})
    assert run.returncode == 0, run.stderr[-2000:]
    listed, auto, gpu = run.stdout.strip().splitlines()
    assert listed == "['cpu']" and auto == "cpu"
    assert gpu.startswith("RuntimeError BackendError backend: no GPU adapter was found"), gpu
