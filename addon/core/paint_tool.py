"""The interactive painting tool's logic, without bpy: where a click lands on the canvas,
which shape a sequence of clicks and drags makes, and what each event asks the tool to do.

In the Image Editor, `region.view2d.region_to_view(x, y)` gives image coordinates (u, v) with
(0, 0) at the image's bottom-left and (1, 1) at its top-right; the canvas has its origin at
the top-left and pixel centres at +0.5."""

import math

# Shapes added while the texture comes from elsewhere would never show: the tool's poll
# message and the Image Editor panel say so.
NOT_PAINTED = "The texture source is not Painted"
# A press and release farther apart than this (region pixels) is a drag: it makes a circle.
DRAG_THRESHOLD_PX = 4.0


def view_to_canvas(u: float, v: float, width: int, height: int) -> tuple[float, float]:
    """Image Editor view coordinates → canvas pixel coordinates."""
    return (u * width, (1.0 - v) * height)


class ShapeBuilder:
    """Turns clicks and drags into recipe shapes. `mode` is "POINT" (a click adds a point) or
    "TRIANGLE" (three clicks add a triangle); a drag always adds a circle whose radius is the
    drag's length on the canvas."""

    def __init__(self, mode: str, color, edge_color, point_size: float, softness: float):
        self.mode = mode
        self.color = [float(c) for c in color]
        self.edge_color = [float(c) for c in edge_color]
        self.point_size = float(point_size)
        self.softness = float(softness)
        self.vertices: list[list[float]] = []

    def gesture(self, press_canvas, release_canvas, region_distance: float):
        """A finished press→release: the shape it completes, or None (a triangle vertex)."""
        if region_distance > DRAG_THRESHOLD_PX:
            radius = math.dist(press_canvas, release_canvas)
            return {"type": "circle", "center": list(press_canvas), "radius": radius, "color": self.color,
                    "edge_color": self.edge_color, "softness": self.softness, "opacity": 1.0}
        if self.mode == "POINT":
            return {"type": "point", "position": list(release_canvas), "size": self.point_size,
                    "color": self.color, "round": True, "opacity": 1.0}
        self.vertices.append(list(release_canvas))
        if len(self.vertices) < 3:
            return None
        points, self.vertices = self.vertices, []
        return {"type": "triangle", "points": points, "colors": [self.color] * 3, "opacity": 1.0}

    def cancel_pending(self) -> int:
        """Drop an unfinished triangle; returns how many vertices were dropped."""
        dropped, self.vertices = len(self.vertices), []
        return dropped


class PaintSession:
    """One run of the modal tool: events in, actions out. `event` returns one of
    ("add", shape), ("undo", None), ("finish", None), ("cancel", None) (Esc or right-click:
    "cancel" when the run added nothing), ("running", None) (consumed) or ("pass", None)
    (for Blender: navigation and the rest)."""

    def __init__(self, builder: ShapeBuilder):
        self.builder = builder
        self.press = None  # (canvas point, region point) of a held left button
        self.added = 0  # shapes this run added, which Ctrl+Z may take back

    def event(self, kind: str, value: str, ctrl: bool, region_xy, canvas_xy, inside: bool = True):
        """One event; `inside` says whether the mouse is over the image's region (a click
        elsewhere, on a sidebar say, is Blender's)."""
        if kind in {"ESC", "RIGHTMOUSE"} and value == "PRESS":
            self.builder.cancel_pending()
            return ("finish" if self.added else "cancel"), None
        if kind == "Z" and ctrl and value == "PRESS":
            if self.builder.cancel_pending() == 0 and self.added > 0:
                self.added -= 1
                return "undo", None
            return "running", None
        if kind == "LEFTMOUSE" and value == "PRESS" and inside:
            self.press = (canvas_xy, region_xy)
            return "running", None
        if kind == "LEFTMOUSE" and value == "RELEASE" and self.press is not None:
            (press_canvas, press_region), self.press = self.press, None
            shape = self.builder.gesture(press_canvas, canvas_xy, math.dist(press_region, region_xy))
            if shape is None:
                return "running", None
            self.added += 1
            return "add", shape
        return "pass", None
