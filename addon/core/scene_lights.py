"""Blender lights as the recipe's view-space lights (no bpy, no mathutils: numpy), in units
that make a white Lambertian sphere baked with kd = 1, diffuse white and no ambient look as
Cycles renders it (docs/conventions.md#scene-lights).

The recipe's view space has the viewer on +z at infinity and the unit sphere at the origin. A
scene is seen from a view whose rotation takes world directions to view directions, and the
matcap's sphere stands for `centre` with `radius`: lights are placed relative to it in units of
that radius. Cycles shades a Lambertian surface with radiance albedo · E / π for irradiance E;
the recipe's diffuse term has no 1/π, so each intensity here is E / π."""

import dataclasses
import math

import numpy as np

# Blender's light units, measured on Cycles (docs/conventions.md#scene-lights): a point or spot
# light of power P W gives E = P / (4π d²) at distance d; a sun of strength S gives E = S; an
# area light of power P emits P / π · cos θ per steradian (a Lambertian emitter).
_POINT_PER_WATT = 1.0 / (4.0 * math.pi)
_AREA_PER_WATT = 1.0 / math.pi
# Luminance weights of linear Rec.709, Blender's scene-linear primaries.
_LUMINANCE = np.array([0.2126, 0.7152, 0.0722])
# CIE 1931 XYZ to linear Rec.709 (D65).
_XYZ_TO_REC709 = np.array([[3.2406, -1.5372, -0.4986], [-0.9689, 1.8758, 0.0415], [0.0557, -0.2040, 1.0570]])
# Points an area light is drawn with: its four quarters' centroids, in units of its width and
# height (a rectangle's quarter: 1/4; an ellipse's: 2/(3π)).
_QUARTERS = ((-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0))


@dataclasses.dataclass(frozen=True)
class SceneLight:
    """What changes a Blender light's output, read from its object and data (lengths in
    metres, angles in radians, `matrix` the object's 4×4 world matrix)."""

    name: str
    kind: str  # "SUN", "POINT", "SPOT" or "AREA"
    matrix: np.ndarray
    color: tuple
    energy: float  # a sun's strength (W/m²), else its power (W)
    exposure: float = 0.0
    temperature: float | None = None  # K, where the light uses its temperature
    normalize: bool = True
    radius: float = 0.0  # shadow_soft_size
    angle: float = 0.0  # a sun's
    spot_size: float = math.pi
    spot_blend: float = 0.0
    shape: str = "SQUARE"
    size: float = 0.0
    size_y: float = 0.0
    spread: float = math.pi


@dataclasses.dataclass(frozen=True)
class Converted:
    """The recipe lights and, per scene light, what it became or why it was skipped."""

    lights: list
    used: list
    skipped: list


def blackbody(kelvin: float) -> np.ndarray:
    """The linear Rec.709 colour of a black body at `kelvin`, of luminance 1 (as Blender's
    light temperature): Planck's law over 360–830 nm against the CIE 1931 observer (the
    multi-lobe fit of Wyman, Sloan and Shirley, 2013). Negative channels are clipped."""
    nm = np.arange(360.0, 831.0, 5.0)

    def lobe(mean, below, above):
        return np.exp(-0.5 * ((nm - mean) / np.where(nm < mean, below, above)) ** 2)

    x = 1.056 * lobe(599.8, 37.9, 31.0) + 0.362 * lobe(442.0, 16.0, 26.7) - 0.065 * lobe(501.1, 20.4, 26.2)
    y = 0.821 * lobe(568.8, 46.9, 40.5) + 0.286 * lobe(530.9, 16.3, 31.1)
    z = 1.217 * lobe(437.0, 11.8, 36.0) + 0.681 * lobe(459.0, 26.0, 13.8)
    metres = nm * 1e-9
    # Planck's radiance up to a constant factor: hc/k = 0.014388 m·K.
    radiance = 1.0 / (metres ** 5 * np.expm1(0.014388 / (metres * max(kelvin, 100.0))))
    rgb = np.maximum(_XYZ_TO_REC709 @ np.array([radiance @ x, radiance @ y, radiance @ z]), 0.0)
    return rgb / (rgb @ _LUMINANCE)


def _smoothstep(edge: float, x: float) -> float:
    t = min(max(x / edge, 0.0), 1.0)
    return t * t * (3.0 - 2.0 * t)


def spot_cone(light: SceneLight, towards: np.ndarray) -> float:
    """How much of a spot light's power goes along unit vector `towards` (from the light):
    Cycles' smoothstep over the blend's share of the cone, 0 outside it."""
    axis = -light.matrix[:3, 2] / np.linalg.norm(light.matrix[:3, 2])
    cos_edge = math.cos(light.spot_size / 2.0)
    inside = float(axis @ towards) - cos_edge
    if inside <= 0.0:
        return 0.0
    blend = (1.0 - cos_edge) * light.spot_blend
    return 1.0 if blend <= 0.0 else _smoothstep(blend, inside)


def spread_share(spread: float, cos_angle: float) -> float:
    """An area light's emission along a direction `cos_angle` off its normal, per watt and
    steradian relative to a Lambertian emitter's 1/π at the normal: cos θ for a spread of
    180°; narrower, Cycles' max(1 − tan θ / tan(spread/2), 0) · cos θ, scaled so the power
    stays the same."""
    if cos_angle <= 0.0:
        return 0.0
    if spread >= math.pi - 1e-6:
        return cos_angle
    half = max(spread / 2.0, 1e-4)
    tan_angle = math.sqrt(max(1.0 - cos_angle * cos_angle, 0.0)) / cos_angle
    share = max(1.0 - tan_angle / math.tan(half), 0.0) * cos_angle
    # ∫ cos θ (1 − tan θ / tan h) dω over the cone, against π for the full hemisphere.
    emitted = 2.0 * math.pi * (math.sin(half) ** 2 / 2.0 - (half / 2.0 - math.sin(2.0 * half) / 4.0) / math.tan(half))
    return share * math.pi / emitted


def _area_sides(light: SceneLight) -> tuple[float, float]:
    """An area light's width and height in metres, the object's scale applied."""
    height = light.size_y if light.shape in {"RECTANGLE", "ELLIPSE"} else light.size
    return light.size * np.linalg.norm(light.matrix[:3, 0]), height * np.linalg.norm(light.matrix[:3, 1])


def emitting_area(light: SceneLight) -> float:
    """What a light's power is multiplied by where it is not normalised (`normalize` off): its
    emitting area (a sun: its disc's solid angle; a point of radius 0: 4, as Cycles has it)."""
    if light.kind == "SUN":
        return 2.0 * math.pi * (1.0 - math.cos(light.angle / 2.0))
    if light.kind == "AREA":
        width, height = _area_sides(light)
        return width * height * (math.pi / 4.0 if light.shape in {"DISK", "ELLIPSE"} else 1.0)
    return 4.0 * math.pi * light.radius ** 2 if light.radius > 0.0 else 4.0


def colour_and_power(light: SceneLight) -> tuple[list, float]:
    """The light's colour (temperature applied, brightest channel 1) and its power in watts
    (a sun: W/m²) with that channel's share, exposure and normalisation applied."""
    colour = np.maximum(np.asarray(light.color, dtype=float), 0.0)
    if light.temperature is not None:
        colour = colour * blackbody(light.temperature)
    power = max(light.energy, 0.0) * 2.0 ** light.exposure * float(colour.max())
    if not light.normalize:
        power *= emitting_area(light)
    return list(colour / colour.max()) if colour.max() > 0.0 else [0.0, 0.0, 0.0], power


def view_lights(lights, view_rotation: np.ndarray, centre: np.ndarray, radius: float) -> Converted:
    """`lights` (SceneLight) as recipe lights seen through `view_rotation` (world to view,
    3×3), the sphere standing for `centre` and `radius` (metres). Sun lights become
    directional lights, point lights inverse-square point lights, spot lights point lights
    with their cone's share towards the sphere's centre in their intensity, area lights four
    such points (one per quarter) with their emission towards the centre."""
    view_rotation, centre = np.asarray(view_rotation, dtype=float), np.asarray(centre, dtype=float)
    out, used, skipped = [], [], []
    for light in lights:
        label = f"{light.kind.title()} '{light.name}'"
        colour, power = colour_and_power(light)
        if light.kind == "SUN":
            # A sun shines along its local −Z: towards the light is its +Z.
            towards = view_rotation @ light.matrix[:3, 2]
            out.append({"type": "directional", "direction": list(towards / np.linalg.norm(towards)),
                        "color": colour, "intensity": power / math.pi})
            used.append(label)
            continue
        made, cone, inside = [], 1.0, True
        # An area light emits along its local −Z.
        normal = -light.matrix[:3, 2] / np.linalg.norm(light.matrix[:3, 2])
        for position, share in _emitters(light):
            offset = (position - centre) / radius
            distance = float(np.linalg.norm(offset))
            if distance <= 1.0:
                continue
            inside = False
            towards = -offset / distance
            if light.kind == "AREA":
                emitted = _AREA_PER_WATT * spread_share(light.spread, float(normal @ towards))
            elif light.kind == "SPOT":
                cone = spot_cone(light, towards)
                emitted = _POINT_PER_WATT * cone
            else:
                emitted = _POINT_PER_WATT
            if emitted <= 0.0:
                continue
            # Irradiance at unit distance (the sphere's radius) over π.
            intensity = power * share * emitted / (math.pi * radius * radius)
            made.append({"type": "point", "position": list(view_rotation @ offset), "falloff": "inverse_square",
                         "color": colour, "intensity": intensity})
        if not made:
            skipped.append(f"{label} ({'inside the sphere' if inside else 'shines away from the sphere'})")
            continue
        out.extend(made)
        if light.kind == "AREA":
            used.append(f"{label} as {len(made)} points")
        elif light.kind == "SPOT":
            used.append(f"{label} as a point light ({cone:.0%} of its cone's light towards the sphere)")
        else:
            used.append(label)
    return Converted(out, used, skipped)


def _emitters(light: SceneLight) -> list:
    """Where a point, spot or area light emits from, each with its share of the power: an
    area light's four quarters (at their centroids), else the light's position."""
    if light.kind != "AREA":
        return [(light.matrix[:3, 3], 1.0)]
    width, height = _area_sides(light)
    quarter = 2.0 / (3.0 * math.pi) if light.shape in {"DISK", "ELLIPSE"} else 0.25
    axes = light.matrix[:3, :2] / np.linalg.norm(light.matrix[:3, :2], axis=0)
    return [(light.matrix[:3, 3] + axes @ (quarter * np.array([u * width, v * height])), 0.25) for u, v in _QUARTERS]
