"""Float Image datablocks the operators make (a painted texture, a render, the matcap Place Light
shows) and the Image Editors that show them."""

import bpy
import numpy as np


def float_image(name: str, rgba: np.ndarray):
    """The float Image datablock `name` holding `rgba` (height, width, 4, row 0 = the top),
    created or resized to it."""
    height, width = rgba.shape[:2]
    image = bpy.data.images.get(name)
    if image is None or tuple(image.size) != (width, height) or not image.is_float:
        if image is not None:
            bpy.data.images.remove(image)
        image = bpy.data.images.new(name, width, height, alpha=True, float_buffer=True)
    # Blender's rows start at the bottom.
    image.pixels.foreach_set(np.ascontiguousarray(rgba[::-1]).ravel())
    return image


def show_in_image_editors(context, image) -> None:
    for area in context.screen.areas if context.screen else ():
        if area.type == "IMAGE_EDITOR":
            area.spaces.active.image = image
