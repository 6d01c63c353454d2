"""The scene as the native renderer takes it: evaluated meshes as numpy arrays (with
Blender's corner normals, so flat faces and sharp edges look as in the viewport), object
matrices and a camera's view and projection. No per-vertex Python loop: everything moves
through ``foreach_get``."""

import bpy
import matcap_native
import numpy as np


def mesh_arrays(mesh) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(positions, normals, indices) of a Mesh datablock's loop triangles, in object space:
    float32 (N, 3), float32 (N, 3), uint32 (M, 3). A mesh smooth all over (its normals are its
    vertices') is handed over as its vertices, shared by the triangles; any other one vertex per
    corner with its corner normal, which draws the same picture (6× the vertices to transform,
    on a subdivided mesh)."""
    mesh.calc_loop_triangles()
    count = len(mesh.loop_triangles)
    corners = np.empty(count * 3, dtype=np.int32)
    mesh.loop_triangles.foreach_get("vertices", corners)
    positions = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
    mesh.vertices.foreach_get("co", positions)
    positions = positions.reshape(-1, 3)
    if mesh.normals_domain == "POINT":
        normals = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
        mesh.vertex_normals.foreach_get("vector", normals)
        return positions, normals.reshape(-1, 3), corners.astype(np.uint32).reshape(count, 3)
    loops = np.empty(count * 3, dtype=np.int32)
    mesh.loop_triangles.foreach_get("loops", loops)
    normals = np.empty(len(mesh.corner_normals) * 3, dtype=np.float32)
    mesh.corner_normals.foreach_get("vector", normals)
    indices = np.arange(count * 3, dtype=np.uint32).reshape(count, 3)
    return positions[corners], normals.reshape(-1, 3)[loops], indices


def workbench_of(version: tuple[int, int, int]) -> str:
    """Whose Workbench Blender `version` draws with, as `matcap_native.render_preview` names it:
    4.2 LTS and 4.3 look perspective matcaps up through their own incident vector, 4.4 on
    through 5.0's (docs/preview.md; measured on 4.2.23, 4.3.0, 4.4.0, 4.5.18 and 5.0.1)."""
    return "4.2" if tuple(version) < (4, 4, 0) else "5.0"


WORKBENCH = workbench_of(bpy.app.version)


def object_entry(obj, depsgraph, base_color=None) -> dict:
    """`render_preview`'s entry for an object as the depsgraph evaluates it (modifiers
    applied): its mesh, world matrix and, if given, base colour."""
    evaluated = obj.evaluated_get(depsgraph)
    mesh = evaluated.to_mesh()
    try:
        entry = {"mesh": mesh_arrays(mesh), "matrix": np.array(evaluated.matrix_world, dtype=np.float64)}
    finally:
        evaluated.to_mesh_clear()
    if base_color is not None:
        entry["base_color"] = tuple(base_color)
    return entry


def camera_matrices(camera_object, depsgraph, width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """A camera object's view (world → camera) and OpenGL projection for a width×height
    image, as Workbench renders through it."""
    view = np.array(camera_object.matrix_world.inverted(), dtype=np.float64)
    projection = camera_object.calc_matrix_camera(depsgraph, x=width, y=height)
    return view, np.array(projection, dtype=np.float64)


def render_scene(scene, matcap, backend: str = "auto") -> np.ndarray:
    """The scene's visible meshes drawn natively with `matcap` (a BakeResult or a matcap file)
    through its camera at its render size, tinted as its Workbench single colour, as Workbench
    would draw them, on `backend` (as `matcap_native.render_preview` names it): float32
    (height, width, 4), linear, row 0 = the top. Raises what `native_errors.NATIVE_ERRORS`
    lists."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    scale = scene.render.resolution_percentage / 100
    width, height = max(1, round(scene.render.resolution_x * scale)), max(1, round(scene.render.resolution_y * scale))
    shading = scene.display.shading
    base = tuple(shading.single_color) if shading.color_type == "SINGLE" else (0.8, 0.8, 0.8)
    entries = [object_entry(o, depsgraph) for o in scene.objects if o.type == "MESH" and not o.hide_render]
    view, projection = camera_matrices(scene.camera, depsgraph, width, height)
    return matcap_native.render_preview(
        entries, matcap, view, projection, size=(width, height), base_color=base, backend=backend, workbench=WORKBENCH
    )
