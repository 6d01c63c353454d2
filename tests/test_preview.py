"""The live preview: debounced, baked off the main thread, latest recipe only."""

import threading

import bpy
import numpy as np
import preview_driver


def test_the_baker_skips_to_the_newest_recipe(addon):
    started = threading.Event()
    release = threading.Event()
    baked = []

    def slow_bake(recipe):
        baked.append(recipe["n"])
        if recipe["n"] == 0:
            started.set()
            release.wait(5)
        return recipe["n"]

    baker = addon.core.bake_worker.LatestOnlyBaker(slow_bake)
    baker.submit({"n": 0})
    assert started.wait(5)
    for n in range(1, 6):  # arrive while the first bake runs, as a dragged slider does
        baker.submit({"n": n})
    release.set()
    baker.wait()
    assert baked == [0, 5], "pending recipes are coalesced to the newest"
    assert baker.take() == ({"n": 5}, 5)
    assert baker.take() is None and not baker.busy()


def test_errors_come_back_as_values_not_exceptions(addon):
    def failing(recipe):
        raise ValueError("material.shininess: must be between 0 and 1000000 (got -1)")

    baker = addon.core.bake_worker.LatestOnlyBaker(failing)
    baker.submit({})
    baker.wait()
    _, outcome = baker.take()
    assert isinstance(outcome, ValueError)


def test_a_property_change_schedules_the_preview_and_the_timer_shows_the_bake(scene, addon):
    preview = addon.blender.preview
    preview_driver.unschedule(preview)
    scene.matcap_creator.material.shininess = 90.0
    assert bpy.app.timers.is_registered(preview.tick), "the change scheduled a refresh"
    preview_driver.run(preview)
    assert preview.error == ""
    shown = preview.pixels().reshape(preview.SIZE, preview.SIZE, 4)
    assert np.isfinite(shown).all() and shown[..., :3].max() > 0.5
    # The upper left (key light) is brighter than the lower right; rows start at the bottom.
    assert shown[-40, 40, :3].sum() > shown[40, -40, :3].sum()


def test_a_bad_value_shows_an_error_instead_of_a_preview(scene, addon):
    preview = addon.blender.preview
    addon.blender.bake_service.settings_of(scene).lights[0].direction = (0.0, 0.0, 0.0)
    preview_driver.run(preview)
    assert preview.error.startswith("lights[0].direction: must be non-zero")


def test_the_preview_gets_its_bake_from_the_bake_service_not_the_operators(addon):
    assert not hasattr(addon.blender.preview, "operators") and addon.blender.preview.bake_service is addon.blender.bake_service
    assert not hasattr(addon.blender.bake_service, "operators") and not hasattr(addon.blender.bake_service, "preview")


def test_the_preview_decodes_its_image_once_while_the_recipe_changes(scene, addon, monkeypatch):
    import preview_driver

    preview = addon.blender.preview
    settings = scene.matcap_creator
    settings.texture_source, settings.image = "IMAGE", bpy.data.images.new("tex", 32, 16)
    reads = []
    real = addon.blender.bake_service.texture_of
    monkeypatch.setattr(addon.blender.bake_service, "texture_of", lambda s: reads.append(1) or real(s))
    for shininess in (10.0, 20.0, 30.0):
        settings.material.shininess = shininess
        preview_driver.run(preview)
    assert len(reads) == 1 and preview.error == ""
    settings.image.colorspace_settings.name = "Non-Color"
    preview_driver.run(preview)
    assert len(reads) == 2, "a change in how the pixels read decodes them again"


def test_an_edited_image_too_large_to_hash_is_read_again_with_each_recipe(scene, addon, monkeypatch):
    import numpy as np
    import preview_driver

    preview = addon.blender.preview
    monkeypatch.setattr(addon.blender.changes, "HASHED_PIXELS", 16 * 8 - 1)
    settings = scene.matcap_creator
    image = bpy.data.images.new("big", 16, 8)
    settings.texture_source, settings.image = "IMAGE", image
    image.pixels.foreach_set(np.zeros(16 * 8 * 4, dtype=np.float32))
    reads = []
    real = addon.blender.bake_service.texture_of
    monkeypatch.setattr(addon.blender.bake_service, "texture_of", lambda s: reads.append(1) or real(s))
    for shininess in (10.0, 20.0):
        settings.material.shininess = shininess
        preview_driver.run(preview)
    assert image.is_dirty and len(reads) == 2, "strokes the timer cannot see still reach the preview"


def test_the_preview_shows_the_matcap_on_suzanne_or_the_active_object(scene, addon):
    scene.view_settings.view_transform = "Standard"  # the values below are sRGB-encoded
    preview = addon.blender.preview
    settings = addon.blender.bake_service.settings_of(scene)
    preview_driver.run(preview)
    sphere = preview.pixels().reshape(preview.SIZE, preview.SIZE, 4).copy()
    settings.preview_shape = "SUZANNE"
    preview_driver.run(preview)
    assert preview.error == ""
    suzanne = preview.pixels().reshape(preview.SIZE, preview.SIZE, 4)
    # The background (linear 0.05: about 0.25 shown) around a lit Suzanne, not the matcap's disk.
    assert abs(suzanne[2, 2, 0] - 0.2474) < 0.01 and suzanne[128, 128, :3].max() > 0.3
    assert not np.allclose(suzanne, sphere)
    # No active mesh object: the bare matcap again.
    settings.preview_shape = "ACTIVE"
    preview_driver.run(preview)
    assert np.allclose(preview.pixels().reshape(preview.SIZE, preview.SIZE, 4), sphere)
    bpy.ops.mesh.primitive_cube_add()
    preview.refresh()
    preview_driver.run(preview)
    cube = preview.pixels().reshape(preview.SIZE, preview.SIZE, 4)
    assert preview.error == "" and not np.allclose(cube, sphere) and not np.allclose(cube, suzanne)


def test_the_panel_says_when_preview_on_active_object_shows_the_bare_matcap(scene, addon):
    settings = addon.blender.bake_service.settings_of(scene)
    settings.preview_shape = "ACTIVE"
    labels = lambda: [kw.get("text") for method, _, kw, _ in drawn(addon)]  # noqa: E731
    assert "No active object: showing the bare matcap" in labels()
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(camera)
    bpy.context.view_layer.objects.active = camera
    assert "'Camera' is not a mesh: showing the bare matcap" in labels()
    bpy.ops.mesh.primitive_cube_add()
    assert not any("bare matcap" in (text or "") for text in labels())
    settings.preview_shape = "SPHERE"
    bpy.context.view_layer.objects.active = camera
    assert not any("bare matcap" in (text or "") for text in labels())


def drawn(addon) -> list:
    """The calls the main panel's draw makes (method, args, kwargs, result)."""
    from test_ui_expectations import drawn as calls_of

    return calls_of(addon.ui.panels.MATCAP_PT_main.draw, scene=bpy.context.scene, active_object=bpy.context.active_object)
