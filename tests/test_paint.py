"""The painter against reference images from independent formulas (docs/painting.md gives
each profile), and its Python API."""

import json

import matcap_native
import numpy as np
import pytest
import references
from references import srgb_decode, srgb_encode

W, H = 96, 48


def grid(width=W, height=H):
    """Pixel centres (x, y), row 0 at the top."""
    return np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)


def smoothstep(t):
    t = np.clip(t, 0.0, 1.0)
    return t * t * (3 - 2 * t)


class Canvas:
    """The documented model, written plainly: shapes composite with straight-alpha over in
    sRGB-encoded values (or linear ones), coverage a one-pixel ramp of signed distance."""

    def __init__(self, background, width=W, height=H, interpolation="srgb"):
        self.width, self.height = width, height
        self.encode = srgb_encode if interpolation == "srgb" else (lambda c: np.asarray(c, dtype=np.float64))
        self.decode = srgb_decode if interpolation == "srgb" else (lambda c: c)
        self.pixels = np.broadcast_to(self.encode(background), (height, width, 3)).copy()

    def over(self, alpha, colour):
        self.pixels += (colour - self.pixels) * alpha[..., None]

    def linear(self):
        return self.decode(self.pixels)

    def disc(self, cx, cy, r, color, edge=None, softness=0.0, opacity=1.0, dx=0.0):
        x, y = grid(self.width, self.height)
        d = np.hypot(x - dx - cx, y - cy)
        alpha = np.clip(0.5 + r - d, 0, 1) * opacity
        if softness > 0:
            alpha *= smoothstep((r - d) / (softness * r))
        t = np.minimum(d / r, 1.0)[..., None]
        c0, c1 = self.encode(color), self.encode(edge if edge is not None else color)
        self.over(alpha, c0 + (c1 - c0) * t)

    def square(self, cx, cy, size, color, opacity=1.0):
        x, y = grid(self.width, self.height)
        h = size / 2
        overlap = lambda p, c: np.clip(np.minimum(p + 0.5, c + h) - np.maximum(p - 0.5, c - h), 0, 1)  # noqa: E731
        self.over(overlap(x, cx) * overlap(y, cy) * opacity, self.encode(color))

    def triangle(self, points, colors, opacity=1.0):
        x, y = grid(self.width, self.height)
        p = [np.asarray(q, dtype=np.float64) for q in points]
        cross = lambda a, b, px, py: (b[0] - a[0]) * (py - a[1]) - (b[1] - a[1]) * (px - a[0])  # noqa: E731
        area = cross(p[0], p[1], p[2][0], p[2][1])
        sign = np.sign(area)
        # Signed distance (inside > 0) to each edge's line; weights from sub-triangle areas.
        distances, weights = [], []
        for i in range(3):
            a, b = p[(i + 1) % 3], p[(i + 2) % 3]
            side = cross(a, b, x, y)
            distances.append(side * sign / np.hypot(*(b - a)))
            weights.append(side / area)
        inside = np.minimum.reduce(distances)
        w = np.stack(weights, axis=-1)
        fringe = np.clip(w, 0, None)
        fringe /= fringe.sum(axis=-1, keepdims=True)
        w = np.where((inside >= 0)[..., None], w, fringe)
        colour = sum(w[..., i : i + 1] * self.encode(colors[i]) for i in range(3))
        self.over(np.clip(0.5 + inside, 0, 1) * opacity, colour)

    def cap(self, longitude, latitude, radius, color, edge=None, softness=0.0, opacity=1.0):
        def delta(x, y):
            lon = (x / self.width - 0.5) * 2 * np.pi
            lat = (0.5 - y / self.height) * np.pi
            n = np.stack([np.cos(lat) * np.sin(lon), np.sin(lat), np.cos(lat) * np.cos(lon)], -1)
            lo, la = np.radians(longitude), np.radians(latitude)
            c = np.array([np.cos(la) * np.sin(lo), np.sin(la), np.cos(la) * np.cos(lo)])
            return np.arccos(np.clip(n @ c, -1, 1))

        x, y = grid(self.width, self.height)
        d = delta(x, y)
        # Radians per pixel by central differences.
        per_px = np.hypot(delta(x + 0.5, y) - delta(x - 0.5, y), delta(x, y + 0.5) - delta(x, y - 0.5))
        rho = np.radians(radius)
        alpha = np.clip(0.5 + (rho - d) / np.maximum(per_px, 1e-12), 0, 1) * opacity
        if softness > 0:
            alpha *= smoothstep((rho - d) / (softness * rho))
        t = np.minimum(d / rho, 1.0)[..., None]
        c0, c1 = self.encode(color), self.encode(edge if edge is not None else color)
        self.over(alpha, c0 + (c1 - c0) * t)


def painted(spec):
    rgba = matcap_native.paint(spec)
    assert rgba.dtype == np.float32 and rgba.shape == (spec.get("height", 512), spec.get("width", 1024), 4)
    np.testing.assert_array_equal(rgba[..., 3], 1.0)
    return rgba[..., :3]


BACKGROUND = [0.05, 0.1, 0.2]


def test_points():
    shapes = [
        {"type": "point", "position": [20.3, 15.7], "size": 9, "color": [1.0, 0.4, 0.0]},
        {"type": "point", "position": [44.5, 16.2], "size": 7, "color": [0.2, 1.0, 0.3], "round": False},
        {"type": "point", "position": [70.0, 30.0], "size": 16, "color": [1, 1, 1], "opacity": 0.5},
    ]
    actual = painted({"width": W, "height": H, "background": BACKGROUND, "shapes": shapes})

    def reference():
        c = Canvas(BACKGROUND)
        c.disc(20.3, 15.7, 4.5, [1.0, 0.4, 0.0])
        c.square(44.5, 16.2, 7, [0.2, 1.0, 0.3])
        c.disc(70.0, 30.0, 8.0, [1, 1, 1], opacity=0.5)
        return c.linear()

    references.check("paint/points", actual, reference)


def test_gouraud_triangle():
    points = [[6.0, 4.0], [90.0, 12.5], [30.0, 44.0]]
    colors = [[1, 0, 0], [0, 1, 0], [0, 0.2, 1]]
    actual = painted({"width": W, "height": H, "background": BACKGROUND, "shapes": [{"type": "triangle", "points": points, "colors": colors}]})
    references.check("paint/triangle", actual, lambda: _with(Canvas(BACKGROUND), "triangle", points, colors).linear())


def test_soft_gradient_circle():
    shape = {"type": "circle", "center": [48, 24], "radius": 20, "color": [1, 0.9, 0.2], "edge_color": [0.6, 0, 0.4], "softness": 0.6, "opacity": 0.8}
    actual = painted({"width": W, "height": H, "background": BACKGROUND, "shapes": [shape]})
    ref = lambda: _with(Canvas(BACKGROUND), "disc", 48, 24, 20, [1, 0.9, 0.2], [0.6, 0, 0.4], 0.6, 0.8).linear()  # noqa: E731
    references.check("paint/soft_circle", actual, ref)


def test_circle_wraps_around_the_seam():
    shape = {"type": "circle", "center": [3, 24], "radius": 12, "color": [1, 1, 0]}
    actual = painted({"width": W, "height": H, "background": BACKGROUND, "shapes": [shape]})

    def reference():
        c = Canvas(BACKGROUND)
        for dx in (-W, 0, W):
            c.disc(3, 24, 12, [1, 1, 0], dx=dx)
        return c.linear()

    references.check("paint/wrapped_circle", actual, reference)
    # Both edges show it.
    assert actual[24, 0, 2] < 0.1 and actual[24, W - 1, 2] < 0.1


def test_sphere_circle_near_the_pole():
    shape = {"type": "sphere_circle", "longitude": 40, "latitude": 68, "angular_radius": 25, "color": [0.9, 0.9, 1], "edge_color": [0, 0.5, 1], "softness": 0.2}
    size = {"width": 128, "height": 64}
    actual = painted({**size, "background": BACKGROUND, "shapes": [shape]})
    ref = lambda: _with(Canvas(BACKGROUND, 128, 64), "cap", 40, 68, 25, [0.9, 0.9, 1], [0, 0.5, 1], 0.2).linear()  # noqa: E731
    references.check("paint/sphere_circle", actual, ref)
    # Over the pole the cap covers every column of the top row (the background's blue is 0.2).
    assert (actual[0, :, 2] > 0.3).all()


def test_overlapping_shapes_in_linear_light():
    shapes = [
        {"type": "circle", "center": [30, 24], "radius": 18, "color": [1, 0, 0], "opacity": 0.7},
        {"type": "triangle", "points": [[20, 40], [80, 6], [90, 44]], "colors": [[0, 1, 0], [0, 1, 0], [0, 0, 1]], "opacity": 0.6},
        {"type": "point", "position": [60, 20], "size": 12, "color": [4.0, 4.0, 4.0], "round": False, "opacity": 0.3},
    ]
    actual = painted({"width": W, "height": H, "background": BACKGROUND, "interpolation": "linear", "shapes": shapes})

    def reference():
        c = Canvas(BACKGROUND, interpolation="linear")
        c.disc(30, 24, 18, [1, 0, 0], opacity=0.7)
        c.triangle([[20, 40], [80, 6], [90, 44]], [[0, 1, 0], [0, 1, 0], [0, 0, 1]], opacity=0.6)
        c.square(60, 20, 12, [4.0, 4.0, 4.0], opacity=0.3)
        return c.linear()

    references.check("paint/linear_overlap", actual, reference)


def _with(canvas, method, *args):
    getattr(canvas, method)(*args)
    return canvas


def test_painting_errors_name_the_shape_and_field():
    with pytest.raises(ValueError, match=r"^shapes\[1\]\.radius: "):
        matcap_native.paint({"shapes": [{"type": "point", "position": [1, 1]}, {"type": "circle", "center": [1, 1], "radius": -2}]})
    with pytest.raises(ValueError, match=r"^shapes\[0\]\.position\[1\]: must be a finite"):
        matcap_native.paint({"shapes": [{"type": "point", "position": [1, float("inf")]}]})
    with pytest.raises(ValueError, match=r"^width: "):
        matcap_native.paint({"width": 0, "height": 0})
    with pytest.raises(ValueError, match=r'^shapes\[0\]\.type: must be one of .* \(got the text "spiral"\); at line 1, column 22$'):
        matcap_native.paint(json.dumps({"shapes": [{"type": "spiral"}]}))
    with pytest.raises(ValueError, match=r"^texture\.paint\.shapes\[0\]\.opacity: "):
        matcap_native.bake({"texture": {"paint": {"shapes": [{"type": "point", "position": [1, 1], "opacity": 2}]}}})


def test_bake_takes_a_painted_texture_directly():
    spec = {"width": 64, "height": 32, "background": [0, 0, 1], "shapes": [{"type": "circle", "center": [32, 16], "radius": 6, "color": [1, 0, 0]}]}
    result = matcap_native.bake({"size": 64, "texture": {"paint": spec}, "material": {"ks": 0}, "lights": [{"direction": [0, 0, 1]}]})
    centre = result.diffuse[32, 32]
    assert centre[0] > 0.5 and centre[2] < 0.05, "the red dot at the canvas centre faces the viewer"
    assert result.diffuse[32, 10, 2] > result.diffuse[32, 10, 0]


def test_srgb8_output_is_the_encoded_float_output(tmp_path):
    spec = {"width": 40, "height": 20, "shapes": [{"type": "triangle", "points": [[0, 0], [40, 5], [10, 20]], "colors": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}]}
    codes = matcap_native.paint(spec, srgb8=True)
    assert codes.dtype == np.uint8 and codes.shape == (20, 40, 4)
    assert (codes[..., 3] == 255).all()
    linear = matcap_native.paint(spec)
    # Exactly what a PNG of the float painting holds; within rounding of an f64 encode.
    matcap_native.save_image(linear, tmp_path / "p.png")
    np.testing.assert_array_equal(codes[..., :3], references.read_png8(tmp_path / "p.png"))
    assert np.abs(codes[..., :3].astype(int) - references.to_srgb8(linear[..., :3])).max() <= 1


def test_image_backgrounds_use_the_texture_loaders_errors(tmp_path):
    broken = tmp_path / "broken.jpg"
    broken.write_bytes(b"\xff\xd8\xff\xe0 not really")
    with pytest.raises(OSError, match="broken.jpg: not a readable texture"):
        matcap_native.paint({"image": str(broken)})
    image = np.zeros((8, 16, 3), dtype=np.float32)
    image[:, 8:] = 1.0
    matcap_native.save_image(image, tmp_path / "halves.png")
    painted = matcap_native.paint({"width": 32, "height": 16, "image": str(tmp_path / "halves.png"), "shapes": []})
    assert painted[8, 2, 0] < 0.01 and painted[8, 29, 0] > 0.99


def test_paint_and_save(tmp_path):
    rgba = matcap_native.paint({"width": 32, "height": 16, "shapes": [{"type": "point", "position": [16, 8]}]})
    matcap_native.save_image(rgba, tmp_path / "t.png")
    matcap_native.save_image(rgba, tmp_path / "t16.png", "png16")
    matcap_native.save_image(rgba, tmp_path / "t.exr", "exr")
    with pytest.raises(FileExistsError):
        matcap_native.save_image(rgba, tmp_path / "t.png")
    codes = references.read_png8(tmp_path / "t.png")
    np.testing.assert_array_equal(codes, references.to_srgb8(rgba[..., :3]))
    with pytest.raises(ValueError, match="^format: "):
        matcap_native.save_image(rgba, tmp_path / "x.exr", "exr2")
    with pytest.raises(ValueError, match="^image: "):
        matcap_native.save_image(rgba[..., 0], tmp_path / "y.png")
