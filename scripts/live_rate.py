"""How many new matcaps a second the live viewport shows while a slider is dragged, measured
in headless `bpy` through the path Blender takes: each drag step sets a recipe property (its
update callback schedules the timers), and the live viewport's and the live preview's timer
functions run when their timers would fire (DEBOUNCE_S after a change while idle, then every
POLL_S while busy). Background Blender fires no timers itself, so this loop stands in for
its event loop. An update is counted when the views switch to a new live studio light.

Untextured (the default recipe) and textured (a 1024×512 Image: the benchmarks' 64-pixel
checker, docs/speed.md), at the Live Size 512², adaptive sampling, median over runs.

    .venv/bin/python scripts/live_rate.py [--updates N] [--runs R]

`measure()` returns the figures as a dict, for a report script."""

import argparse
import os
import statistics
import sys
import tempfile
import time

UPDATES = 20
RUNS = 3
SIZE = 512
# A drag's mouse moves: one property change per display frame.
DRAG_STEP_S = 1 / 60


def _addon():
    """The add-on, enabled from source in this process's `bpy` (Blender's user data in a
    temporary folder when `bpy` is imported here first)."""
    if "bpy" not in sys.modules:
        os.environ["BLENDER_USER_RESOURCES"] = tempfile.mkdtemp(prefix="mcc-user-")
    import bpy  # noqa: F401  (first: it puts Blender's own modules on the path)

    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import blender_dev

    return sys.modules.get(blender_dev.ADDON_MODULE) or blender_dev.enable_from_source()


def _checker_image(name: str):
    """A 1024×512 byte Image of 64-pixel squares of sRGB 0.9 and 0.1 (the benchmarks')."""
    import bpy
    import numpy as np

    y, x = np.mgrid[0:512, 0:1024]
    value = np.where((x // 64 + y // 64) % 2 == 0, 0.9, 0.1).astype(np.float32)
    image = bpy.data.images.new(name, 1024, 512)
    image.pixels.foreach_set(np.repeat(value[..., None], 4, axis=-1).ravel())
    return image


def _drag(addon, settings, updates: int) -> tuple[float, float]:
    """Drag the shininess slider until the views have shown `updates` new live matcaps.
    Returns (updates a second, main-thread milliseconds in the timers per update)."""
    followers = {addon.blender.live: None, addon.blender.preview: None}  # the time each one's timer fires
    shown, counted, in_timers = addon.blender.live.light(), 0, 0.0
    start = next_step = time.perf_counter()
    while counted < updates:
        now = time.perf_counter()
        if now >= next_step:
            settings.material.shininess = 20.0 + (settings.material.shininess + 7.0) % 200.0
            next_step = max(next_step + DRAG_STEP_S, now)
            for follower, due in list(followers.items()):
                if due is None:
                    followers[follower] = now + follower.DEBOUNCE_S
        for follower, due in list(followers.items()):
            if due is not None and now >= due:
                began = time.perf_counter()
                interval = follower.tick()
                in_timers += time.perf_counter() - began
                followers[follower] = None if interval is None else time.perf_counter() + interval
        if addon.blender.live.error():
            raise RuntimeError(addon.blender.live.error())
        if addon.blender.live.light() != shown:
            shown, counted = addon.blender.live.light(), counted + 1
        wake = min([next_step, *(due for due in followers.values() if due is not None)])
        time.sleep(max(0.0, wake - time.perf_counter()))
    return updates / (time.perf_counter() - start), 1000.0 * in_timers / updates


def _bake_and_write_ms(addon, scene) -> tuple[float, float]:
    """The worker's two steps for the live recipe, timed alone: (bake ms, file write ms)."""
    import matcap_native

    recipe, texture = addon.blender.live.live_recipe(scene), addon.blender.bake_service.texture_of(scene)
    bakes, writes = [], []
    folder = tempfile.mkdtemp(prefix="matcap-live-rate-")
    for n in range(5):
        began = time.perf_counter()
        result = matcap_native.bake(recipe, **texture)
        baked = time.perf_counter()
        result.save(os.path.join(folder, f"{n}.exr"), "exr2")
        bakes.append(baked - began)
        writes.append(time.perf_counter() - baked)
        os.remove(os.path.join(folder, f"{n}.exr"))
    os.rmdir(folder)
    return 1000.0 * statistics.median(bakes), 1000.0 * statistics.median(writes)


def measure(updates: int = UPDATES, runs: int = RUNS) -> dict:
    """Live updates a second (median of `runs` drags of `updates` updates), untextured and
    textured, at 512², with the main thread's share and the worker's steps in milliseconds.
    Loads an empty home file first; Live is off and the Live Size as it was afterwards."""
    import bpy

    addon = _addon()
    preferences = bpy.context.preferences.addons[addon.__name__].preferences
    size = preferences.live_size
    preferences.live_size = SIZE
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    settings = addon.blender.bake_service.settings_of(scene)
    figures = {}
    try:
        for case in ("untextured", "textured"):
            if case == "textured":
                settings.texture_source, settings.image = "IMAGE", _checker_image("live rate checker")
            addon.blender.live.start(scene)
            for follower in (addon.blender.live, addon.blender.preview):
                while follower.tick() is not None:  # the first update: the texture is decoded once
                    time.sleep(follower.POLL_S)
            drags = [_drag(addon, settings, updates) for _ in range(runs)]
            addon.blender.live.stop()
            bake_ms, write_ms = _bake_and_write_ms(addon, scene)
            figures |= {
                f"{case}_updates_per_s": statistics.median(rate for rate, _ in drags),
                f"{case}_main_thread_ms_per_update": statistics.median(ms for _, ms in drags),
                f"{case}_bake_ms": bake_ms,
                f"{case}_write_ms": write_ms,
            }
    finally:
        addon.blender.live.stop()
        preferences.live_size = size
    return figures


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--updates", type=int, default=UPDATES, help="updates per drag (default %(default)s)")
    parser.add_argument("--runs", type=int, default=RUNS, help="drags per case, the median is printed (default %(default)s)")
    args = parser.parse_args(argv)
    figures = measure(args.updates, args.runs)
    print(f"live viewport at {SIZE}², adaptive, {os.cpu_count()} cores, median of {args.runs} drags of "
          f"{args.updates} updates")
    for case in ("untextured", "textured"):
        print(f"  {case:10}  {figures[f'{case}_updates_per_s']:5.1f} updates/s   "
              f"(worker: bake {figures[f'{case}_bake_ms']:.0f} ms + write {figures[f'{case}_write_ms']:.0f} ms; "
              f"main thread {figures[f'{case}_main_thread_ms_per_update']:.1f} ms per update)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
