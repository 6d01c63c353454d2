"""Preview Render shows the recipe as it is now, through a temporary matcap: never the
installed matcap of an earlier Bake & Apply, never a new installed version, and no file left
in the system's temporary folder."""

import os
import tempfile

import bpy
import numpy as np
import pytest
import workbench

SIZE = 48


def matcap_lights() -> list[tuple[str, str]]:
    return sorted((light.name, light.path) for light in bpy.context.preferences.studio_lights if light.type == "MATCAP")


def pixels(image) -> np.ndarray:
    values = np.empty(len(image.pixels), dtype=np.float32)
    image.pixels.foreach_get(values)
    return values.reshape(image.size[1], image.size[0], image.channels)[..., :3]


def workbench_png(scene, matcap: str, folder) -> np.ndarray:
    """Workbench's render of `scene` with the installed `matcap`, as an 8-bit PNG holds it
    (display values, rows from the bottom, as Blender's Image holds them)."""
    shading = scene.display.shading
    shading.light = "MATCAP"
    shading.studio_light = matcap
    scene.render.engine = "BLENDER_WORKBENCH"
    scene.render.image_settings.file_format = "PNG"
    scene.render.filepath = os.path.join(folder, f"{matcap}.png")
    bpy.ops.render.render(write_still=True, scene=scene.name)
    image = bpy.data.images.load(scene.render.filepath)
    try:
        return pixels(image)
    finally:
        bpy.data.images.remove(image)


@pytest.fixture
def temporary_folder(tmp_path, monkeypatch):
    """The system's temporary folder as `tempfile` gives it, empty and this test's own."""
    folder = tmp_path / "temporary"
    folder.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(folder))
    return folder


@pytest.fixture
def sphere_scene(scene, addon):
    workbench.add_sphere(scene)
    scene.render.resolution_x = scene.render.resolution_y = SIZE
    scene.render.dither_intensity = 0.0
    scene.display.render_aa = "OFF"
    scene.view_settings.view_transform = "Standard"
    settings = addon.blender.bake_service.settings_of(scene)
    settings.name = "current"
    settings.size = 64
    return scene


def test_preview_render_shows_the_recipe_as_edited_since_bake_and_apply(sphere_scene, addon, user_matcaps,
                                                                       temporary_folder, tmp_path):
    scene = sphere_scene
    settings = scene.matcap_creator
    assert bpy.ops.matcap.bake_and_apply() == {"FINISHED"}
    installed = settings.installed_name
    settings.material.diffuse = (1.0, 0.1, 0.1)  # edited, not baked
    lights, files = matcap_lights(), sorted(os.listdir(user_matcaps))
    assert bpy.ops.matcap.preview_render() == {"FINISHED"}
    shown = pixels(bpy.data.images["current preview render"])
    # The user's matcap is as it was: no version installed, none removed.
    assert settings.installed_name == installed
    assert matcap_lights() == lights and sorted(os.listdir(user_matcaps)) == files
    assert os.listdir(temporary_folder) == [], "the render's folder is gone"
    # Against Workbench's renders of the matcap installed before the edit and of the edited
    # recipe, baked and installed now.
    references = tmp_path / "references"
    references.mkdir()
    before = workbench_png(scene, installed, references)
    assert bpy.ops.matcap.bake_and_apply() == {"FINISHED"}
    edited = workbench_png(scene, settings.installed_name, references)
    on_sphere = workbench.sphere_normals(SIZE)[1][::-1]
    assert np.abs(before - edited)[on_sphere].mean() > 0.1, "the edit shows in Workbench"
    assert np.abs(shown - edited)[on_sphere].max() <= 1.01 / 255


def test_a_failed_preview_render_leaves_no_temporary_matcap_or_folder(sphere_scene, temporary_folder, monkeypatch):
    scene = sphere_scene
    lights, engine = matcap_lights(), scene.render.engine

    class FailingRender:
        @staticmethod
        def render(**_arguments):
            raise RuntimeError("Error: the render failed")

    # bpy.ops finds a submodule by name; this one stands for Blender's render operators.
    monkeypatch.setattr(bpy.ops, "render", FailingRender, raising=False)
    with pytest.raises(RuntimeError, match="Preview Render failed: Error: the render failed"):
        bpy.ops.matcap.preview_render()
    assert os.listdir(temporary_folder) == []
    assert matcap_lights() == lights, "the temporary matcap is removed"
    assert scene.render.engine == engine and "current preview render" not in bpy.data.images


def test_preview_render_writes_its_png_whatever_the_output_and_puts_the_output_back(sphere_scene):
    scene = sphere_scene
    output = scene.render.image_settings
    # A multilayer EXR output (in 5.0 a media type of its own, which offers no PNG).
    if hasattr(output, "media_type"):
        output.media_type = "MULTI_LAYER_IMAGE"
    output.file_format = "OPEN_EXR_MULTILAYER"
    output.color_depth = "32"
    written = [p.identifier for p in output.bl_rna.properties if not p.is_readonly and p.type != "POINTER"]
    before = {name: getattr(output, name) for name in written}
    assert bpy.ops.matcap.preview_render() == {"FINISHED"}
    assert tuple(bpy.data.images["current preview render"].size) == (SIZE, SIZE)
    assert {name: getattr(output, name) for name in written} == before
