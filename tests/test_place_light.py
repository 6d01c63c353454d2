"""Place Light's logic: where a click lands on the matcap, the light that puts its highlight
there, and what each event asks the tool to do."""

import math

import bpy
import matcap_native
import numpy as np
import pytest


def highlight_peak(addon, direction, flip=False, size=256):
    """The pixel (column, row) where one directional light's specular pass peaks."""
    baked = matcap_native.bake({
        "size": size, "flip": flip, "ambient_light": [0, 0, 0],
        "material": {"ka": 0, "kd": 0, "ks": 1, "shininess": 3000},
        "lights": [{"type": "directional", "direction": direction}],
    })
    specular = baked.specular.sum(axis=2)
    row, column = np.unravel_index(np.argmax(specular), specular.shape)
    return column, row


@pytest.mark.parametrize("u, v, flip", [(0.5, 0.5, False), (0.3, 0.72, False), (0.81, 0.42, False), (0.62, 0.2, True),
                                        (0.12, 0.55, False), (0.5, 0.93, True)])
def test_the_highlight_peaks_within_a_pixel_of_the_click(addon, u, v, flip):
    tool = addon.core.place_light
    direction = tool.highlight_direction(*tool.view_to_disk(u, v, flip))
    column, row = highlight_peak(addon, direction, flip)
    # The click's pixel: view (u, v) has v up, the image's rows run down.
    assert abs(column + 0.5 - u * 256) <= 1.0 and abs(row + 0.5 - (1 - v) * 256) <= 1.0, (column, row)


def test_clicks_past_the_rim_hold_the_highlight_at_the_rim_and_shift_makes_a_rim_light(addon):
    tool = addon.core.place_light
    held = tool.highlight_direction(1.3, 0.0)
    assert held[2] < 0 and held == pytest.approx(tool.highlight_direction(tool.EDGE, 0.0))
    rim = tool.highlight_direction(0.0, 1.1, rim=True)
    tilt = math.degrees(math.asin(-rim[2]))
    assert rim[0] == pytest.approx(0.0) and rim[1] > 0 and tilt == pytest.approx(tool.RIM_TILT + 0.1 * tool.RIM_TILT_PER_RADIUS)
    assert math.degrees(math.asin(-tool.highlight_direction(0.0, 9.0, rim=True)[2])) == pytest.approx(tool.RIM_MAX_TILT)
    # A rim light lights the top rim from behind: its highlight sits near the top of the disk.
    column, row = highlight_peak(addon, rim)
    m = ((column + 0.5) / 256 - 0.5) / 0.496, (0.5 - (row + 0.5) / 256) / 0.496
    assert math.hypot(*m) > 0.85 and m[1] > 0.85, m


def test_drags_follow_the_cursor_and_ctrl_z_takes_back_each_placement(addon):
    session = addon.core.place_light.PlaceSession([0.0, 0.0, 1.0])
    assert session.event("MOUSEMOVE", "NOTHING", False, False, (0.3, 0.3)) == ("pass", None), "no button held"
    action, first = session.event("LEFTMOUSE", "PRESS", False, False, (0.2, 0.1))
    assert action == "set" and first == addon.core.place_light.highlight_direction(0.2, 0.1)
    action, moved = session.event("MOUSEMOVE", "NOTHING", False, False, (0.5, 0.1))
    assert action == "set" and moved == addon.core.place_light.highlight_direction(0.5, 0.1), "live while dragging"
    assert session.event("LEFTMOUSE", "RELEASE", False, False, (0.6, 0.1))[0] == "set"
    session.event("LEFTMOUSE", "PRESS", False, True, (0.0, 1.2))
    session.event("LEFTMOUSE", "RELEASE", False, True, (0.0, 1.2))
    assert session.event("Z", "PRESS", True, False, (0, 0)) == ("undo", addon.core.place_light.highlight_direction(0.6, 0.1))
    assert session.event("Z", "PRESS", True, False, (0, 0)) == ("undo", [0.0, 0.0, 1.0])
    assert session.event("Z", "PRESS", True, False, (0, 0)) == ("running", None), "nothing left to take back"
    assert session.event("ESC", "PRESS", False, False, (0, 0)) == ("cancel", None), "all taken back: nothing placed"
    session.event("LEFTMOUSE", "PRESS", False, False, (0.1, 0.1))
    assert session.event("Z", "PRESS", True, False, (0, 0)) == ("running", None), "not while dragging"
    session.event("LEFTMOUSE", "RELEASE", False, False, (0.1, 0.1))
    assert session.event("ESC", "PRESS", False, False, (0, 0)) == ("finish", None)


def test_a_click_outside_the_editor_is_blenders_and_esc_without_a_placement_cancels(addon):
    session = addon.core.place_light.PlaceSession([0.0, 0.0, 1.0])
    assert session.event("LEFTMOUSE", "PRESS", False, False, (0.0, 0.0), inside=False) == ("pass", None)
    assert session.event("WHEELUPMOUSE", "PRESS", False, False, (0.0, 0.0)) == ("pass", None), "zoom is Blender's"
    assert session.event("RIGHTMOUSE", "PRESS", False, False, (0.0, 0.0)) == ("cancel", None)


def test_the_tool_aims_a_directional_light_in_an_image_editor(addon, scene):
    settings = addon.blender.bake_service.settings_of(scene)
    with pytest.raises(RuntimeError, match="Run it in an Image Editor"):
        bpy.ops.matcap.place_light()
    settings.lights[settings.active_light].type = "POINT"
    with pytest.raises(RuntimeError, match="The active light is a point light"):
        bpy.ops.matcap.place_light()
    settings.lights.clear()
    with pytest.raises(RuntimeError, match="No light chosen"):
        bpy.ops.matcap.place_light()


def test_the_tool_shows_the_scenes_matcap(addon, scene):
    settings = addon.blender.bake_service.settings_of(scene)
    image = addon.operators.place_light.show(scene)
    assert tuple(image.size) == (256, 256) and image.is_float
    pixels = np.array(image.pixels[:]).reshape(256, 256, 4)[::-1]
    expected = matcap_native.bake({**addon.blender.bake_service.recipe_for_bake(scene), "size": 256, "samples": 2}).combined
    assert np.abs(pixels[..., :3] - expected).max() < 1e-6 and image.name == f"{settings.name} matcap"
