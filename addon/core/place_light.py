"""Place Light's logic, without bpy: where on the matcap a click lands, which light direction
puts the highlight there, and what each event asks the tool to do.

The Image Editor shows the matcap image: view coordinates (u, v) in [0, 1]², v up, are
matcap position m = ((u − ½)/0.496, (v − ½)/0.496) (docs/conventions.md, Matcap pixel ↔
normal), mirrored in x where the recipe flips. A light's Blinn–Phong highlight peaks where
N = H, that is where L is the reflection of V = (0, 0, 1) about N."""

import math

SCALE = 0.496
# Clicks past the rim (without Shift) are held just inside it.
EDGE = 0.999
# Shift past the rim places a rim light: tilted behind the sphere by RIM_TILT degrees at the
# rim, RIM_TILT_PER_RADIUS more per disk radius the cursor is beyond it, up to RIM_MAX_TILT.
RIM_TILT, RIM_TILT_PER_RADIUS, RIM_MAX_TILT = 60.0, 100.0, 85.0


def view_to_disk(u: float, v: float, flip: bool) -> tuple[float, float]:
    """Image Editor view coordinates of the matcap image → matcap position m."""
    mx, my = (u - 0.5) / SCALE, (v - 0.5) / SCALE
    return (-mx if flip else mx), my


def highlight_direction(mx: float, my: float, rim: bool = False) -> list[float]:
    """The direction towards a light whose highlight peaks at matcap position m: the
    reflection of V about the normal there. Past the rim: a rim light with `rim`, else the
    nearest point inside."""
    r = math.hypot(mx, my)
    if r > 1.0 and rim:
        tilt = math.radians(min(RIM_TILT + (r - 1.0) * RIM_TILT_PER_RADIUS, RIM_MAX_TILT))
        return [mx / r * math.cos(tilt), my / r * math.cos(tilt), -math.sin(tilt)]
    if r > EDGE:
        mx, my = mx * EDGE / r, my * EDGE / r
    nz = math.sqrt(max(0.0, 1.0 - mx * mx - my * my))
    return [2.0 * nz * mx, 2.0 * nz * my, 2.0 * nz * nz - 1.0]


class PlaceSession:
    """One run of the tool: events in, actions out. `event` returns ("set", direction) (a
    click or drag), ("undo", direction) (Ctrl+Z: the direction before the last drag),
    ("finish", None) or ("cancel", None) (Esc or right-click: "cancel" when the run placed
    nothing), ("running", None) (consumed) or ("pass", None) (navigation and the rest)."""

    def __init__(self, direction):
        self.direction = list(direction)
        self.before = []  # the direction before each drag of this run, for Ctrl+Z
        self.dragging = False

    def event(self, kind: str, value: str, ctrl: bool, shift: bool, disk_xy, inside: bool = True):
        if kind in {"ESC", "RIGHTMOUSE"} and value == "PRESS":
            return ("finish" if self.before else "cancel"), None
        if kind == "Z" and ctrl and value == "PRESS":
            if not self.before or self.dragging:
                return "running", None
            self.direction = self.before.pop()
            return "undo", self.direction
        if kind == "LEFTMOUSE" and value == "PRESS" and inside:
            self.before.append(self.direction)
            self.dragging = True
            return self._place(disk_xy, shift)
        if kind == "MOUSEMOVE" and self.dragging:
            return self._place(disk_xy, shift)
        if kind == "LEFTMOUSE" and value == "RELEASE" and self.dragging:
            self.dragging = False
            return self._place(disk_xy, shift)
        return "pass", None

    def _place(self, disk_xy, shift):
        self.direction = highlight_direction(*disk_xy, rim=shift)
        return "set", self.direction
