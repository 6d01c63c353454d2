"""The interactive tool's pure logic: region → canvas mapping and gestures → shapes."""

import bpy
import matcap_native
import pytest


def test_view_coordinates_map_to_canvas_pixels(addon):
    to_canvas = addon.canvas_tool.view_to_canvas
    assert to_canvas(0.0, 1.0, 1024, 512) == (0.0, 0.0), "the image's top-left is the canvas origin"
    assert to_canvas(1.0, 0.0, 1024, 512) == (1024.0, 512.0)
    assert to_canvas(0.5, 0.5, 1024, 512) == (512.0, 256.0)
    assert to_canvas(0.75, 0.25, 200, 100) == (150.0, 75.0)


def builder(addon, mode):
    return addon.canvas_tool.ShapeBuilder(mode, (1, 0, 0), (0, 0, 1), 6.0, 0.25)


def test_clicks_make_points_and_drags_make_circles(addon):
    b = builder(addon, "POINT")
    point = b.gesture((10.0, 20.0), (10.5, 20.5), region_distance=1.0)
    assert point["type"] == "point" and point["position"] == [10.5, 20.5] and point["size"] == 6.0
    circle = b.gesture((100.0, 50.0), (130.0, 90.0), region_distance=40.0)
    assert circle["type"] == "circle" and circle["center"] == [100.0, 50.0]
    assert circle["radius"] == pytest.approx(50.0) and circle["edge_color"] == [0.0, 0.0, 1.0]
    for shape in (point, circle):
        matcap_native.paint({"width": 200, "height": 100, "shapes": [shape]})


def test_three_clicks_make_a_triangle_and_cancel_drops_the_rest(addon):
    b = builder(addon, "TRIANGLE")
    assert b.gesture((1.0, 1.0), (1.0, 1.0), 0.0) is None
    assert b.gesture((9.0, 1.0), (9.0, 1.0), 0.0) is None
    triangle = b.gesture((5.0, 8.0), (5.0, 8.0), 0.0)
    assert triangle["type"] == "triangle" and triangle["points"] == [[1.0, 1.0], [9.0, 1.0], [5.0, 8.0]]
    b.gesture((2.0, 2.0), (2.0, 2.0), 0.0)
    assert b.cancel_pending() == 1 and b.cancel_pending() == 0


def test_tool_shapes_join_the_painting(scene, addon):
    painting = addon.operators.settings_of(scene).painting
    shape = builder(addon, "POINT").gesture((5.0, 5.0), (5.0, 5.0), 0.0)
    addon.recipe_convert.add_shape(painting, shape)
    assert addon.recipe_convert.painting(painting)["shapes"] == [shape]


def test_the_tool_runs_only_in_an_image_editor():
    assert not bpy.ops.matcap.paint_tool.poll()
