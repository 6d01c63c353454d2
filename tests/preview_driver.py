"""Background Blender runs no timers: the tests run the live preview's timer themselves."""

import time

import bpy


def unschedule(preview) -> None:
    """Drop a pending refresh, so a test sees whether the next change schedules one."""
    if bpy.app.timers.is_registered(preview.tick):
        bpy.app.timers.unregister(preview.tick)


def run(preview, timeout_s: float = 30.0) -> None:
    """Run the preview's timer as the event loop would, until it stops (nothing left to do)."""
    unschedule(preview)
    deadline = time.monotonic() + timeout_s
    while preview.tick() is not None and time.monotonic() < deadline:
        time.sleep(preview.POLL_S)
