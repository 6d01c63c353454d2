"""The add-on's background workers when the work raises what nobody expected: a native panic
(`pyo3_runtime.PanicException`, a BaseException), a bug's exception, even SystemExit. The
worker reports it as the bake's outcome and bakes the next recipe."""

import threading
import time

import matcap_native
import pytest


class Panic(BaseException):
    """Stands in for pyo3's PanicException: a BaseException, not an Exception."""


def flaky_bake(error: BaseException):
    """A `bake` that raises `error` the first time it is called, then returns its recipe's
    size; the list gets the sizes it baked."""
    baked = []

    def bake(recipe, **keywords):
        if not baked and error is not None:
            baked.append(None)
            raise error
        baked.append(recipe["size"])
        return recipe["size"]

    return bake, baked


@pytest.mark.parametrize("error", [Panic("thread panicked"), KeyError("a bug"), SystemExit(3), KeyboardInterrupt()],
                         ids=lambda e: type(e).__name__)
def test_the_latest_only_worker_reports_any_exception_and_bakes_the_next_recipe(addon, error):
    bake, baked = flaky_bake(error)
    baker = addon.core.bake_worker.LatestOnlyBaker(bake, "test-bake")
    baker.submit({"size": 1})
    baker.wait(10)
    recipe, outcome = baker.take()
    assert recipe == {"size": 1} and outcome is error, "the exception is the outcome, for the caller to report"
    assert not baker.busy(), "the worker is free again"
    baker.submit({"size": 2})
    baker.wait(10)
    assert baker.take() == ({"size": 2}, 2)
    assert baked == [None, 2] and not baker.busy()


def test_a_recipe_submitted_while_a_bake_fails_is_baked_next(addon):
    started, release = threading.Event(), threading.Event()

    def bake(recipe, **keywords):
        if recipe["size"] == 1:
            started.set()
            release.wait(10)
            raise Panic("thread panicked")
        return recipe["size"]

    baker = addon.core.bake_worker.LatestOnlyBaker(bake, "test-bake")
    baker.submit({"size": 1})
    assert started.wait(10)
    baker.submit({"size": 2})  # pending while the first bake runs
    release.set()
    finished = []
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and not finished:
        taken = baker.take()
        if taken is not None and taken[0] == {"size": 2}:
            finished.append(taken)
        time.sleep(0.01)
    assert finished == [({"size": 2}, 2)], "the pending recipe was baked"


def test_long_work_that_panics_raises_the_panic_not_a_type_error(addon):
    def panics(job):
        raise Panic("thread panicked")

    work = addon.core.long_work.Work(panics)
    work.wait(10)
    assert work.done()
    with pytest.raises(Panic, match="thread panicked"):
        work.outcome()


def test_the_live_preview_shows_a_panic_and_bakes_the_next_change(addon, scene, monkeypatch):
    import preview_driver

    preview = addon.blender.preview
    real_bake = matcap_native.bake
    calls = []

    def bake(recipe, **keywords):
        calls.append(recipe)
        if len(calls) == 1:
            raise Panic("index out of bounds")
        return real_bake(recipe, **keywords)

    monkeypatch.setattr(matcap_native, "bake", bake)
    preview.refresh()
    scene.matcap_creator.material.shininess = 17.0
    preview_driver.run(preview, timeout_s=10)
    assert calls, "the preview baked"
    assert preview.error == "Panic: index out of bounds", "the panel says what went wrong"
    scene.matcap_creator.material.shininess = 18.0
    preview_driver.run(preview, timeout_s=10)
    assert len(calls) >= 2 and calls[-1]["material"]["shininess"] == 18.0
    assert preview.error == ""
