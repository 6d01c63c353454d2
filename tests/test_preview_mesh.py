"""The native preview renderer against Blender's Workbench: the same meshes,
camera and matcap drawn by both, compared pixel by pixel in display values."""

import importlib
import math
import pathlib
import subprocess
import sys

import bpy
import matcap_native
import numpy as np
import pytest
import workbench

SIZE = (256, 192)
BASE = (0.8, 0.8, 0.8)
# Bundled two-pass matcaps: smooth, HDR (a specular pass peaking near 158) and detailed.
BUNDLED = ("clay_brown.exr", "ceramic_lightbulb.exr", "metal_carpaint.exr")
# The bound: ≥ 99 % of pixels within 2/255 and a mean ≤ 0.5/255. With Workbench's normal
# buffer and 4.2's incident vector drawn as Workbench draws them, every case here reaches
# 99.98–100 % and 0.03–0.06/255 (docs/preview.md); the tighter bound holds them there, where
# either model alone falls to 66–99.8 % on the detailed matcaps.
WITHIN_2 = 0.999
MEAN = 0.2
LTS = bpy.app.version < (5, 0, 0)


def _bundled(name: str) -> str:
    return str(pathlib.Path(bpy.utils.system_resource("DATAFILES", path="studiolights/matcap")) / name)


def _smooth(obj) -> None:
    for polygon in obj.data.polygons:
        polygon.use_smooth = True


def _sphere(scene):
    bpy.ops.mesh.primitive_uv_sphere_add(segments=64, ring_count=32)
    _smooth(bpy.context.active_object)


def _suzanne(scene):
    bpy.ops.mesh.primitive_monkey_add()
    obj = bpy.context.active_object
    _smooth(obj)
    modifier = obj.modifiers.new("subdivision", "SUBSURF")
    # Renders use render levels, the depsgraph the viewport's: the same on both sides.
    modifier.levels = modifier.render_levels = 2


def _torus(scene):
    bpy.ops.mesh.primitive_torus_add(major_segments=64, minor_segments=24)
    _smooth(bpy.context.active_object)


def _turned_and_squashed(scene):
    _suzanne(scene)
    obj = bpy.context.active_object
    obj.rotation_euler = (0.4, -0.3, 0.7)
    obj.scale = (1.2, 0.6, 0.8)


def _flat(scene):
    # An icosphere's faces drawn flat: every corner takes its face's normal.
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=2)


MESHES = {"sphere": _sphere, "suzanne": _suzanne, "torus": _torus, "turned": _turned_and_squashed, "flat": _flat}


def _camera(scene, orthographic: bool):
    camera = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    scene.collection.objects.link(camera)
    scene.camera = camera
    camera.location = (2.2, -5.0, 1.6)
    # Looking at the origin.
    direction = -camera.location.normalized()
    camera.rotation_euler = direction.to_track_quat("-Z", "Y").to_euler()
    if orthographic:
        camera.data.type = "ORTHO"
        camera.data.ortho_scale = 3.2
    return camera


@pytest.fixture
def mesh_arrays(addon):
    return importlib.import_module(f"{addon.__name__}.blender.mesh_arrays")


def _native(mesh_arrays, scene, camera, matcap, flip=False, workbench=None):
    """The scene's meshes drawn natively through the scene's camera, as the add-on hands them
    over, matching this Blender's Workbench unless told another."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    entries = [mesh_arrays.object_entry(o, depsgraph) for o in scene.objects if o.type == "MESH"]
    view, projection = mesh_arrays.camera_matrices(camera, depsgraph, *SIZE)
    return matcap_native.render_preview(
        entries, matcap, view, projection, size=SIZE, base_color=BASE, background=(0, 0, 0, 0), flip=flip,
        workbench=workbench or mesh_arrays.WORKBENCH,
    )


def agreement(blender: np.ndarray, native: np.ndarray) -> dict:
    """Per pixel covered by both, the largest channel difference in 8-bit display values (sRGB,
    clipped, as Standard shows them); and the pixels covered by only one."""
    covered = (blender[..., 3] > 0.5, native[..., 3] > 0.5)
    both = covered[0] & covered[1]
    encode = lambda a: matcap_native.linear_to_srgb(np.ascontiguousarray(a[..., :3], dtype=np.float32))  # noqa: E731
    difference = np.abs(encode(blender) - encode(native)).max(axis=-1)[both] * 255
    return {
        "covered": int(both.sum()),
        "within 2": float((difference <= 2).mean()),
        "mean": float(difference.mean()),
        "silhouette": float((covered[0] ^ covered[1]).sum() / max(covered[0].sum(), 1)),
    }


def assert_agrees(blender, native, label: str) -> None:
    a = agreement(blender, native)
    assert a["covered"] > 2000, (label, a)
    # Silhouettes: at most 0.5 % of the covered pixels.
    assert a["silhouette"] <= 0.005, (label, a)
    assert a["within 2"] >= WITHIN_2 and a["mean"] <= MEAN, (label, a)


@pytest.fixture
def no_gpu_subdivision():
    # Workbench otherwise subdivides on the GPU with its own normals (docs/blender-matcaps.md).
    system = bpy.context.preferences.system
    before, system.use_gpu_subdivision = system.use_gpu_subdivision, False
    yield
    system.use_gpu_subdivision = before


@pytest.mark.parametrize("projection", ["perspective", "orthographic"])
@pytest.mark.parametrize("mesh", sorted(MESHES))
def test_native_preview_matches_workbench_with_bundled_matcaps(scene, mesh_arrays, no_gpu_subdivision, mesh, projection):
    MESHES[mesh](scene)
    camera = _camera(scene, projection == "orthographic")
    for matcap in BUNDLED:
        blender = workbench.render_rgba(scene, matcap, SIZE, BASE)
        native = _native(mesh_arrays, scene, camera, _bundled(matcap))
        assert_agrees(blender, native, f"{mesh}, {projection}, {matcap}")


@pytest.mark.parametrize("projection", ["perspective", "orthographic"])
def test_native_preview_matches_workbench_with_our_bake_in_memory_and_flipped(
    scene, mesh_arrays, no_gpu_subdivision, user_matcaps, projection
):
    _turned_and_squashed(scene)
    camera = _camera(scene, projection == "orthographic")
    recipe = {"size": 256, "material": {"shininess": 40, "ks": 0.8}, "lights": [{"direction": [-0.5, 0.6, 0.7]}]}
    baked = matcap_native.bake(recipe)
    path = user_matcaps / "mcc_preview_test.exr"
    baked.save(path, "exr2", overwrite=True)
    assert bpy.context.preferences.studio_lights.load(str(path), "MATCAP") is not None
    blender = workbench.render_rgba(scene, path.name, SIZE, BASE)
    assert_agrees(blender, _native(mesh_arrays, scene, camera, baked), f"our bake, {projection}")
    # Flip: Workbench with the mirrored file (its flip cannot be read back headless), ours with
    # flip=True on the unmirrored one.
    mirrored = user_matcaps / "mcc_preview_test_mirrored.exr"
    matcap_native.save_image(np.ascontiguousarray(baked.combined[:, ::-1]), mirrored, "exr", overwrite=True)
    plain = user_matcaps / "mcc_preview_test_plain.exr"
    matcap_native.save_image(np.ascontiguousarray(baked.combined), plain, "exr", overwrite=True)
    for p in (mirrored, plain):
        assert bpy.context.preferences.studio_lights.load(str(p), "MATCAP") is not None
    blender = workbench.render_rgba(scene, mirrored.name, SIZE, BASE)
    flipped = _native(mesh_arrays, scene, camera, str(plain), flip=True)
    assert_agrees(blender, flipped, f"flipped, {projection}")
    unflipped = _native(mesh_arrays, scene, camera, str(plain))
    assert agreement(blender, unflipped)["within 2"] < 0.9, "flip changes the picture"


def test_a_back_face_looks_as_workbench_shows_it(scene, mesh_arrays, no_gpu_subdivision):
    # A plane tilted away from the camera, seen from behind: Workbench looks the matcap up
    # with the normal as it is, pointing away (it turns it to the viewer to encode it in its
    # normal buffer and back when it decodes it).
    bpy.ops.mesh.primitive_plane_add(size=2.0)
    plane = bpy.context.active_object
    plane.rotation_euler = (math.radians(-60), 0.0, math.radians(20))
    camera = _camera(scene, False)
    blender = workbench.render_rgba(scene, "clay_brown.exr", SIZE, BASE)
    native = _native(mesh_arrays, scene, camera, _bundled("clay_brown.exr"))
    normal = (plane.matrix_world.to_3x3() @ plane.data.polygons[0].normal).normalized()
    towards_camera = (camera.matrix_world.translation - plane.matrix_world.translation).normalized()
    assert normal.dot(towards_camera) < 0, "the camera sees the plane's back"
    assert_agrees(blender, native, "back face")


def test_4_3_is_the_last_blender_drawn_through_4_2_s_incident_vector(mesh_arrays):
    # Measured (docs/preview.md): this file's tests pass on bpy 4.3.0 only as "4.2", and on
    # 4.4.0 and 4.5.18 only as "5.0".
    versions = [(4, 2, 0), (4, 2, 23), (4, 3, 0), (4, 3, 2), (4, 4, 0), (4, 5, 18), (5, 0, 1), (5, 1, 0)]
    assert [mesh_arrays.workbench_of(v) for v in versions] == ["4.2"] * 4 + ["5.0"] * 4


def test_each_blender_is_matched_through_its_own_incident_vector(scene, mesh_arrays, no_gpu_subdivision):
    # 4.2 LTS and 5.0 look perspective matcaps up through different incident vectors; drawn
    # as the other Blender would, the picture no longer agrees.
    _sphere(scene)
    other = "5.0" if mesh_arrays.WORKBENCH == "4.2" else "4.2"
    matcap = _bundled("metal_carpaint.exr")
    for projection in ("perspective", "orthographic"):
        camera = _camera(scene, projection == "orthographic")
        blender = workbench.render_rgba(scene, "metal_carpaint.exr", SIZE, BASE)
        native = _native(mesh_arrays, scene, camera, matcap)
        assert_agrees(blender, native, f"{mesh_arrays.WORKBENCH}, {projection}")
        as_other = _native(mesh_arrays, scene, camera, matcap, workbench=other)
        if projection == "perspective":
            assert agreement(blender, as_other)["within 2"] < 0.9, f"drawn as {other}"
        else:
            np.testing.assert_array_equal(as_other, native)


def test_empty_scene_renders_the_background(scene, mesh_arrays):
    camera = _camera(scene, False)
    depsgraph = bpy.context.evaluated_depsgraph_get()
    view, projection = mesh_arrays.camera_matrices(camera, depsgraph, 8, 6)
    image = matcap_native.render_preview([], _bundled("clay_brown.exr"), view, projection, size=(8, 6))
    assert image.shape == (6, 8, 4) and image.dtype == np.float32
    assert np.allclose(image, [0.05, 0.05, 0.05, 1.0])


# Exports the selection to glTF; run in this process (argv: None, the file, the format) or as a
# child's script (its arguments: the .blend to open first, the file, the format).
GLTF_EXPORT = """
import sys
argv = globals().get("argv") or sys.argv[1:]
import bpy, addon_utils
if argv[0]:
    bpy.ops.wm.open_mainfile(filepath=argv[0])
addon_utils.enable("io_scene_gltf2", default_set=True)
bpy.ops.export_scene.gltf(filepath=argv[1], export_format="GLB" if argv[2] == "glb" else "GLTF_SEPARATE",
                          use_selection=True, export_apply=True)
"""


@pytest.mark.parametrize("file_format", ["glb", "gltf", "obj"])
def test_a_file_exported_by_blender_renders_as_the_mesh_handed_over(scene, mesh_arrays, tmp_path, file_format):
    # Blender's own exporters (glTF: +Y up, OBJ: forward −Z, up Y, as its importers expect);
    # load_mesh converts back to +Z up and world space.
    _turned_and_squashed(scene)
    camera = _camera(scene, False)
    path = tmp_path / f"suzanne.{file_format}"
    bpy.ops.object.select_all(action="SELECT")
    camera.select_set(False)
    if file_format == "obj":
        bpy.ops.wm.obj_export(filepath=str(path), export_selected_objects=True, apply_modifiers=True)
    elif LTS:
        # Blender 4.2's bpy module crashes on exit after a glTF export: export from a child.
        blend = tmp_path / "scene.blend"
        bpy.ops.wm.save_as_mainfile(filepath=str(blend), copy=True)
        child = subprocess.run([sys.executable, "-c", GLTF_EXPORT, str(blend), str(path), file_format], capture_output=True)
        assert path.exists(), child.stderr.decode()[-2000:]
    else:
        exec(GLTF_EXPORT, {"argv": [None, str(path), file_format]})
    loaded = matcap_native.load_mesh(path)
    handed_over = _native(mesh_arrays, scene, camera, _bundled("clay_brown.exr"))
    depsgraph = bpy.context.evaluated_depsgraph_get()
    view, projection = mesh_arrays.camera_matrices(camera, depsgraph, *SIZE)
    from_file = matcap_native.render_preview(
        loaded, _bundled("clay_brown.exr"), view, projection, size=SIZE, base_color=BASE, background=(0, 0, 0, 0),
        workbench=mesh_arrays.WORKBENCH,
    )
    a = agreement(handed_over, from_file)
    assert a["covered"] > 2000 and a["within 2"] >= 0.999 and a["silhouette"] <= 0.001, a


def test_the_hand_over_shares_the_vertices_of_a_smooth_mesh_and_draws_the_same_picture(scene, mesh_arrays):
    # One vertex per corner, as Blender's loop triangles have them: the reference picture.
    def per_corner(mesh):
        mesh.calc_loop_triangles()
        count = len(mesh.loop_triangles)
        corners, loops = np.empty(count * 3, np.int32), np.empty(count * 3, np.int32)
        mesh.loop_triangles.foreach_get("vertices", corners)
        mesh.loop_triangles.foreach_get("loops", loops)
        co, normals = np.empty(len(mesh.vertices) * 3, np.float32), np.empty(len(mesh.corner_normals) * 3, np.float32)
        mesh.vertices.foreach_get("co", co)
        mesh.corner_normals.foreach_get("vector", normals)
        return co.reshape(-1, 3)[corners], normals.reshape(-1, 3)[loops], np.arange(count * 3, dtype=np.uint32).reshape(-1, 3)

    _suzanne(scene)
    smooth = bpy.context.active_object
    bpy.ops.mesh.primitive_cube_add(location=(2.5, 0, 0))  # flat faces: every corner its own
    cube = bpy.context.active_object
    # A sphere smooth but for its first 100 faces: one vertex per corner.
    bpy.ops.mesh.primitive_uv_sphere_add(location=(-2.5, 0, 0))
    mixed = bpy.context.active_object
    _smooth(mixed)
    for polygon in mixed.data.polygons[:100]:
        polygon.use_smooth = False
    camera = _camera(scene, orthographic=False)
    camera.location = (0.0, -12.0, 0.0)
    camera.rotation_euler = (1.5707963, 0.0, 0.0)
    depsgraph = bpy.context.evaluated_depsgraph_get()
    view, projection = mesh_arrays.camera_matrices(camera, depsgraph, *SIZE)
    matcap = _bundled("metal_carpaint.exr")
    for obj, vertices in ((smooth, "fewer"), (cube, "all"), (mixed, "all")):
        mesh = obj.evaluated_get(depsgraph).to_mesh()
        try:
            shared, reference = mesh_arrays.mesh_arrays(mesh), per_corner(mesh)
        finally:
            obj.evaluated_get(depsgraph).to_mesh_clear()
        corners = reference[0].shape[0]
        assert shared[2].shape == reference[2].shape
        # Each corner keeps its own position and normal.
        np.testing.assert_array_equal(shared[0][shared[2].ravel()], reference[0])
        np.testing.assert_array_equal(shared[1][shared[2].ravel()], reference[1])
        used = len(np.unique(shared[2]))
        if vertices == "fewer":
            assert used < corners / 5, f"{used} of {corners}"
        else:
            assert used == corners
        matrix = np.array(obj.matrix_world, dtype=np.float64)
        draw = lambda arrays: matcap_native.render_preview(  # noqa: E731
            {"mesh": arrays, "matrix": matrix}, matcap, view, projection, size=SIZE)
        np.testing.assert_array_equal(draw(shared), draw(reference))
