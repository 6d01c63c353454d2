"""The interactive tool's pure logic: region → canvas mapping and gestures → shapes."""

import types

import bpy
import matcap_native
import pytest


def test_view_coordinates_map_to_canvas_pixels(addon):
    to_canvas = addon.core.paint_tool.view_to_canvas
    assert to_canvas(0.0, 1.0, 1024, 512) == (0.0, 0.0), "the image's top-left is the canvas origin"
    assert to_canvas(1.0, 0.0, 1024, 512) == (1024.0, 512.0)
    assert to_canvas(0.5, 0.5, 1024, 512) == (512.0, 256.0)
    assert to_canvas(0.75, 0.25, 200, 100) == (150.0, 75.0)


def builder(addon, mode):
    return addon.core.paint_tool.ShapeBuilder(mode, (1, 0, 0), (0, 0, 1), 6.0, 0.25)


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
    painting = addon.blender.bake_service.settings_of(scene).painting
    shape = builder(addon, "POINT").gesture((5.0, 5.0), (5.0, 5.0), 0.0)
    addon.core.recipe_convert.add_shape(painting, shape)
    assert addon.core.recipe_convert.painting(painting)["shapes"] == [shape]


def test_the_tool_runs_only_in_an_image_editor(scene):
    scene.matcap_creator.texture_source = "PAINT"
    assert not bpy.ops.matcap.paint_tool.poll()
    with pytest.raises(RuntimeError, match="Run it in an Image Editor"):
        bpy.ops.matcap.paint_tool()


def test_the_tool_runs_only_when_the_texture_is_painted(scene, addon):
    # Shapes added to a painting that is not the texture would never show.
    settings = scene.matcap_creator
    assert settings.texture_source == "NONE"
    assert not bpy.ops.matcap.paint_tool.poll()
    with pytest.raises(RuntimeError, match="The texture source is not Painted: set Texture to Painted in the MatCap sidebar"):
        bpy.ops.matcap.paint_tool()
    poll = addon.operators.paint_tool.MATCAP_OT_paint_tool.poll
    in_image_editor = types.SimpleNamespace(scene=scene, area=types.SimpleNamespace(type="IMAGE_EDITOR"))
    for source in ("NONE", "IMAGE", "FILE"):
        settings.texture_source = source
        assert not poll(in_image_editor), source
    settings.texture_source = "PAINT"
    assert poll(in_image_editor)


def session(addon, mode="POINT"):
    return addon.core.paint_tool.PaintSession(builder(addon, mode))


def click(s, x, y, inside=True):
    """Press and release at one place; region and canvas coordinates are the same here."""
    assert s.event("LEFTMOUSE", "PRESS", False, (x, y), (x, y), inside) == ("running", None) or not inside
    return s.event("LEFTMOUSE", "RELEASE", False, (x, y), (x, y), inside)


def test_the_session_turns_events_into_actions(addon):
    s = session(addon)
    action, point = click(s, 10, 20)
    assert action == "add" and point["type"] == "point" and point["position"] == [10, 20]
    s.event("LEFTMOUSE", "PRESS", False, (100, 100), (100, 100))
    assert s.event("MOUSEMOVE", "NOTHING", False, (120, 100), (120, 100)) == ("pass", None)
    action, circle = s.event("LEFTMOUSE", "RELEASE", False, (130, 100), (130, 100))
    assert action == "add" and circle["type"] == "circle" and circle["radius"] == pytest.approx(30.0)
    assert s.event("Z", "PRESS", True, (0, 0), (0, 0)) == ("undo", None)
    assert s.event("Z", "PRESS", True, (0, 0), (0, 0)) == ("undo", None)
    assert s.event("Z", "PRESS", True, (0, 0), (0, 0)) == ("running", None), "only this run's shapes"
    assert s.event("Z", "PRESS", False, (0, 0), (0, 0)) == ("pass", None), "plain Z is Blender's"
    assert s.event("WHEELUPMOUSE", "PRESS", False, (0, 0), (0, 0)) == ("pass", None), "zoom still works"
    assert s.event("ESC", "PRESS", False, (0, 0), (0, 0)) == ("cancel", None), "nothing left added"


def test_clicks_outside_the_image_region_are_blenders(addon):
    s = session(addon)
    assert s.event("LEFTMOUSE", "PRESS", False, (-5, 10), (-5, 10), inside=False) == ("pass", None)
    assert s.event("LEFTMOUSE", "RELEASE", False, (-5, 10), (-5, 10), inside=False) == ("pass", None)
    assert click(s, 5, 5)[0] == "add"
    assert s.event("RIGHTMOUSE", "PRESS", False, (0, 0), (0, 0)) == ("finish", None)


def test_in_triangle_mode_undo_first_drops_pending_vertices(addon):
    s = session(addon, "TRIANGLE")
    assert click(s, 1, 1) == ("running", None)
    assert click(s, 9, 1) == ("running", None)
    action, triangle = click(s, 5, 8)
    assert action == "add" and triangle["points"] == [[1, 1], [9, 1], [5, 8]]
    click(s, 2, 2)
    assert s.event("Z", "PRESS", True, (0, 0), (0, 0)) == ("running", None), "the pending vertex goes first"
    assert s.event("Z", "PRESS", True, (0, 0), (0, 0)) == ("undo", None)
    assert s.event("ESC", "PRESS", False, (0, 0), (0, 0)) == ("cancel", None)


class FakeView2D:
    """The Image Editor's view of a 1024×512 image drawn 1:1 from region pixel (0, 0)."""

    def region_to_view(self, x, y):
        return x / 1024, y / 512


def fake_context(scene, status):
    region = types.SimpleNamespace(width=1100, height=600, view2d=FakeView2D())
    return types.SimpleNamespace(
        scene=scene,
        region=region,
        window_manager=types.SimpleNamespace(modal_handler_add=lambda op: status.append("modal")),
        workspace=types.SimpleNamespace(status_text_set=status.append),
    )


def fake_event(kind, value, x, y, ctrl=False):
    return types.SimpleNamespace(type=kind, value=value, mouse_region_x=x, mouse_region_y=y, ctrl=ctrl)


def test_the_modal_operator_applies_the_sessions_actions_to_the_scene(scene, addon):
    # The operator's own invoke and modal, driven with Blender-shaped events (background
    # Blender has no event loop to run a modal operator).
    tool = addon.operators.paint_tool.MATCAP_OT_paint_tool
    settings = addon.blender.bake_service.settings_of(scene)
    settings.painting.tool_color = (0.0, 1.0, 0.0)
    status = []
    context = fake_context(scene, status)
    op = types.SimpleNamespace()
    assert tool.invoke(op, context, fake_event("LEFTMOUSE", "PRESS", 0, 0)) == {"RUNNING_MODAL"}
    assert status[0] == "modal" and "Esc" in status[1]
    assert tool.modal(op, context, fake_event("LEFTMOUSE", "PRESS", 256, 384)) == {"RUNNING_MODAL"}
    assert tool.modal(op, context, fake_event("LEFTMOUSE", "RELEASE", 256, 384)) == {"RUNNING_MODAL"}
    shapes = settings.painting.shapes
    assert len(shapes) == 1 and shapes[0].type == "POINT"
    assert tuple(shapes[0].position) == (256.0, 128.0), "region y up → canvas y down"
    assert tuple(shapes[0].color) == (0.0, 1.0, 0.0)
    image = bpy.data.images[f"{settings.name} texture"]
    assert image.pixels[(383 * 1024 + 256) * 4 + 1] > 0.9, "the texture Image shows the new point"
    tool.modal(op, context, fake_event("LEFTMOUSE", "PRESS", 600, 300))
    tool.modal(op, context, fake_event("LEFTMOUSE", "RELEASE", 650, 300))
    assert len(shapes) == 2 and shapes[1].type == "CIRCLE" and shapes[1].radius == pytest.approx(50.0)
    assert settings.painting.active_shape == 1
    assert tool.modal(op, context, fake_event("Z", "PRESS", 0, 0, ctrl=True)) == {"RUNNING_MODAL"}
    assert len(shapes) == 1 and settings.painting.active_shape == 0
    assert tool.modal(op, context, fake_event("LEFTMOUSE", "PRESS", 1200, 300)) == {"PASS_THROUGH"}, "off the region"
    assert tool.modal(op, context, fake_event("ESC", "PRESS", 0, 0)) == {"FINISHED"}
    assert status[-1] is None and len(shapes) == 1
