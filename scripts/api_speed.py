"""The speed report's cases, timed as a user of the Python API meets them: `matcap_native`
in this process, the default (adaptive) bake unless a row says otherwise, median wall time
after a warm-up (report.py's rule: at least 5 runs and 0.5 s).

    .venv/bin/python scripts/api_speed.py

`measure()` returns the rows, for report.py. Painting and export memory have their own
measurements (the criterion bench `paint`, scripts/export_rss.py)."""

import pathlib
import tempfile

import numpy as np
from report import median_ms

# The bench's three lights (native/core/src/reference.rs, recipes::three_lights).
THREE_LIGHTS = {
    "material": {"shininess": 200.0},
    "lights": [
        {"type": "directional", "direction": [-0.6, 0.6, 0.5], "color": [1.0, 0.9, 0.8], "intensity": 1.0},
        {"type": "directional", "direction": [0.8, 0.1, 0.3], "color": [0.3, 0.5, 1.0], "intensity": 0.7},
        {"type": "point", "position": [0.2, -1.5, 1.5], "color": [1.0, 0.4, 0.2], "intensity": 0.8},
    ],
}


def checker() -> np.ndarray:
    """The bench's 1024×512 checker of 64-texel squares, sRGB 0.9 / 0.1, in linear light."""
    y, x = np.mgrid[0:512, 0:1024]
    encoded = np.where((x // 64 + y // 64) % 2 == 0, 0.9, 0.1)
    linear = np.where(encoded <= 0.04045, encoded / 12.92, ((encoded + 0.055) / 1.055) ** 2.4)
    return np.repeat(linear[..., None], 3, axis=-1).astype(np.float32)


def bench_mix(count: int) -> list[dict]:
    """The paint bench's mixed shapes (native/core/benches/paint.rs, `mixed_shapes`: the same
    xorshift sequence), as a painting's shape dicts."""
    state = 0x2545F4914F6CDD1D
    mask = (1 << 64) - 1

    def next_value() -> float:
        nonlocal state
        state ^= (state << 13) & mask
        state ^= state >> 7
        state ^= (state << 17) & mask
        return (state >> 11) / (1 << 53)

    shapes = []
    for i in range(count):
        x, y = next_value() * 1024.0, next_value() * 512.0
        color = [next_value(), next_value(), next_value()]
        kind = i % 4
        if kind == 0:
            shapes.append({"type": "point", "position": [x, y], "size": 2.0 + 14.0 * next_value(), "color": color,
                           "round": next_value() < 0.5})
        elif kind == 1:
            points = [[x, y]] + [[x + 80.0 * (next_value() - 0.5), y + 80.0 * (next_value() - 0.5)] for _ in range(2)]
            colors = [color, [next_value(), next_value(), next_value()], [next_value(), next_value(), next_value()]]
            shapes.append({"type": "triangle", "points": points, "colors": colors, "opacity": 0.5 + 0.5 * next_value()})
        elif kind == 2:
            radius = 4.0 + 36.0 * next_value()
            edge = [next_value(), next_value(), next_value()]
            softness = 0.0 if next_value() < 0.5 else next_value()
            shapes.append({"type": "circle", "center": [x, y], "radius": radius, "color": color, "edge_color": edge,
                           "softness": softness, "opacity": 0.5 + 0.5 * next_value()})
        else:
            longitude, latitude = 360.0 * next_value() - 180.0, 170.0 * next_value() - 85.0
            shapes.append({"type": "sphere_circle", "longitude": longitude, "latitude": latitude,
                           "angular_radius": 2.0 + 8.0 * next_value(), "color": color, "softness": 0.3 * next_value()})
    return shapes


def painting(shapes: int) -> dict:
    """A 1024×512 painting of the bench's first `shapes` mixed shapes."""
    return {"width": 1024, "height": 512, "background": [0.5, 0.5, 0.5], "shapes": bench_mix(shapes)}


def measure() -> list[dict]:
    import matcap_native

    pixels = checker()
    checker_texture = matcap_native.Texture(pixels)
    painted = matcap_native.paint(painting(100))[..., :3].copy()
    painted_texture = matcap_native.Texture(painted)
    folder = pathlib.Path(tempfile.mkdtemp(prefix="mcc-api-speed-"))
    png = folder / "checker.png"
    matcap_native.save_image(pixels, str(png), "png")
    thousand = painting(1000)
    three = lambda size, **extra: {**THREE_LIGHTS, "size": size, **extra}  # noqa: E731
    cases = [
        ("512², three lights, checker as a Texture",
         lambda: matcap_native.bake(three(512), texture=checker_texture)),
        ("512², three lights, painted (the paint bench's first 100 shapes) as a Texture",
         lambda: matcap_native.bake(three(512), texture=painted_texture)),
        ("512², three lights, checker as a .png in the recipe",
         lambda: matcap_native.bake(three(512, texture={"image": str(png)}))),
        ("512², three lights, checker, fixed 4×4, as a Texture",
         lambda: matcap_native.bake(three(512, samples=4), texture=checker_texture)),
        ("256², fixed 2×2 (the live preview), checker as a Texture",
         lambda: matcap_native.bake({"size": 256, "samples": 2}, texture=checker_texture)),
        ("256², fixed 2×2 (the live preview), checker as an array",
         lambda: matcap_native.bake({"size": 256, "samples": 2}, texture=pixels)),
        ("256², fixed 2×2 (the live preview), untextured",
         lambda: matcap_native.bake({"size": 256, "samples": 2})),
        ("1024², three lights, untextured", lambda: matcap_native.bake(three(1024))),
        ("paint 1024×512, the paint bench's 1,000 mixed shapes, given as a dict", lambda: matcap_native.paint(thousand)),
    ]
    rows = [{"case": name, "median ms": round(median_ms(call), 2)} for name, call in cases]
    png.unlink()
    folder.rmdir()
    return rows


if __name__ == "__main__":
    for row in measure():
        print(f"{row['case']:<62} {row['median ms']:>9.2f} ms")
