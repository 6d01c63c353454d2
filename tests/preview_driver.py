"""Background Blender runs no timers: the tests run the timer of the live preview (or of the
live viewport, which works the same way: `tick`, `POLL_S`) themselves."""

import time

import bpy


def unschedule(follower) -> None:
    """Drop a pending refresh, so a test sees whether the next change schedules one."""
    if bpy.app.timers.is_registered(follower.tick):
        bpy.app.timers.unregister(follower.tick)


def run(follower, timeout_s: float = 30.0) -> None:
    """Run the follower's timer as the event loop would, until it stops (nothing left to do)."""
    unschedule(follower)
    deadline = time.monotonic() + timeout_s
    while follower.tick() is not None and time.monotonic() < deadline:
        time.sleep(follower.POLL_S)
