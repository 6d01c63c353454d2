"""An Image datablock's pixels as the native bake's texture (no bpy import: the image is read
by attribute). Blender's rows start at the bottom, the bake's at the top; byte images hold
their colour space's values (decoded by the native layer when that is sRGB), float images
hold scene-linear light."""

import matcap_native
import numpy as np


def is_srgb(image) -> bool:
    """Whether `image.pixels` are sRGB-encoded values (else linear light). Raises ValueError
    for a byte image in a colour space the bake cannot decode."""
    if image.is_float:
        return False
    space = image.colorspace_settings
    if space.name == "sRGB":
        return True
    if space.is_data or space.name.startswith("Linear"):
        return False
    raise matcap_native.RecipeError(f"texture: the Image '{image.name}' is in colour space '{space.name}'; "
                     "set it to sRGB, a Linear space or Non-Color")


def _read(image) -> np.ndarray:
    width, height = image.size
    buffer = np.empty(width * height * image.channels, dtype=np.float32)
    image.pixels.foreach_get(buffer)
    return buffer


def signature(image) -> int:
    """A hash of the pixels as Blender holds them: it changes when they are painted."""
    return hash(_read(image).tobytes())


def bake_arguments(image) -> dict:
    """`matcap_native.bake`'s texture keywords for `image` (None: no image picked)."""
    if image is None:
        raise matcap_native.RecipeError("texture: pick an Image (or choose another texture source)")
    width, height = image.size
    if width * height == 0:
        raise matcap_native.RecipeError(f"texture: the Image '{image.name}' has no pixels (is its file missing?)")
    channels = image.channels
    pixels = _read(image).reshape(height, width, channels)[::-1]
    if channels < 3:
        pixels = np.repeat(pixels[..., :1], 3, axis=-1)
    return {"texture": pixels, "texture_srgb": is_srgb(image)}
