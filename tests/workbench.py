"""Test helpers: a smooth sphere seen by an orthographic camera, rendered through Workbench
with a matcap, read back as linear floats."""

import os
import tempfile

import bmesh
import bpy
import numpy as np

# The camera frames [-FRAME/2, FRAME/2]² of the z = 0 plane; the unit sphere sits inside.
FRAME = 2.2


def add_sphere(scene) -> None:
    mesh = bpy.data.meshes.new("sphere")
    bm = bmesh.new()
    bmesh.ops.create_uvsphere(bm, u_segments=192, v_segments=96, radius=1.0)
    bm.to_mesh(mesh)
    bm.free()
    mesh.shade_smooth()
    scene.collection.objects.link(bpy.data.objects.new("sphere", mesh))
    camera = bpy.data.cameras.new("camera")
    camera.type = "ORTHO"
    camera.ortho_scale = FRAME
    camera_object = bpy.data.objects.new("camera", camera)
    camera_object.location = (0.0, 0.0, 5.0)
    scene.collection.objects.link(camera_object)
    scene.camera = camera_object


def render(scene, matcap: str, size: int = 128, base=(1.0, 1.0, 1.0), specular: bool = True) -> np.ndarray:
    """Render `scene` with `matcap` in SINGLE colour mode; (size, size, 3) linear, row 0 = top."""
    return render_rgba(scene, matcap, (size, size), base, specular, transparent=False)[..., :3].copy()


def set_up_render(scene, matcap: str, size, base=(1.0, 1.0, 1.0), specular=True, transparent=True) -> None:
    """Workbench renders of `scene` through its camera with `matcap` in SINGLE colour mode,
    AA and dither off, the film transparent (alpha 0 where no mesh is) unless `transparent`
    is False; the colour settings and the output as they are."""
    scene.render.engine = "BLENDER_WORKBENCH"
    scene.render.resolution_x, scene.render.resolution_y = size
    scene.render.resolution_percentage = 100
    scene.render.film_transparent = transparent
    scene.render.dither_intensity = 0.0
    scene.display.render_aa = "OFF"
    shading = scene.display.shading
    shading.light = "MATCAP"
    shading.studio_light = matcap
    shading.color_type = "SINGLE"
    shading.single_color = base
    shading.show_specular_highlight = specular


def render_rgba(scene, matcap: str, size, base=(1.0, 1.0, 1.0), specular=True, transparent=True) -> np.ndarray:
    """Render `scene` as `set_up_render` sets it up, Standard view transform: (height, width,
    4) linear floats, row 0 = top."""
    width, height = size
    set_up_render(scene, matcap, size, base, specular, transparent)
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    scene.view_settings.exposure = 0.0
    scene.view_settings.gamma = 1.0
    settings = scene.render.image_settings
    settings.file_format = "OPEN_EXR"
    settings.color_depth = "32"
    path = os.path.join(tempfile.mkdtemp(prefix="mcc-render-"), "render.exr")
    scene.render.filepath = path
    bpy.ops.render.render(write_still=True, scene=scene.name)
    image = bpy.data.images.load(path)
    pixels = np.empty(width * height * 4, dtype=np.float32)
    image.pixels.foreach_get(pixels)
    bpy.data.images.remove(image)
    return pixels.reshape(height, width, 4)[::-1].copy()


def sphere_normals(size: int):
    """View normals of the rendered sphere's pixels (orthographic) and the mask of pixels on it."""
    centres = ((np.arange(size) + 0.5) / size - 0.5) * FRAME
    x = np.broadcast_to(centres[None, :], (size, size))
    y = np.broadcast_to(-centres[:, None], (size, size))
    r2 = x * x + y * y
    on_sphere = r2 < 1.0
    z = np.sqrt(np.clip(1.0 - r2, 0.0, None))
    return np.stack([x, y, z], axis=-1), on_sphere


def matcap_lookup(image: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """Workbench's lookup (orthographic: uv = 0.496·N.xy + 0.5, v = 0 at the bottom), bilinear,
    clamped to the edge, of a (W, W, 3) image whose row 0 is the top."""
    w = image.shape[0]
    px = (0.496 * normals[..., 0] + 0.5) * w - 0.5
    py = (1.0 - (0.496 * normals[..., 1] + 0.5)) * w - 0.5
    x0 = np.floor(px).astype(int)
    y0 = np.floor(py).astype(int)
    tx = (px - x0)[..., None]
    ty = (py - y0)[..., None]
    at = lambda yy, xx: image[np.clip(yy, 0, w - 1), np.clip(xx, 0, w - 1)]  # noqa: E731
    top = at(y0, x0) * (1 - tx) + at(y0, x0 + 1) * tx
    bottom = at(y0 + 1, x0) * (1 - tx) + at(y0 + 1, x0 + 1) * tx
    return top * (1 - ty) + bottom * ty


def quadrant_means(image: np.ndarray, on_sphere: np.ndarray) -> dict[str, float]:
    size = image.shape[0]
    lum = image.sum(axis=-1)
    half = size // 2
    quads = {
        "upper left": (slice(0, half), slice(0, half)),
        "upper right": (slice(0, half), slice(half, size)),
        "lower left": (slice(half, size), slice(0, half)),
        "lower right": (slice(half, size), slice(half, size)),
    }
    return {k: float(lum[q][on_sphere[q]].mean()) for k, q in quads.items()}


