"""How long a matcap preview on a mesh takes: Suzanne subdivided four times
(about 250,000 triangles, smooth), at 1024², with a bundled matcap, drawn natively by
`matcap_native.render_preview` and by Blender's Workbench (F12, AA off) from the same camera,
in one run on this machine. Medians over repeated calls; the native figure is the call with
a `Mesh` already built and the matcap file already decoded (its decoded copy is cached), and
the hand-over from Blender (`addon/blender/mesh_arrays.py`) and a first call are reported beside it.

    .venv/bin/python scripts/preview_speed.py

`measure()` returns the figures as a dict, for scripts/report.py."""

import os
import pathlib
import statistics
import sys
import tempfile
import time

SIZE = 1024
MATCAP = "clay_brown.exr"


def _scene():
    if "bpy" not in sys.modules:
        os.environ["BLENDER_USER_RESOURCES"] = tempfile.mkdtemp(prefix="mcc-user-")
    import bpy

    bpy.ops.wm.read_homefile(use_empty=True)
    bpy.context.preferences.system.use_gpu_subdivision = False
    scene = bpy.context.scene
    bpy.ops.mesh.primitive_monkey_add()
    suzanne = bpy.context.active_object
    for polygon in suzanne.data.polygons:
        polygon.use_smooth = True
    subdivision = suzanne.modifiers.new("subdivision", "SUBSURF")
    subdivision.levels = subdivision.render_levels = 4
    camera = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    scene.collection.objects.link(camera)
    scene.camera = camera
    camera.location = (0.0, -4.0, 0.0)
    camera.rotation_euler = (1.5707963, 0.0, 0.0)
    return scene, suzanne, camera


def _median_ms(call, runs: int) -> float:
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        call()
        times.append((time.perf_counter() - start) * 1e3)
    return statistics.median(times)


def measure() -> dict:
    scene, suzanne, camera = _scene()
    import bpy
    import matcap_native

    # The hand-over module alone (it imports nothing of the add-on), without enabling it.
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "addon" / "blender"))
    import mesh_arrays

    matcap = str(pathlib.Path(bpy.utils.system_resource("DATAFILES", path="studiolights/matcap")) / MATCAP)
    depsgraph = bpy.context.evaluated_depsgraph_get()
    start = time.perf_counter()
    entry = mesh_arrays.object_entry(suzanne, depsgraph)
    hand_over = (time.perf_counter() - start) * 1e3
    mesh = matcap_native.Mesh(*entry["mesh"])
    view, projection = mesh_arrays.camera_matrices(camera, depsgraph, SIZE, SIZE)
    draw = lambda m: matcap_native.render_preview(m, matcap, view, projection, size=(SIZE, SIZE))  # noqa: E731
    first = _median_ms(lambda: draw(mesh), 1)
    native = _median_ms(lambda: draw(mesh), 15)
    from_arrays = _median_ms(lambda: draw(entry), 5)

    scene.render.engine = "BLENDER_WORKBENCH"
    scene.render.resolution_x = scene.render.resolution_y = SIZE
    scene.render.resolution_percentage = 100
    scene.display.render_aa = "OFF"
    shading = scene.display.shading
    shading.light = "MATCAP"
    shading.studio_light = MATCAP
    shading.color_type = "SINGLE"
    bpy.ops.render.render(scene=scene.name)
    workbench = _median_ms(lambda: bpy.ops.render.render(scene=scene.name), 5)
    return {
        "triangles": len(entry["mesh"][2]),
        "size": SIZE,
        "matcap": MATCAP,
        "native render_preview, Mesh built, matcap decoded once (ms)": round(native, 1),
        "native, the mesh as the add-on's arrays each call (ms)": round(from_arrays, 1),
        "native, first call (the matcap file decoded) (ms)": round(first, 1),
        "hand-over from Blender, evaluated mesh to arrays (ms)": round(hand_over, 1),
        "Workbench F12 render, same camera and size (ms)": round(workbench, 1),
    }


if __name__ == "__main__":
    for name, value in measure().items():
        print(f"{name}: {value}")
