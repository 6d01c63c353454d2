"""A recipe round-trips through the add-on's scene properties unchanged up to float32
rounding, over random valid recipes that reach every field and its bounds."""

import json
import math
import random

import matcap_native
import numpy as np
import pytest

CASES = 200
LEVEL, COORDINATE = 1.0e4, 1.0e6


class Draw:
    """Random values from one seed, often at or next to the bounds, where rounding shows."""

    def __init__(self, seed: int):
        self.r = random.Random(seed)

    def number(self, low: float, high: float) -> float:
        pick = self.r.random()
        if pick < 0.1:
            return self.r.choice([low, high, 0.0 if low <= 0.0 <= high else low])
        if pick < 0.25:  # tiny magnitudes
            return max(low, min(high, self.r.choice([-1, 1]) * 10 ** self.r.uniform(-12, -3)))
        if pick < 0.4:  # any magnitude
            value = self.r.choice([-1, 1]) * 10 ** self.r.uniform(-3, math.log10(max(abs(low), abs(high), 1e-3)))
            return max(low, min(high, value))
        return self.r.uniform(low, high)

    def triple(self, low=0.0, high=LEVEL):
        return [self.number(low, high) for _ in range(3)]

    def pair(self):
        return [self.number(-COORDINATE, COORDINATE) for _ in range(2)]

    def opacity(self):
        return self.number(0.0, 1.0)

    def direction(self):
        while True:
            d = self.triple(-COORDINATE, COORDINATE)
            if any(abs(v) > 1e-6 for v in d):
                return d

    def light(self):
        light = {"color": self.triple(), "intensity": self.number(0.0, LEVEL)}
        if self.r.random() < 0.5:
            return {"type": "directional", "direction": self.direction(), **light}
        # On or outside the sphere: a point light inside it is refused (it lights nothing shown).
        while True:
            position = self.triple(-COORDINATE, COORDINATE)
            if sum(v * v for v in position) >= 1.0:
                break
        falloff = {"falloff": "inverse_square"} if self.r.random() < 0.5 else {}
        return {"type": "point", "position": position, **falloff, **light}

    def shape(self):
        kind = self.r.choice(["point", "triangle", "circle", "sphere_circle"])
        if kind == "point":
            return {"type": kind, "position": self.pair(), "size": self.number(0.0, COORDINATE),
                    "color": self.triple(), "round": self.r.random() < 0.5, "opacity": self.opacity()}
        if kind == "triangle":
            return {"type": kind, "points": [self.pair() for _ in range(3)],
                    "colors": [self.triple() for _ in range(3)], "opacity": self.opacity()}
        shape = {"type": kind, "color": self.triple(), "softness": self.number(0.0, 1.0), "opacity": self.opacity()}
        if self.r.random() < 0.5:
            shape["edge_color"] = self.triple()
        if kind == "circle":
            return {**shape, "center": self.pair(), "radius": self.number(0.0, COORDINATE)}
        return {**shape, "longitude": self.number(-COORDINATE, COORDINATE), "latitude": self.number(-90.0, 90.0),
                "angular_radius": self.number(0.0, 180.0)}

    def texture(self):
        pick = self.r.random()
        if pick < 0.2:
            return None
        if pick < 0.3:
            return {"image": self.r.choice(["//textures/skin.png", "/tmp/ünïcode folder/a b.exr", "C:\\maps\\x.hdr"])}
        return {"paint": {
            "width": self.r.randint(1, 8192), "height": self.r.randint(1, 8192), "background": self.triple(),
            "interpolation": self.r.choice(["srgb", "linear"]),
            "image": self.r.choice([None, "//paint/base.png"]),
            "shapes": [self.shape() for _ in range(self.r.randint(0, 12))],
        }}

    def recipe(self):
        return {
            "version": 1,
            "size": self.r.choice([1, 8192, self.r.randint(1, 8192)]),
            "samples": self.r.choice(["adaptive", 1, 16, self.r.randint(1, 16)]),
            "rotation": [self.number(-COORDINATE, COORDINATE) for _ in range(3)],
            "flip": self.r.random() < 0.5,
            "material": {"ka": self.number(0.0, LEVEL), "kd": self.number(0.0, LEVEL), "ks": self.number(0.0, LEVEL),
                         "shininess": self.number(0.0, 1.0e6), "ambient": self.triple(), "diffuse": self.triple(),
                         "specular": self.triple()},
            "ambient_light": self.triple(),
            "lights": [self.light() for _ in range(self.r.randint(0, 16))],
            "texture": self.texture(),
            "environment": self.environment(),
        }

    def environment(self):
        pick = self.r.random()
        if pick < 0.4:
            return None
        source = ({"world": self.r.choice(["forest.exr", "city.exr", "sunset.exr"])} if pick < 0.7
                  else {"image": self.r.choice(["//hdri/studio.hdr", "/tmp/ünïcode folder/sky.exr"])})
        return {**source, "strength": self.number(0.0, LEVEL),
                "rotation": [self.number(-COORDINATE, COORDINATE) for _ in range(3)]}


def differences(sent, back, at="recipe"):
    """Where `back` is not `sent` up to float32 rounding: a number must be stored as the same
    float32 (an angle as its radians, as the properties hold it), anything else be equal."""
    if isinstance(sent, dict):
        assert sent.keys() == back.keys(), f"{at}: {sorted(sent)} != {sorted(back)}"
        return [d for k in sent for d in differences(sent[k], back[k], f"{at}.{k}")]
    if isinstance(sent, list):
        assert len(sent) == len(back), at
        return [d for i, (s, b) in enumerate(zip(sent, back)) for d in differences(s, b, f"{at}[{i}]")]
    if isinstance(sent, float):
        angle = any(f in at for f in ("rotation", "longitude", "latitude", "angular_radius"))
        stored = (lambda v: np.float32(math.radians(v))) if angle else np.float32
        if stored(back) != stored(sent):
            return [f"{at}: sent {sent!r}, got back {back!r}: float32 {stored(sent)!r} became {stored(back)!r}"]
        return []
    return [] if sent == back else [f"{at}: sent {sent!r}, got back {back!r}"]


@pytest.mark.parametrize("seed", range(CASES))
def test_a_random_recipe_round_trips_through_the_properties(scene, addon, seed):
    sent = json.loads(matcap_native.normalize_recipe(Draw(seed).recipe()))
    settings = scene.matcap_creator
    addon.core.recipe_convert.from_recipe(settings, sent)
    back = json.loads(matcap_native.normalize_recipe(addon.core.recipe_convert.to_recipe(settings)))
    assert differences(sent, back) == []
