"""The interactive painting tool's logic, without bpy: where a click lands on the canvas, and
which shape a sequence of clicks and drags makes.

In the Image Editor, `region.view2d.region_to_view(x, y)` gives image coordinates (u, v) with
(0, 0) at the image's bottom-left and (1, 1) at its top-right; the canvas has its origin at
the top-left and pixel centres at +0.5."""

import math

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
