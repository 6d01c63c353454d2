"""The scene's matcap settings ↔ the native recipe (docs/recipe.md), in one place. No bpy
here: settings objects are read and written by attribute, so any object with the same
fields (a PropertyGroup, or a plain namespace in a test) converts the same way."""

import math
import struct

import matcap_native

LIGHT_TYPES = {"DIRECTIONAL": "directional", "POINT": "point"}
SHAPE_TYPES = {"POINT": "point", "TRIANGLE": "triangle", "CIRCLE": "circle", "SPHERE_CIRCLE": "sphere_circle"}
INTERPOLATIONS = {"SRGB": "srgb", "LINEAR": "linear"}
# Recipe names back to property enum items.
_LIGHT_ENUM = {v: k for k, v in LIGHT_TYPES.items()}
_FALLOFFS = {"NONE": "none", "INVERSE_SQUARE": "inverse_square"}
_FALLOFF_ENUM = {v: k for k, v in _FALLOFFS.items()}
_SHAPE_ENUM = {v: k for k, v in SHAPE_TYPES.items()}
_INTERPOLATION_ENUM = {v: k for k, v in INTERPOLATIONS.items()}


def _triple(v) -> list[float]:
    return [_decimal(c) for c in v]


def _pair(v) -> list[float]:
    return [_decimal(v[0]), _decimal(v[1])]


# The recipe's bound on angles in degrees (the sphere's rotation, a sphere circle's longitude).
_MAX_COORDINATE = 1e6
# A sphere circle's angles: the recipe's degree range of each (docs/painting.md).
_ANGLE_RANGES = {"longitude": (-_MAX_COORDINATE, _MAX_COORDINATE), "latitude": (-90.0, 90.0), "angular_radius": (0.0, 180.0)}


def _float32(value: float) -> float:
    return struct.unpack("f", struct.pack("f", value))[0]


def _shortest(exact: float, same) -> float:
    """The decimal of fewest digits near `exact` for which `same(decimal)` holds, else `exact`."""
    for digits in range(1, 18):
        shortest = float(f"{exact:.{digits}g}")
        if same(shortest):
            return shortest
    return exact


def _decimal(value) -> float:
    """A float property's value (a float32) as the shortest decimal that is the same float32,
    so that a saved recipe reads as typed (0.8, not 0.800000011920929) and bakes the same. A
    value that is no float32 (from a plain namespace) is kept as it is."""
    value = float(value)
    if not math.isfinite(value) or abs(value) > 3.4e38:
        return value
    return _shortest(value, lambda decimal: _float32(decimal) == value)


def _degrees(radians: float, low: float, high: float) -> float:
    """An angle property (radians, a float32) in degrees: the shortest decimal whose radians
    are the same float32 (30° is held as 30.0000009°, and reads back as 30; a tiny angle keeps
    its digits), clamped to [low, high] (90° reads back as a little more than 90°)."""
    exact = _shortest(math.degrees(radians), lambda decimal: _float32(math.radians(decimal)) == _float32(radians))
    return min(max(exact, low), high)


# What the scene settings mean: 0, before the sphere circle's angles were angle properties
# (degrees stored); 1, radians stored; 2, with Sampling (Adaptive by default, where earlier
# scenes baked a fixed count).
SETTINGS_VERSION = 2


def newer_settings_message(settings) -> str | None:
    """What to tell the user about settings saved by a newer add-on, which this one leaves as
    they are (it cannot know what they mean); None for settings it reads."""
    if settings.version <= SETTINGS_VERSION:
        return None
    return (f"Saved by a newer MatCap Creator (settings version {settings.version}; this one reads up to "
            f"{SETTINGS_VERSION}): kept as saved, update the add-on to bake them as they were meant")


def migrate(settings) -> None:
    """Bring settings saved by an earlier version of the add-on to this one's units; a newer
    version's are left as they are (`newer_settings_message`)."""
    if settings.version > SETTINGS_VERSION:
        return
    if settings.version < 1:
        for shape in settings.painting.shapes:
            for field in _ANGLE_RANGES:
                setattr(shape, field, math.radians(getattr(shape, field)))
    if settings.version < 2:
        settings.sampling = "FIXED"
    settings.version = SETTINGS_VERSION


def to_recipe(settings, resolve_path=lambda p: p, image_as_file=True) -> dict:
    """The recipe dict of `settings`; `resolve_path` turns a stored path (Blender's '//'
    relative form) into a file-system path. An Image datablock texture becomes its file's
    path, as a recipe file needs; with `image_as_file` false it is left out (None), for a
    bake that is given the image's pixels instead."""
    m = settings.material
    # (No version: the native layer writes the one the fields used need.)
    return {
        "size": int(settings.size),
        "samples": "adaptive" if settings.sampling == "ADAPTIVE" else int(settings.samples),
        "rotation": [_degrees(a, -_MAX_COORDINATE, _MAX_COORDINATE) for a in settings.rotation],
        "flip": bool(settings.flip),
        "texture": _texture(settings, resolve_path, image_as_file),
        "material": {
            "ka": _decimal(m.ka), "kd": _decimal(m.kd), "ks": _decimal(m.ks), "shininess": _decimal(m.shininess),
            "ambient": _triple(m.ambient), "diffuse": _triple(m.diffuse), "specular": _triple(m.specular),
        },
        "ambient_light": _triple(settings.ambient_light),
        "lights": [_light(light) for light in settings.lights],
        "environment": _environment(settings, resolve_path),
    }


def _environment(settings, resolve_path):
    if settings.environment_source == "NONE":
        return None
    out = {
        "strength": _decimal(settings.environment_strength),
        "rotation": [_degrees(a, -_MAX_COORDINATE, _MAX_COORDINATE) for a in settings.environment_rotation],
    }
    if settings.environment_source == "WORLD":
        out["world"] = settings.environment_world
    else:
        out["image"] = resolve_path(settings.environment_image)
    return out


def _light(light) -> dict:
    out = {"type": LIGHT_TYPES[light.type], "color": _triple(light.color), "intensity": _decimal(light.intensity)}
    if light.type == "DIRECTIONAL":
        out["direction"] = _triple(light.direction)
    else:
        out["position"] = _triple(light.position)
        if light.falloff != "NONE":
            out["falloff"] = _FALLOFFS[light.falloff]
    return out


def _texture(settings, resolve_path, image_as_file):
    if settings.texture_source == "FILE":
        return {"image": resolve_path(settings.image_path)}
    if settings.texture_source == "IMAGE":
        image = settings.image
        if image is None:
            raise matcap_native.RecipeError("texture: pick an Image (or choose another texture source)")
        if not image_as_file:
            return None
        if not image.filepath:
            raise matcap_native.RecipeError(f"texture: the Image '{image.name}' has no file; save it as one to use it in a recipe file")
        return {"image": resolve_path(image.filepath)}
    if settings.texture_source == "PAINT":
        return {"paint": painting(settings.painting, resolve_path)}
    return None


def painting(p, resolve_path=lambda p: p) -> dict:
    """The painting dict (the recipe's `texture.paint`) of painting settings `p`."""
    return {
        "width": int(p.width),
        "height": int(p.height),
        "background": _triple(p.background),
        "interpolation": INTERPOLATIONS[p.interpolation],
        "image": resolve_path(p.image_path) if p.use_image else None,
        "shapes": [_shape(s) for s in p.shapes],
    }


def _shape(s) -> dict:
    kind = SHAPE_TYPES[s.type]
    out = {"type": kind, "opacity": _decimal(s.opacity)}
    if kind == "point":
        out.update(position=_pair(s.position), size=_decimal(s.size), color=_triple(s.color), round=bool(s.round))
    elif kind == "triangle":
        out.update(points=[_pair(s.position), _pair(s.point_b), _pair(s.point_c)],
                   colors=[_triple(s.color), _triple(s.color_b), _triple(s.color_c)])
    else:
        out.update(color=_triple(s.color), edge_color=_triple(s.edge_color) if s.use_edge_color else None,
                   softness=_decimal(s.softness))
        if kind == "circle":
            out.update(center=_pair(s.position), radius=_decimal(s.radius))
        else:
            out.update({field: _degrees(getattr(s, field), *_ANGLE_RANGES[field]) for field in _ANGLE_RANGES})
        if out["edge_color"] is None:
            del out["edge_color"]
    return out


def from_recipe(settings, recipe: dict) -> None:
    """Write a normalized recipe (every field present, `matcap_native.normalize_recipe`) into
    `settings`. Collections are emptied and refilled through their `clear()` and `add()`."""
    settings.size = recipe["size"]
    if recipe["samples"] == "adaptive":
        settings.sampling = "ADAPTIVE"
    else:
        settings.sampling, settings.samples = "FIXED", recipe["samples"]
    settings.rotation = [math.radians(a) for a in recipe["rotation"]]
    settings.flip = recipe["flip"]
    m, r = settings.material, recipe["material"]
    for key in ("ka", "kd", "ks", "shininess", "ambient", "diffuse", "specular"):
        setattr(m, key, r[key])
    settings.ambient_light = recipe["ambient_light"]
    settings.lights.clear()
    add_lights(settings, recipe["lights"])
    settings.initialized = True  # the light list is now explicit, even when empty
    texture = recipe["texture"]
    if texture is None:
        settings.texture_source = "NONE"
    elif "image" in texture:
        settings.texture_source = "FILE"
        settings.image_path = texture["image"]
    else:
        settings.texture_source = "PAINT"
        _painting_from(settings.painting, texture["paint"])
    environment = recipe.get("environment")
    if environment is None:
        settings.environment_source = "NONE"
        return
    settings.environment_strength = environment["strength"]
    settings.environment_rotation = [math.radians(a) for a in environment["rotation"]]
    if environment.get("world") is not None:
        settings.environment_source, settings.environment_world = "WORLD", environment["world"]
    else:
        settings.environment_source, settings.environment_image = "FILE", environment["image"]


def add_lights(settings, lights: list) -> None:
    """Append recipe lights to `settings.lights`."""
    for source in lights:
        light = settings.lights.add()
        light.type = _LIGHT_ENUM[source["type"]]
        light.color = source["color"]
        light.intensity = source["intensity"]
        if "direction" in source:
            light.direction = source["direction"]
        if "position" in source:
            light.position = source["position"]
        light.falloff = _FALLOFF_ENUM[source.get("falloff", "none")]


def _painting_from(p, source: dict) -> None:
    p.width, p.height = source["width"], source["height"]
    p.background = source["background"]
    p.interpolation = _INTERPOLATION_ENUM[source["interpolation"]]
    p.use_image = source.get("image") is not None
    p.image_path = source.get("image") or ""
    p.shapes.clear()
    for s in source["shapes"]:
        _painting_shape(p.shapes.add(), s)


def _painting_shape(shape, s: dict) -> None:
    shape.type = _SHAPE_ENUM[s["type"]]
    shape.opacity = s.get("opacity", 1.0)
    kind = s["type"]
    if kind == "point":
        shape.position, shape.size, shape.color, shape.round = s["position"], s["size"], s["color"], s["round"]
    elif kind == "triangle":
        shape.position, shape.point_b, shape.point_c = s["points"]
        shape.color, shape.color_b, shape.color_c = s["colors"]
    else:
        shape.color = s["color"]
        shape.use_edge_color = s.get("edge_color") is not None
        shape.edge_color = s.get("edge_color") or s["color"]
        shape.softness = s["softness"]
        if kind == "circle":
            shape.position, shape.radius = s["center"], s["radius"]
        else:
            for field in _ANGLE_RANGES:
                setattr(shape, field, math.radians(s[field]))


def add_shape(painting_settings, shape: dict) -> None:
    """Append one recipe shape (as `painting()` writes them) to painting settings."""
    _painting_shape(painting_settings.shapes.add(), shape)
