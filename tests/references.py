"""Reference images (resvg-style): one 8-bit sRGB PNG per case under tests/data/, made by an
independent formula in the test, never by the code under test. Set
MATCAP_REGENERATE_REFERENCES=1 to rewrite them deliberately; on a mismatch the actual image
and an amplified diff are written to tests/failures/."""

import os
import pathlib

import bpy
import matcap_native
import numpy as np

DATA = pathlib.Path(__file__).parent / "data"
FAILURES = pathlib.Path(__file__).parent / "failures"
REGENERATE = os.environ.get("MATCAP_REGENERATE_REFERENCES") == "1"


def srgb_encode(linear):
    linear = np.clip(np.asarray(linear, dtype=np.float64), 0.0, None)
    return np.where(linear <= 0.0031308, linear * 12.92, 1.055 * linear ** (1 / 2.4) - 0.055)


def srgb_decode(encoded):
    encoded = np.asarray(encoded, dtype=np.float64)
    return np.where(encoded <= 0.04045, encoded / 12.92, ((encoded + 0.055) / 1.055) ** 2.4)


def to_srgb8(linear_rgb) -> np.ndarray:
    return np.round(np.clip(srgb_encode(linear_rgb), 0.0, 1.0) * 255.0).astype(np.int32)


def read_png8(path: pathlib.Path) -> np.ndarray:
    """The 8-bit codes of an RGB(A) PNG, row 0 = top."""
    image = bpy.data.images.load(str(path))
    try:
        image.colorspace_settings.name = "Non-Color"
        width, height = image.size
        pixels = np.empty(width * height * 4, dtype=np.float32)
        image.pixels.foreach_get(pixels)
    finally:
        bpy.data.images.remove(image)
    return np.round(pixels.reshape(height, width, 4)[::-1, :, :3] * 255.0).astype(np.int32)


def _write(linear_rgb: np.ndarray, path: pathlib.Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    matcap_native.save_image(np.ascontiguousarray(linear_rgb, dtype=np.float32), path, "png", overwrite=True)


def check(name: str, actual_linear_rgb: np.ndarray, reference, tolerance: int = 1) -> None:
    """Compare `actual_linear_rgb` with tests/data/<name>.png within `tolerance` 8-bit codes.
    `reference()` makes the expected linear image; it runs only when regenerating."""
    path = DATA / f"{name}.png"
    if REGENERATE:
        _write(reference(), path)
    assert path.is_file(), f"{path} is missing: run the tests once with MATCAP_REGENERATE_REFERENCES=1"
    expected = read_png8(path)
    actual = to_srgb8(actual_linear_rgb)
    assert actual.shape == expected.shape, f"{name}: {actual.shape} vs reference {expected.shape}"
    diff = np.abs(actual - expected)
    if diff.max() > tolerance:
        FAILURES.mkdir(exist_ok=True)
        _write(np.asarray(actual_linear_rgb, dtype=np.float32), FAILURES / f"{name}-actual.png")
        _write(srgb_decode(np.clip(diff * 32, 0, 255) / 255.0), FAILURES / f"{name}-diff.png")
        worst = np.unravel_index(np.argmax(diff.max(axis=-1)), diff.shape[:2])
        raise AssertionError(
            f"{name}: max |Δ| {diff.max()} codes (tolerance {tolerance}) at row {worst[0]}, column {worst[1]}; "
            f"{(diff.max(axis=-1) > tolerance).sum()} pixels off; see {FAILURES}"
        )
