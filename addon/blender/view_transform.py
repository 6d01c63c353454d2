"""Scene-linear colours as a scene shows its renders: through its display device, view
transform, look, exposure and gamma, as Workbench's renders are shown in the Image Editor and
saved. The `bpy` module ships no PyOpenColorIO, so the transform is Blender's own, sampled once
per setting into look-up tables: a float Image holding scene-linear colours is saved through
Blender's colour management with the scene's settings (`Image.save_render`, a 16-bit PNG) and
read back.

Both tables are spaced evenly in log2 of the exposed value, from 2⁻¹⁵ (black within 1e-4 in
every transform) to 2¹¹ (AgX and Filmic reach white at about 2¹⁰), with a node at exactly 1.0,
where Standard clips. A curve per channel, 48 samples a stop, holds what the transform does to
greys; a grid of 79³ colours, three nodes a stop, holds what it does beyond that, interpolated
trilinearly. Transforms that work on each channel alone (Standard, Filmic) are then exact to
the curve's sampling, and the others (AgX mixes the channels) close (docs/preview.md).

The colours are saved with a scene of its own that copies those settings, so the user's scene,
its output settings included, is never touched (a render under way writes its frames with
them); white balance and curves are not copied. Blender refuses to write that scene's settings
while it draws a panel or a menu: there `table` raises AttributeError before it makes
anything, and tables are made from a timer the sidebar's panel asks for (preview.icon_id)."""

import collections
import os
import shutil
import tempfile

import bpy
import numpy as np

LOG2_LOWEST = -15
LOG2_HIGHEST = 11
NODES_PER_STOP = 3
NODES = (LOG2_HIGHEST - LOG2_LOWEST) * NODES_PER_STOP + 1
# A multiple of NODES_PER_STOP: every node of the grid is a sample of the curve.
CURVE_PER_STOP = 48
CURVE = (LOG2_HIGHEST - LOG2_LOWEST) * CURVE_PER_STOP + 1
# Tables kept (a few scenes, or settings tried back and forth), 6 MB each.
KEPT = 4
# What making a table raises: Blender could not write or read its file.
ERRORS = (OSError, RuntimeError)

_tables: collections.OrderedDict = collections.OrderedDict()


def settings(scene) -> tuple:
    """What a scene's display transform depends on: (display device, view transform, look,
    exposure, gamma)."""
    view = scene.view_settings
    return (scene.display_settings.display_device, view.view_transform, view.look, view.exposure, view.gamma)


class Table:
    """One scene's display transform as look-up tables: `apply` turns scene-linear RGB into the
    display values the scene shows."""

    def __init__(self, key: tuple, exposure: float, curve: np.ndarray, grid: np.ndarray):
        # `curve`: (CURVE, 3) display values of greys; `grid`: (NODES³, 3) display values of
        # the grid's colours, red slowest, blue fastest.
        self.settings = key
        self._exposure = np.float32(exposure)
        self._curves = [np.ascontiguousarray(curve[:, channel], dtype=np.float32) for channel in range(3)]
        # What the grid holds beyond the curve of each channel's own input.
        at_nodes = curve[:: CURVE_PER_STOP // NODES_PER_STOP]
        beyond = grid.reshape(NODES, NODES, NODES, 3).copy()
        beyond[..., 0] -= at_nodes[:, None, None, 0]
        beyond[..., 1] -= at_nodes[None, :, None, 1]
        beyond[..., 2] -= at_nodes[None, None, :, 2]
        self._beyond = [np.ascontiguousarray(beyond[..., channel].ravel(), dtype=np.float32) for channel in range(3)]

    def apply(self, rgb: np.ndarray) -> np.ndarray:
        """Display values (float32, the shape of `rgb`, 0 to 1) of scene-linear `rgb` (..., 3)."""
        shape = rgb.shape
        # Per channel and pixel, each a contiguous row: the lookups run on whole rows.
        linear = np.ascontiguousarray(np.reshape(rgb, (-1, 3)).T, dtype=np.float32)
        np.clip(linear, np.float32(2.0**-40), np.float32(2.0**40), out=linear)
        # Stops above the lowest, clamped to the tables.
        stops = np.log2(linear)
        stops += self._exposure - np.float32(LOG2_LOWEST)
        np.clip(stops, 0.0, np.float32(LOG2_HIGHEST - LOG2_LOWEST), out=stops)
        shown = _along_curves(self._curves, stops)
        node, weight = _cells(stops * np.float32(NODES_PER_STOP), NODES)
        low = node[0] * (NODES * NODES) + node[1] * NODES + node[2]
        corners = [low, low + 1, low + NODES, low + NODES + 1]
        corners += [corner + NODES * NODES for corner in corners]
        red, green, blue = weight
        for channel, plane in enumerate(self._beyond):
            v = [plane.take(corner) for corner in corners]
            near = v[0] + (v[1] - v[0]) * blue
            near += (v[2] + (v[3] - v[2]) * blue - near) * green
            far = v[4] + (v[5] - v[4]) * blue
            far += (v[6] + (v[7] - v[6]) * blue - far) * green
            near += (far - near) * red
            shown[channel] += near
        return shown.T.reshape(shape)


def _cells(position: np.ndarray, count: int) -> tuple[np.ndarray, np.ndarray]:
    """For positions 0 to count − 1 on a table of `count` samples: each one's lower sample and
    its weight towards the next."""
    node = position.astype(np.int32)
    np.minimum(node, count - 2, out=node)
    return node, position - node.astype(np.float32)


def _along_curves(curves, stops: np.ndarray) -> np.ndarray:
    """Each channel's row of `stops` looked up on its own curve, linearly."""
    sample, weight = _cells(stops * np.float32(CURVE_PER_STOP), CURVE)
    shown = np.empty_like(stops)
    for channel, curve in enumerate(curves):
        low = curve.take(sample[channel])
        shown[channel] = low + (curve.take(sample[channel] + 1) - low) * weight[channel]
    return shown


def cached(scene) -> Table | None:
    """The scene's table if it has been made."""
    found = _tables.get(settings(scene))
    if found is not None:
        _tables.move_to_end(found.settings)
    return found


def table(scene) -> Table:
    """The scene's table, made now if its settings have none yet. Raises `ERRORS`, and
    AttributeError while Blender draws (no datablock can be written then)."""
    found = cached(scene)
    if found is None:
        found = _make(scene)
        _tables[found.settings] = found
        while len(_tables) > KEPT:
            _tables.popitem(last=False)
    return found


def _colours(exposure: float) -> np.ndarray:
    """The scene-linear RGBA colours to save, whose exposed values are the samples: the greys
    of the curve, then the grid (red slowest), (CURVE + NODES³, 4)."""
    greys = np.exp2(np.arange(CURVE) / CURVE_PER_STOP + LOG2_LOWEST - exposure).astype(np.float32)
    nodes = np.exp2(np.arange(NODES) / NODES_PER_STOP + LOG2_LOWEST - exposure).astype(np.float32)
    rgba = np.ones((CURVE + NODES**3, 4), dtype=np.float32)
    rgba[:CURVE, :3] = greys[:, None]
    grid = rgba[CURVE:].reshape(NODES, NODES, NODES, 4)
    grid[..., 0] = nodes[:, None, None]
    grid[..., 1] = nodes[None, :, None]
    grid[..., 2] = nodes[None, None, :]
    return rgba


def _make(scene) -> Table:
    key = settings(scene)
    display_device, view, look, exposure, gamma = key
    saving = bpy.data.scenes.new("matcap view transform")
    try:
        # First, so that where Blender refuses writes (it draws) nothing more is made. The view
        # transforms a display offers, and the looks a view transform offers, depend on it.
        saving.display_settings.display_device = display_device
        saving.view_settings.view_transform = view
        saving.view_settings.look = look
        saving.view_settings.exposure, saving.view_settings.gamma = exposure, gamma
        output = saving.render.image_settings
        output.file_format, output.color_mode, output.color_depth, output.compression = "PNG", "RGB", "16", 0
        shown = _saved(saving, _colours(exposure))
    finally:
        bpy.data.scenes.remove(saving)
    return Table(key, exposure, shown[:CURVE], shown[CURVE:])


def _saved(saving, rgba: np.ndarray) -> np.ndarray:
    """Scene-linear `rgba` (n, 4) saved through the colour management of the scene `saving`
    and read back: the display values, (n, 3)."""
    # Rows of NODES² pixels: a PNG is at most 2²⁰ pixels wide.
    width = NODES * NODES
    height = -(-len(rgba) // width)
    padded = np.ones((width * height, 4), dtype=np.float32)
    padded[: len(rgba)] = rgba
    folder = tempfile.mkdtemp(prefix="matcap-view-")
    image = bpy.data.images.new("matcap view transform", width, height, alpha=False, float_buffer=True)
    try:
        image.pixels.foreach_set(padded.ravel())
        path = os.path.join(folder, "colours.png")
        image.save_render(path, scene=saving)
        shown = bpy.data.images.load(path)
        try:
            # The file's code values themselves, not decoded from sRGB.
            shown.colorspace_settings.name = "Non-Color"
            values = np.empty(len(shown.pixels), dtype=np.float32)
            shown.pixels.foreach_get(values)
            return values.reshape(-1, shown.channels)[: len(rgba), :3]
        finally:
            bpy.data.images.remove(shown)
    finally:
        bpy.data.images.remove(image)
        shutil.rmtree(folder, ignore_errors=True)
