"""A point light's distance falloff through `matcap_native` (docs/recipe.md, docs/conventions.md
Lighting): the hot spot an inverse-square light makes, "none" as every recipe before it, the
version a recipe is written as, and the errors that name the field."""

import json
import math

import matcap_native
import numpy as np
import pytest

# Blender's matcap scale: pixel (c, r) of a W² matcap looks at m = ((c + ½)/W − ½, ½ − (r + ½)/W) / 0.496.
SCALE = 0.496


def normal(c, r, size):
    """The view normal at pixel (c, r)'s centre (docs/conventions.md, Matcap pixel ↔ normal)."""
    mx, my = ((c + 0.5) / size - 0.5) / SCALE, (0.5 - (r + 0.5) / size) / SCALE
    return np.array([mx, my, math.sqrt(max(1.0 - mx * mx - my * my, 0.0))])


def diffuse_only(lights, size=129, samples=1):
    """A recipe lit only by `lights`' diffuse term (no ambient, no highlight), white."""
    return {"size": size, "samples": samples, "ambient_light": [0, 0, 0], "lights": lights,
            "material": {"ka": 0, "kd": 1, "ks": 0, "diffuse": [1, 1, 1]}}


def predicted(position, n, falloff):
    """max(N·L, 0) · a at surface point n, a = 1/d² for an inverse-square light, else 1."""
    d = np.asarray(position, dtype=float) - n
    n_dot_l = max(float(n @ d) / float(np.linalg.norm(d)), 0.0)
    return n_dot_l / float(d @ d) if falloff == "inverse_square" else n_dot_l


def test_a_close_inverse_square_light_makes_a_hot_spot_as_bright_as_the_formula_says():
    size, position, intensity = 129, [0.0, 0.0, 1.2], 0.04
    light = {"type": "point", "position": position, "intensity": intensity}
    falling = matcap_native.bake(diffuse_only([{**light, "falloff": "inverse_square"}], size)).diffuse[..., 0]
    flat = matcap_native.bake(diffuse_only([light], size)).diffuse[..., 0]
    centre = size // 2  # the pixel under the light: its centre is the normal (0, 0, 1), 0.2 from it
    assert falling[centre, centre] == pytest.approx(intensity / 0.2 ** 2, rel=1e-5)
    # Towards the rim along the middle row, where the light still reaches: the ratio to the hot
    # spot is the formula's (one sub-sample at each pixel's centre: to f32 rounding, 1e-4).
    for c in (centre + 10, centre + 20, centre + 30):
        n = normal(c, centre, size)
        assert predicted(position, n, "none") > 0.05, "still lit"
        ratio = falling[centre, centre] / falling[centre, c]
        expected = predicted(position, normal(centre, centre, size), "inverse_square") / predicted(
            position, n, "inverse_square")
        assert ratio == pytest.approx(expected, rel=1e-4)
        # The falloff makes the spot: without it the same pixels differ only by N·L, and with it
        # by d² besides, d the pixel's distance from the light (0.2 at the centre).
        flat_ratio = flat[centre, centre] / flat[centre, c]
        assert flat_ratio == pytest.approx(
            predicted(position, normal(centre, centre, size), "none") / predicted(position, n, "none"), rel=1e-4)
        d = np.asarray(position) - n
        assert ratio / flat_ratio == pytest.approx(float(d @ d) / 0.2 ** 2, rel=1e-4)
    assert falling[centre, centre] / falling[centre, centre + 30] > 50, "far brighter than the rim side"
    assert flat[centre, centre] / flat[centre, centre + 30] < 10


def test_the_default_bake_peaks_at_the_pixel_nearest_the_light():
    size, position = 256, [0.5, 0.5, 1.0]
    recipe = diffuse_only([{"type": "point", "position": position, "falloff": "inverse_square",
                            "intensity": 0.05}], size, "adaptive")
    diffuse = matcap_native.bake(recipe).diffuse[..., 0]
    r, c = np.unravel_index(np.argmax(diffuse), diffuse.shape)
    # The surface point nearest the light is position/|position|, where N·L = 1 and d is least.
    nearest = np.asarray(position) / np.linalg.norm(position)
    expected_c = (nearest[0] * SCALE + 0.5) * size - 0.5
    expected_r = (0.5 - nearest[1] * SCALE) * size - 0.5
    assert abs(c - expected_c) <= 1.0 and abs(r - expected_r) <= 1.0, ((r, c), (expected_r, expected_c))
    assert np.isfinite(diffuse).all()


@pytest.mark.parametrize("samples", ["adaptive", 3])
def test_falloff_none_bakes_bit_for_bit_as_a_recipe_without_it(samples):
    old = {"size": 96, "samples": samples, "material": {"shininess": 80, "ks": 1},
           "lights": [{"direction": [-0.6, 0.6, 0.5]},
                      {"type": "point", "position": [0.9, 0.3, 0.6], "color": [1, 0.5, 0.2], "intensity": 2},
                      {"type": "point", "position": [0.6, 0.0, 0.8]}]}
    given = {**old, "lights": [old["lights"][0], *({**light, "falloff": "none"} for light in old["lights"][1:])]}
    a, b = matcap_native.bake(old), matcap_native.bake(given)
    for pass_ in ("diffuse", "specular", "combined"):
        np.testing.assert_array_equal(getattr(a, pass_), getattr(b, pass_))
    assert matcap_native.normalize_recipe(given) == matcap_native.normalize_recipe(old)


def test_inverse_square_lights_on_and_just_off_the_surface_stay_finite():
    # On the surface a light reaches only the point under it (N·L ≤ 0 everywhere else), where
    # the falloff holds it to 10¹² times its intensity; just off it, a tiny bright spot.
    def brightest(position, samples):
        light = {"type": "point", "position": position, "falloff": "inverse_square"}
        combined = matcap_native.bake({"size": 64, "samples": samples, "lights": [light]}).combined
        assert np.isfinite(combined).all()
        return combined.max()

    for samples in ("adaptive", 16):
        assert brightest([0.0, 0.6, 0.8], samples) < 0.1, "the ambient only"
        assert brightest([0.0, 0.6 * 1.001, 0.8 * 1.001], samples) > 100.0


def test_a_recipe_is_written_as_the_version_its_fields_need(tmp_path):
    v1 = {"size": 64, "lights": [{"type": "point", "position": [0.5, -2.0, 3.0]}, {"direction": [0, 1, 1]}]}
    written = json.loads(matcap_native.normalize_recipe(v1))
    assert written["version"] == 1 and all("falloff" not in light for light in written["lights"])
    # A recipe that uses nothing newer is written as it always was: normalising it again changes no byte.
    text = matcap_native.normalize_recipe(v1)
    assert matcap_native.normalize_recipe(text) == text
    assert json.loads(matcap_native.default_recipe())["version"] == 1
    # A version-2 file that uses nothing newer is written as version 1, which every build reads.
    assert matcap_native.normalize_recipe({**v1, "version": 2}) == text

    falling = {**v1, "lights": [{**v1["lights"][0], "falloff": "inverse_square"}, v1["lights"][1]]}
    written = json.loads(matcap_native.normalize_recipe(falling))
    assert written["version"] == 2
    assert written["lights"][0]["falloff"] == "inverse_square" and "falloff" not in written["lights"][1]
    # A version-1 file that uses the falloff is read, and written as the version it needs.
    assert matcap_native.normalize_recipe({**falling, "version": 1}) == matcap_native.normalize_recipe(falling)
    path = tmp_path / "falling.json"
    path.write_text(matcap_native.normalize_recipe(falling))
    assert json.loads(matcap_native.read_recipe(path)) == written


def test_a_newer_version_is_refused_by_its_version_not_by_its_fields():
    with pytest.raises(ValueError) as error:
        matcap_native.bake({"version": 3, "lights": [{"type": "point", "glow": 1}], "ramp": [0, 1]})
    assert str(error.value) == ("version: the recipe is version 3, from a newer MatCap Creator; this one reads "
                                "versions up to 2: update the add-on to use it")


@pytest.mark.parametrize(
    "lights, message",
    [
        ([{}, {}, {"type": "point", "falloff": "quadratic"}],
         'lights[2].falloff: must be "none" or "inverse_square" (got the text "quadratic")'),
        ([{"type": "point", "falloff": 2}], 'lights[0].falloff: must be "none" or "inverse_square" (got 2)'),
        ([{"direction": [0, 0, 1], "falloff": "inverse_square"}],
         "lights[0].falloff: only point lights have a falloff (a directional light's light never dims)"),
        ([{}, {"falloff": "none"}],
         "lights[1].falloff: only point lights have a falloff (a directional light's light never dims)"),
        ([{"type": "point", "position": [0.0, 0.42, 0.0]}],
         "lights[0].position: is inside the sphere (|position| = 0.42 < 1), where it lights nothing the matcap "
         "shows: place it on or outside the sphere"),
        ([{}, {"type": "point", "position": [0.0, 0.0, 0.0], "falloff": "inverse_square"}],
         "lights[1].position: is inside the sphere (|position| = 0 < 1), where it lights nothing the matcap "
         "shows: place it on or outside the sphere"),
    ],
)
def test_falloff_and_position_errors_name_the_field(lights, message):
    for call in (matcap_native.bake, matcap_native.normalize_recipe):
        with pytest.raises(ValueError) as error:
            call({"size": 8, "lights": lights})
        assert str(error.value) == message


def test_a_point_light_on_the_surface_is_allowed():
    # Exactly on it, and as Blender's float properties round a point meant to be on it.
    for position in ([0.0, 0.0, 1.0], [0.6, 0.0, 0.8], [float(np.float32(0.5 ** 0.5))] * 2 + [0.0]):
        assert matcap_native.bake({"size": 8, "lights": [{"type": "point", "position": position}]}).size == 8
