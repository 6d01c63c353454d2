"""Long work: progress, Ctrl+C, cancelling from another thread, the batch's SIGINT, the add-on's
modal bakes, and many bakes at once. Latencies are printed, never asserted."""

import contextlib
import json
import os
import signal
import threading
import time
import types

import bpy
import matcap_native
import numpy as np
import pytest

# 2³⁰ sub-samples: a second or more of work on any machine this runs on if nothing stopped
# it; the tests that stop it do so in milliseconds.
LONG = {"size": 2048, "samples": 16}


@contextlib.contextmanager
def python_sigint():
    """Ctrl+C as a Python program has it (KeyboardInterrupt), whatever bpy installed."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def sigint_after(seconds: float) -> list:
    """Send this process SIGINT after `seconds`; the list gets the time it was sent."""
    sent = []

    def send():
        sent.append(time.perf_counter())
        os.kill(os.getpid(), signal.SIGINT)

    threading.Timer(seconds, send).start()
    return sent


def cancel_when_started(job: matcap_native.Job) -> list:
    """Cancel `job` from another thread once its work has begun; the list gets the time."""
    cancelled = []

    def watch():
        while job.progress == 0.0:
            time.sleep(0.005)
        cancelled.append(time.perf_counter())
        job.cancel()

    threading.Thread(target=watch, daemon=True).start()
    return cancelled


def test_a_job_reports_the_whole_of_a_finished_bake():
    job = matcap_native.Job()
    assert (job.progress, job.cancelled) == (0.0, False)
    result = matcap_native.bake({"size": 64}, job=job)
    assert result.size == 64 and job.progress == 1.0
    assert repr(job) == "Job(progress=1.000, cancelled=False)"


def test_ctrl_c_stops_a_bake_within_a_band_and_raises_keyboard_interrupt():
    with python_sigint():
        sent = sigint_after(0.3)
        with pytest.raises(KeyboardInterrupt):
            matcap_native.bake(LONG, backend="cpu")
        latency = time.perf_counter() - sent[0]
    print(f"Ctrl+C to KeyboardInterrupt, 2048² at 16×16: {latency * 1000:.0f} ms")
    # The process is fine: the next bake runs.
    assert matcap_native.bake({"size": 8}).size == 8


def test_ctrl_c_during_an_export_leaves_the_earlier_file_and_no_partial_one(tmp_path):
    path = tmp_path / "m.exr"
    path.write_bytes(b"earlier")
    with python_sigint():
        sigint_after(0.3)
        with pytest.raises(KeyboardInterrupt):
            matcap_native.bake_to_file(LONG, path, "exr2", overwrite=True, backend="cpu")
    assert path.read_bytes() == b"earlier"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.exr"], "no temporary file is left"


@pytest.mark.parametrize("work", ["bake", "bake_to_file", "paint", "render_preview", "contact_sheet"])
def test_a_job_cancelled_from_another_thread_raises_cancelled(work, tmp_path):
    job = matcap_native.Job()
    cancelled = cancel_when_started(job)
    if work == "bake":
        call = lambda: matcap_native.bake(LONG, job=job, backend="cpu")  # noqa: E731
    elif work == "bake_to_file":
        call = lambda: matcap_native.bake_to_file(LONG, tmp_path / "m.png", job=job, backend="cpu")  # noqa: E731
    elif work == "paint":
        circles = [{"type": "circle", "center": [4096, 4096], "radius": 3000, "color": [1, 0.5, 0]}] * 100
        call = lambda: matcap_native.paint({"width": 8192, "height": 8192, "shapes": circles}, job=job)  # noqa: E731
    elif work == "render_preview":
        sphere = addon_sphere()
        view, projection = matcap_native.frame(sphere, size=(2048, 2048))
        matcap = matcap_native.bake({"size": 64})
        call = lambda: matcap_native.render_preview(  # noqa: E731
            sphere, matcap, view, projection, size=(2048, 2048), samples=8, backend="cpu", job=job
        )
    else:
        matcaps = [matcap_native.bake({"size": 64, "rotation": [0, 10 * i, 0]}) for i in range(16)]
        call = lambda: matcap_native.contact_sheet(addon_sphere(), matcaps, cell=(1024, 1024), samples=4, job=job)  # noqa: E731
    with pytest.raises(matcap_native.Cancelled, match="^cancelled$"):
        call()
    latency = time.perf_counter() - cancelled[0]
    print(f"{work}: cancel() to Cancelled {latency * 1000:.0f} ms, {job.progress:.1%} done")
    assert job.cancelled and job.progress < 1.0
    assert list(tmp_path.iterdir()) == [], "a cancelled export writes nothing"


def test_a_bake_beside_other_threads_bakes_gets_its_share_and_stops_without_waiting_for_them():
    # On one pool shared by every thread, a bake started while others fill it ran its rows as
    # theirs finished, and a cancel waited for them (half a second per thread baking beside).
    others = [matcap_native.Job() for _ in range(4)]

    def bake_beside(job):
        with contextlib.suppress(matcap_native.Cancelled):
            matcap_native.bake(LONG, job=job, backend="cpu")

    threads = [threading.Thread(target=bake_beside, args=(j,)) for j in others]
    for t in threads:
        t.start()
    try:
        while min(j.progress for j in others) == 0.0:
            time.sleep(0.005)
        job = matcap_native.Job()
        cancelled = cancel_when_started(job)
        with pytest.raises(matcap_native.Cancelled):
            matcap_native.bake(LONG, job=job, backend="cpu")
        latency = time.perf_counter() - cancelled[0]
        beside = [j.progress for j in others]
    finally:
        for j in others:
            j.cancel()
        for t in threads:
            t.join()
    print(f"beside 4 bakes: cancel() to Cancelled {latency * 1000:.0f} ms; theirs {min(beside):.0%}–{max(beside):.0%} done")
    assert max(beside) < 1.0, "the bake started and stopped while the others were still baking"


def addon_sphere() -> matcap_native.Mesh:
    """A UV sphere of Blender's own, as a native mesh."""
    bpy.ops.wm.read_homefile(use_empty=True)
    bpy.ops.mesh.primitive_uv_sphere_add(segments=64, ring_count=32)
    mesh = bpy.context.object.data
    mesh.calc_loop_triangles()
    positions = np.array([v.co for v in mesh.vertices], dtype=np.float32)
    normals = np.array([v.normal for v in mesh.vertices], dtype=np.float32)
    indices = np.array([t.vertices for t in mesh.loop_triangles], dtype=np.uint32)
    return matcap_native.Mesh(positions, normals, indices)


def test_progress_is_called_on_the_calling_thread_and_its_exception_stops_the_work():
    seen = []

    def progress(fraction):
        seen.append((fraction, threading.current_thread() is threading.main_thread()))
        if len(seen) == 3:
            raise RuntimeError("enough")

    with pytest.raises(RuntimeError, match="enough"):
        matcap_native.bake(LONG, backend="cpu", progress=progress)
    assert len(seen) == 3 and all(on_main for _, on_main in seen)
    fractions = [f for f, _ in seen]
    assert fractions == sorted(fractions) and 0.0 <= fractions[0] and fractions[-1] < 1.0


def test_a_painting_that_would_take_hours_is_refused_before_it_starts():
    circles = [{"type": "circle", "center": [4096, 4096], "radius": 3000, "color": [1, 1, 1]}] * 100_000
    start = time.perf_counter()
    with pytest.raises(ValueError, match=r"^shapes: cover 3602\.4 billion canvas pixels in all .* at most 8\.6 billion"):
        matcap_native.paint({"width": 8192, "height": 8192, "shapes": circles})
    print(f"refused in {(time.perf_counter() - start) * 1000:.0f} ms")


def test_many_python_threads_baking_at_once_match_one_at_a_time():
    recipes = [{"size": 96, "material": {"shininess": 5.0 * (i + 1)}, "rotation": [0, 7.0 * i, 0]} for i in range(12)]
    alone = [matcap_native.bake(r, backend="cpu").combined for r in recipes]
    together = [None] * len(recipes)

    def bake(i):
        together[i] = matcap_native.bake(recipes[i], backend="cpu").combined

    threads = [threading.Thread(target=bake, args=(i,)) for i in range(len(recipes))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for i, (a, b) in enumerate(zip(alone, together)):
        np.testing.assert_array_equal(a, b, err_msg=f"recipe {i}")


# The batch command's own Ctrl+C.


def test_sigint_during_the_batch_stops_it_with_no_partial_file(addon, tmp_path, capsys):
    recipes = []
    for name in ("first", "second", "third"):
        recipes.append(tmp_path / f"{name}.json")
        recipes[-1].write_text(json.dumps({"size": 32} if name == "first" else LONG))
    out = tmp_path / "out"
    out.mkdir()
    (out / "second.png").write_bytes(b"earlier")
    # As `blender --background` leaves it: SIGINT is not Python's KeyboardInterrupt.
    blenders = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        sent = sigint_after(1.0)
        code = addon.cli.batch.execute(["bake", *map(str, recipes), "--out", str(out), "--format", "png", "--overwrite"])
        latency = time.perf_counter() - sent[0]
        assert signal.getsignal(signal.SIGINT) == signal.SIG_IGN, "the batch put back the handler it found"
    finally:
        signal.signal(signal.SIGINT, blenders)
    print(f"SIGINT to the batch's exit: {latency * 1000:.0f} ms")
    assert code == 130
    err = capsys.readouterr().err
    assert "[2/3] " in err and "second.json: interrupted, nothing written for it" in err
    assert "matcap_creator: interrupted: 1 of 3 written, 0 failed, 1 not started" in err
    assert sorted(p.name for p in out.iterdir()) == ["first.png", "second.png"]
    assert (out / "second.png").read_bytes() == b"earlier"


def test_the_batch_prints_a_large_bake_s_progress(addon, tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(addon.cli.batch, "PROGRESS_EVERY_S", 0.0)
    recipe = tmp_path / "big.json"
    # (Progress is looked at every 50 ms: LONG takes a second or more, where a 1024² bake at
    # 4×4 can end before the first look and print none.)
    recipe.write_text(json.dumps(LONG))
    assert addon.cli.batch.execute(["bake", str(recipe), "--out", str(tmp_path / "out"), "--format", "png"]) == 0
    lines = capsys.readouterr().out.splitlines()
    progress = [line for line in lines if line.startswith(f"[1/1] {recipe}: ")]
    assert progress and all(line.endswith("%") for line in progress), lines
    assert lines[-1].startswith("matcap_creator: 1 of 1 written, 0 failed")


# The add-on's modal bakes, driven as Blender's event loop would drive them.


class _Events:
    """Stand-ins for what the modal loop touches of Blender's window manager and workspace."""

    def __init__(self):
        self.progress, self.status, self.timers = [], [], 0

    def event_timer_add(self, seconds, window=None):
        self.timers += 1
        return "timer"

    def event_timer_remove(self, timer):
        self.timers -= 1

    def progress_begin(self, low, high):
        self.progress.append("begin")

    def progress_update(self, value):
        self.progress.append(value)

    def progress_end(self):
        self.progress.append("end")

    def modal_handler_add(self, operator):
        pass

    def status_text_set(self, text):
        self.status.append(text)


def _modal(addon, operator_class, **members):
    """An object running `operator_class`'s modal loop and finish outside Blender's event loop
    (with `members` of the operator that its finish uses)."""
    reports = []
    run = type("Run", (addon.operators.base.ModalWork,), {
        "bl_label": operator_class.bl_label,
        "finish": operator_class.finish,
        "report": lambda self, kind, message: reports.append((kind.pop(), message)),
        **members,
    })()
    events = _Events()
    context = types.SimpleNamespace(window_manager=events, workspace=events, window=None, scene=bpy.context.scene,
                                    screen=bpy.context.screen)
    return run, context, events, reports


def _bake_and_apply(addon):
    """`_modal` for Bake & Apply, which bakes into the file that its finish installs."""
    operator = addon.operators.bake.MATCAP_OT_bake_and_apply
    return _modal(addon, operator, prepare=operator.prepare)


def _drive(run, context, presses_esc_at=None):
    """Send timer events (and Esc once progress passes `presses_esc_at`) until the loop ends."""
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        esc = presses_esc_at is not None and run._work.progress > presses_esc_at
        event = types.SimpleNamespace(type="ESC" if esc else "TIMER", value="PRESS")
        state = run.modal(context, event)
        if state != {"RUNNING_MODAL"} and state != {"PASS_THROUGH"}:
            return state
        time.sleep(0.02)
    raise AssertionError("the modal loop did not end")


def test_bake_and_apply_from_the_ui_bakes_off_the_main_thread_and_installs_at_the_end(addon, scene, user_matcaps):
    settings = addon.blender.bake_service.settings_of(scene)
    settings.size, settings.name = 1024, "Modal"
    run, context, events, reports = _bake_and_apply(addon)
    assert run.start(context, run.prepare(context)) == {"RUNNING_MODAL"}
    assert _drive(run, context) == {"FINISHED"}
    assert reports[-1][0] == "INFO" and reports[-1][1].startswith("Installed matcap mcc_")
    assert settings.installed_name in addon.blender.studio.matcap_names()
    assert events.progress[0] == "begin" and events.progress[-1] == "end" and events.timers == 0
    assert events.status[-1] is None, "the status bar is given back"


def test_esc_cancels_bake_and_apply_and_changes_nothing(addon, scene, user_matcaps):
    settings = addon.blender.bake_service.settings_of(scene)
    settings.size, settings.sampling, settings.samples = 2048, "FIXED", 16
    before = sorted(os.listdir(user_matcaps)) if user_matcaps.exists() else []
    lights = set(addon.blender.studio.matcap_names())
    run, context, events, reports = _bake_and_apply(addon)
    run.start(context, run.prepare(context))
    start = time.perf_counter()
    assert _drive(run, context, presses_esc_at=0.0) == {"CANCELLED"}
    print(f"Esc to the end of Bake & Apply: {(time.perf_counter() - start) * 1000:.0f} ms")
    assert reports == [("WARNING", "Bake & Apply cancelled: nothing was changed")]
    assert set(addon.blender.studio.matcap_names()) == lights and settings.installed_name == ""
    assert (sorted(os.listdir(user_matcaps)) if user_matcaps.exists() else []) == before
    assert events.timers == 0 and events.progress[-1] == "end"


def test_esc_cancels_an_export_and_leaves_the_earlier_file(addon, scene, tmp_path):
    settings = addon.blender.bake_service.settings_of(scene)
    settings.size, settings.sampling, settings.samples = 2048, "FIXED", 16
    path = tmp_path / "m.exr"
    path.write_bytes(b"earlier")
    run, context, events, reports = _modal(addon, addon.operators.bake.MATCAP_OT_export)
    run.start(context, addon.blender.bake_service.prepare_export(scene, str(path), "exr2", True))
    assert _drive(run, context, presses_esc_at=0.0) == {"CANCELLED"}
    assert reports[0][0] == "WARNING" and path.read_bytes() == b"earlier"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.exr"]


@pytest.mark.parametrize("esc", [False, True])
def test_the_preview_render_bakes_off_the_main_thread_and_esc_cancels_it(addon, scene, esc):
    import workbench

    workbench.add_sphere(scene)
    scene.render.resolution_x = scene.render.resolution_y = 32
    settings = addon.blender.bake_service.settings_of(scene)
    settings.name, settings.size = "Modal", 2048
    if esc:
        settings.sampling, settings.samples = "FIXED", 16
    operator = addon.operators.render.MATCAP_OT_preview_render
    run, context, events, reports = _modal(addon, operator, native=True, _native=operator._native)
    run.start(context, addon.blender.bake_service.prepare_bake(scene))
    state = _drive(run, context, presses_esc_at=0.0 if esc else None)
    if esc:
        assert state == {"CANCELLED"} and "Modal preview render" not in bpy.data.images
        assert reports == [("WARNING", "Preview Render cancelled: nothing was changed")]
    else:
        assert state == {"FINISHED"} and tuple(bpy.data.images["Modal preview render"].size) == (32, 32)
    assert events.timers == 0 and events.progress[-1] == "end"


def test_blender_ending_the_loop_stops_the_work_before_it_returns(addon, scene):
    settings = addon.blender.bake_service.settings_of(scene)
    settings.size, settings.sampling, settings.samples = 2048, "FIXED", 16
    run, context, events, _ = _bake_and_apply(addon)
    run.start(context, run.prepare(context))
    while run._work.progress == 0.0:
        time.sleep(0.01)
    run.cancel(context)  # as Blender calls it when a file is loaded mid-bake
    assert run._work.done() and events.timers == 0 and events.progress[-1] == "end"


def test_scripts_and_background_runs_bake_before_the_operator_returns(addon, scene, user_matcaps):
    addon.blender.bake_service.settings_of(scene).size = 32
    assert bpy.ops.matcap.bake_and_apply("INVOKE_DEFAULT") == {"FINISHED"}, "no window: no modal loop"
    assert addon.blender.bake_service.settings_of(scene).installed_name


def test_a_thousand_property_changes_only_schedule_and_the_timer_shows_the_last(addon, scene, monkeypatch):
    import preview_driver

    preview = addon.blender.preview
    baked = []
    real_bake = matcap_native.bake
    monkeypatch.setattr(matcap_native, "bake", lambda recipe, **kw: baked.append(recipe) or real_bake(recipe, **kw))
    preview_driver.run(preview)
    baked.clear()
    preview_driver.unschedule(preview)
    start = time.perf_counter()
    for step in range(1000):
        scene.matcap_creator.material.shininess = 1.0 + step
    print(f"1,000 property changes: {(time.perf_counter() - start) * 1000:.0f} ms")
    assert baked == [], "no bake runs in an update callback"
    assert bpy.app.timers.is_registered(preview.tick)
    preview_driver.run(preview)
    assert [r["material"]["shininess"] for r in baked] == [1000.0], "one bake, of the latest recipe"
    assert preview.error == ""


def test_work_that_fails_unexpectedly_raises_on_the_main_thread(addon):
    def broken(job):
        raise KeyError("a bug")

    work = addon.core.long_work.Work(broken)
    work.wait(10)
    assert work.done()
    with pytest.raises(KeyError, match="a bug"):
        work.outcome()


class _Panic(BaseException):
    """Stands in for pyo3's PanicException: a BaseException, not an Exception."""


def test_bake_and_apply_reports_work_that_panics_in_the_work_s_own_words(addon, scene):
    def panics(job):
        raise _Panic("index out of bounds")

    run, context, events, reports = _modal(addon, addon.operators.bake.MATCAP_OT_bake_and_apply)
    run.start(context, panics)
    assert _drive(run, context) == {"CANCELLED"}
    assert reports == [("ERROR", "Bake & Apply failed: _Panic: index out of bounds")]
    assert events.timers == 0 and events.progress[-1] == "end"
