"""Changes to what the scene bakes, told to whoever follows them (the live preview, the live
viewport): a recipe property's update, an operator's edit of the recipe, a switch of scene,
painting in the texture Image; and changes to what a bake is shown on (Preview On). Each
follower debounces them with a timer of its own. The properties tell these here rather than
calling their followers, which import the properties."""

import bpy

from ..core import image_pixels

# (schedule, refresh, shown_on) of each follower: `schedule()` bakes again soon if the inputs
# changed, `refresh()` bakes again soon even if they look unchanged, `shown_on()` (None for a
# follower that shows bakes on nothing but the sphere) shows them anew on what Preview On
# names.
_followers: list[tuple] = []
# Edits of the scene's texture Image seen so far (depsgraph updates, the timer's checks), the
# Image's state the timer last saw, and the last scene.
_image_edits = 0
_watched = None
_scene = None
WATCH_S = 1.0
# The largest texture Image whose pixels the timer reads and hashes each second: one quick
# enough for the main thread (the next size up, 2048², is too slow there). Larger ones are
# followed by their first stroke and by depsgraph updates.
HASHED_PIXELS = 1024 * 1024


def follow(schedule, refresh, shown_on=None) -> None:
    _followers.append((schedule, refresh, shown_on))


def unfollow(schedule) -> None:
    _followers[:] = [f for f in _followers if f[0] is not schedule]


def notify() -> None:
    """The scene's recipe or texture may have changed: every follower bakes again soon."""
    for schedule, _, _ in list(_followers):
        schedule()


def on_update(_settings, _context) -> None:
    """The update callback of every recipe property."""
    notify()


def on_shown_on_update(_settings, _context) -> None:
    """The update callback of Preview On: what the bakes are shown on changed."""
    for _, _, shown_on in list(_followers):
        if shown_on is not None:
            shown_on()


def refresh() -> None:
    """Bake again soon even if the inputs look unchanged: after loading a file, undo or redo,
    and in a fresh session."""
    for _, refresh_follower, _ in list(_followers):
        refresh_follower()


def _image_of(scene):
    settings = scene.matcap_creator
    return settings.image if settings.texture_source == "IMAGE" else None


def texture_key(scene):
    """What a bake's texture depends on beyond the recipe: which Image, how its pixels are
    read (colour space, size, depth) and how often they were edited (pixels are read when one
    of these changes, not with every recipe)."""
    image = _image_of(scene)
    if image is None:
        return None
    return (image.name_full, image.colorspace_settings.name, tuple(image.size), image.is_float, _image_edits)


def unhashed_edit(scene) -> bool:
    """Whether the texture Image is edited but too large for the timer to see its strokes:
    its pixels must be read again with each recipe."""
    image = _image_of(scene)
    return image is not None and image.is_dirty and image.size[0] * image.size[1] > HASHED_PIXELS


def _image_edited() -> None:
    global _image_edits
    _image_edits += 1
    notify()


def on_depsgraph_update(scene, depsgraph) -> None:
    """Follow a switch of scene and updates of the scene's texture Image."""
    global _scene
    if scene.as_pointer() != _scene:
        _scene = scene.as_pointer()
        notify()
    image = _image_of(scene)
    if image is not None and any(isinstance(u.id, bpy.types.Image) and u.id.name_full == image.name_full
                                 for u in depsgraph.updates):
        _image_edited()


def watch_image():
    """Timer: painting in the Image Editor need not tell the depsgraph, so once a second the
    texture Image's state is compared: becoming dirty (the first stroke), and, for images
    small enough to hash quickly (HASHED_PIXELS), the pixels of a dirty one (later strokes)."""
    global _watched
    scene = bpy.context.scene
    image = _image_of(scene) if scene is not None else None
    if image is None:
        _watched = None
        return WATCH_S
    small = image.size[0] * image.size[1] <= HASHED_PIXELS
    state = (image.name_full, image.is_dirty, image_pixels.signature(image) if image.is_dirty and small else None)
    if _watched is not None and _watched[0] == state[0] and _watched != state:
        _image_edited()
    _watched = state
    return WATCH_S


def register() -> None:
    bpy.app.timers.register(watch_image, first_interval=WATCH_S, persistent=True)


def unregister() -> None:
    if bpy.app.timers.is_registered(watch_image):
        bpy.app.timers.unregister(watch_image)
