"""Every preview shows what Workbench's render shows under the scene's colour settings (view
transform, look, exposure, gamma, display device): the sidebar preview and the presets'
thumbnails as display values, Preview Render → Native as a float Image the Image Editor shows
as it shows renders. The reference is always Workbench's own render, saved through Blender's
colour management."""

import json
import os
import types

import bpy
import matcap_native
import numpy as np
import preview_driver
import pytest
import workbench

# Blender's own names, the same in 4.2, 4.5 and 5.0.
TRANSFORMS = ("Standard", "AgX", "Filmic")
# Mean |Δ| of display values (0 to 1) allowed against Workbench.
MEAN = 0.005
# Workbench's lookup of a unit sphere, orthographic: uv = 0.496·N.xy + 0.5. Framed by 1/0.496,
# each pixel of a render as large as the matcap looks up its own texel.
TEXEL_FRAME = 1.0 / 0.496


@pytest.fixture
def view_transform(addon):
    return addon.blender.view_transform


@pytest.fixture
def loaded():
    """Studio lights the test loads, removed after it."""
    names = []
    yield names
    for name in names:
        lights = bpy.context.preferences.studio_lights
        for light in [light for light in lights if light.type == "MATCAP" and light.name == name]:
            lights.remove(light)


def load_matcap(result, folder, name: str, loaded) -> str:
    path = os.path.join(folder, name)
    result.save(path, "exr2")
    assert bpy.context.preferences.studio_lights.load(path, "MATCAP") is not None
    loaded.append(name)
    return name


def colour_settings(scene, view: str, look="None", exposure=0.0, gamma=1.0) -> None:
    scene.view_settings.view_transform = view
    scene.view_settings.look = look
    scene.view_settings.exposure = exposure
    scene.view_settings.gamma = gamma


def read_png16(path: str) -> np.ndarray:
    """A 16-bit PNG's code values (0 to 1), RGB, row 0 = the top."""
    image = bpy.data.images.load(path)
    try:
        image.colorspace_settings.name = "Non-Color"
        values = np.empty(len(image.pixels), dtype=np.float32)
        image.pixels.foreach_get(values)
        return values.reshape(image.size[1], image.size[0], image.channels)[::-1, :, :3].copy()
    finally:
        bpy.data.images.remove(image)


def png16_output(scene) -> None:
    settings = scene.render.image_settings
    settings.file_format = "PNG"
    settings.color_depth = "16"
    settings.color_mode = "RGB"


def workbench_display(scene, matcap: str, size, folder, base=(1.0, 1.0, 1.0)) -> np.ndarray:
    """Workbench's render of `scene` through its camera with `matcap` (single colour `base`,
    AA and dither off) as the scene's colour settings show it: display values (height, width,
    3), row 0 = the top."""
    workbench.set_up_render(scene, matcap, size, base, transparent=False)
    png16_output(scene)
    scene.render.filepath = os.path.join(folder, "workbench.png")
    bpy.ops.render.render(write_still=True, scene=scene.name)
    return read_png16(scene.render.filepath)


def texel_sphere(scene) -> None:
    """The unit sphere seen orthographically so that each pixel looks up its own texel."""
    workbench.add_sphere(scene)
    scene.camera.data.ortho_scale = TEXEL_FRAME


def inside_the_rim(size: int) -> np.ndarray:
    """Pixels of the matcap's disk well inside its rim (0.496 of the side), where the
    sphere's silhouette is not."""
    centres = np.arange(size) + 0.5 - size / 2
    return np.hypot(centres[None, :], centres[:, None]) < 0.47 * size


def icon_rgb(icon, size: int) -> np.ndarray:
    """An icon's display values, RGB, row 0 = the top."""
    return np.array(icon.image_pixels_float[:], dtype=np.float32).reshape(size, size, 4)[::-1, :, :3]


def mean_difference(shown, reference, where) -> float:
    return float(np.abs(shown - reference)[where].mean())


def while_drawing(function):
    """`function()` run as Blender runs a panel's or a menu's draw, where no datablock may be
    written: an operator's poll runs under the same rule."""
    outcome = {}

    class Drawing(bpy.types.Operator):
        bl_idname = "matcap_test.while_drawing"
        bl_label = "While Drawing"

        @classmethod
        def poll(cls, context):
            try:
                outcome["value"] = function()
            except Exception as error:  # handed to the caller
                outcome["error"] = error
            return False

    bpy.utils.register_class(Drawing)
    try:
        bpy.ops.matcap_test.while_drawing.poll()
    finally:
        bpy.utils.unregister_class(Drawing)
    if "error" in outcome:
        raise outcome["error"]
    return outcome.get("value")


@pytest.mark.parametrize("view", TRANSFORMS)
def test_the_sidebar_preview_shows_the_matcap_as_workbench_renders_it(scene, addon, view, tmp_path, loaded):
    preview = addon.blender.preview
    texel_sphere(scene)
    colour_settings(scene, view)
    preview.refresh()
    preview_driver.run(preview)
    assert preview.error == ""
    shown = preview.pixels().reshape(preview.SIZE, preview.SIZE, 4)[::-1, :, :3]
    matcap = load_matcap(matcap_native.bake(preview.preview_recipe(scene)), tmp_path, f"sidebar_{view}.exr", loaded)
    reference = workbench_display(scene, matcap, (preview.SIZE, preview.SIZE), tmp_path)
    assert mean_difference(shown, reference, inside_the_rim(preview.SIZE)) <= MEAN


@pytest.mark.parametrize("view", TRANSFORMS)
def test_preset_thumbnails_show_their_matcap_as_workbench_renders_it(scene, addon, view, tmp_path, loaded):
    presets, size = addon.blender.presets, addon.blender.presets.THUMBNAIL_SIZE
    texel_sphere(scene)
    colour_settings(scene, view)
    clay = os.path.join(presets.SHIPPED, "clay.py")
    (icon,) = presets.thumbnails([clay], "SPHERE").values()
    recipe = matcap_native.normalize_recipe(presets.read_preset(clay))
    result = matcap_native.bake({**json.loads(recipe), "size": size, "samples": addon.blender.preview.SAMPLES})
    reference = workbench_display(scene, load_matcap(result, tmp_path, f"clay_{view}.exr", loaded), (size, size), tmp_path)
    assert mean_difference(icon_rgb(icon, size), reference, inside_the_rim(size)) <= MEAN


@pytest.mark.parametrize("view", TRANSFORMS)
def test_native_preview_render_shows_in_the_image_editor_as_workbench_renders(scene, addon, view, tmp_path, loaded):
    side, base = 64, (0.8, 0.8, 0.8)
    size = (side, side)
    workbench.add_sphere(scene)
    settings = addon.blender.bake_service.settings_of(scene)
    settings.name, settings.size = "native", 128
    colour_settings(scene, view)
    scene.render.resolution_x, scene.render.resolution_y = size
    scene.display.shading.color_type, scene.display.shading.single_color = "SINGLE", base
    assert bpy.ops.matcap.preview_render(native=True) == {"FINISHED"}
    image = bpy.data.images["native preview render"]
    # The Image Editor shows an Image through the scene's colour settings, as it shows renders,
    # when it is marked View as Render and is not a generated one (Blender ignores the mark
    # there); the float pixels stay scene-linear light.
    assert image.use_view_as_render and image.source != "GENERATED" and image.is_float
    png16_output(scene)
    scene.render.dither_intensity = 0.0
    image.save_render(str(tmp_path / "seen.png"), scene=scene)
    seen = read_png16(str(tmp_path / "seen.png"))
    matcap = load_matcap(addon.blender.bake_service.bake_scene(scene), tmp_path, f"native_{view}.exr", loaded)
    reference = workbench_display(scene, matcap, size, tmp_path, base)
    # The sphere, its silhouette's pixels left out (a pixel centre there may fall on either side).
    normals = workbench.sphere_normals(side)[0]
    on_sphere = normals[..., 2] > 0.25
    assert mean_difference(seen, reference, on_sphere) <= MEAN


def test_the_sidebar_preview_follows_a_change_of_the_colour_settings(scene, addon, view_transform, tmp_path, loaded):
    preview = addon.blender.preview
    texel_sphere(scene)
    colour_settings(scene, "Standard")
    preview.refresh()
    preview_driver.run(preview)
    standard = preview.pixels().copy()
    colour_settings(scene, "AgX", look="AgX - Punchy", exposure=0.7, gamma=1.2)
    scene.display_settings.display_device = "Display P3"
    # Blender cannot make the new settings' table while it draws (nothing is left of the try)...
    scenes, images = len(bpy.data.scenes), len(bpy.data.images)
    with pytest.raises(AttributeError, match="Writing to ID classes in this context is not allowed"):
        while_drawing(lambda: view_transform.table(scene))
    assert (len(bpy.data.scenes), len(bpy.data.images)) == (scenes, images)
    # ...so the panel, drawn after any change of colour settings, has a timer show the icon.
    while_drawing(preview.icon_id)
    assert bpy.app.timers.is_registered(preview.redisplay)
    bpy.app.timers.unregister(preview.redisplay)
    preview.redisplay()
    assert preview.error == ""
    shown = preview.pixels().reshape(preview.SIZE, preview.SIZE, 4)[::-1, :, :3]
    assert not np.allclose(preview.pixels(), standard)
    matcap = load_matcap(matcap_native.bake(preview.preview_recipe(scene)), tmp_path, "punchy.exr", loaded)
    reference = workbench_display(scene, matcap, (preview.SIZE, preview.SIZE), tmp_path)
    assert mean_difference(shown, reference, inside_the_rim(preview.SIZE)) <= MEAN
    # Shown, the settings ask for nothing more until they change again.
    while_drawing(preview.icon_id)
    assert not bpy.app.timers.is_registered(preview.redisplay)


def test_thumbnails_are_drawn_again_when_the_colour_settings_change(scene, addon, view_transform, monkeypatch):
    presets = addon.blender.presets
    clay = os.path.join(presets.SHIPPED, "clay.py")
    colour_settings(scene, "Standard")
    standard = icon_rgb(presets.thumbnails([clay], "SPHERE")[clay], presets.THUMBNAIL_SIZE).copy()
    bakes = []
    real_bake = matcap_native.bake
    monkeypatch.setattr(matcap_native, "bake", lambda *a, **k: bakes.append(1) or real_bake(*a, **k))
    presets.thumbnails([clay], "SPHERE")
    assert bakes == [], "nothing changed"
    colour_settings(scene, "Filmic")
    filmic = icon_rgb(presets.thumbnails([clay], "SPHERE")[clay], presets.THUMBNAIL_SIZE).copy()
    assert bakes == [1] and np.abs(filmic - standard).mean() > 0.02
    # The menu, drawn as Blender draws it, takes a table made before (by the sidebar preview).
    colour_settings(scene, "Standard")
    table = view_transform.cached(scene)
    drawn = while_drawing(lambda: presets.thumbnails([clay], "SPHERE", table))
    assert bakes == [1, 1]
    np.testing.assert_array_equal(icon_rgb(drawn[clay], presets.THUMBNAIL_SIZE), standard)


class Layout:
    """A stand-in UILayout that records the calls made on it and on the layouts it gives."""

    def __init__(self, calls: list):
        self._calls = calls

    def __getattr__(self, method):
        def call(*args, **kwargs):
            self._calls.append((method, kwargs))
            return Layout(self._calls)
        return call


def test_the_presets_menu_drawn_by_blender_shows_thumbnails_once_the_panel_made_the_table(scene, addon,
                                                                                          monkeypatch):
    presets = addon.blender.presets
    # Settings no table has been made for.
    colour_settings(scene, "Filmic", exposure=0.25)
    calls = []
    menu = types.SimpleNamespace(layout=Layout(calls), preset_operator=bpy.types.MATCAP_MT_presets.preset_operator)

    def draw_menu() -> int:
        """The menu drawn as Blender draws it; the thumbnails it shows."""
        calls.clear()
        while_drawing(lambda: bpy.types.MATCAP_MT_presets.draw(menu, types.SimpleNamespace(scene=scene)))
        return len([method for method, _ in calls if method == "template_icon"])

    # (Background Blender gives every icon the id 0: what was drawn is seen by the bakes.)
    bakes = []
    real_bake = matcap_native.bake
    monkeypatch.setattr(matcap_native, "bake", lambda *a, **k: bakes.append(1) or real_bake(*a, **k))
    paths = presets.preset_files()
    assert draw_menu() == len(paths) and bakes == [], "every preset, no thumbnail yet, and no error"
    # The sidebar's panel, drawn too, has a timer make the table; the menu then draws with it.
    while_drawing(addon.blender.preview.icon_id)
    bpy.app.timers.unregister(addon.blender.preview.redisplay)
    addon.blender.preview.redisplay()
    assert draw_menu() == len(paths) and len(bakes) == len(paths)
    clay = os.path.join(presets.SHIPPED, "clay.py")
    drawn = icon_rgb(presets.thumbnails([clay], "SPHERE")[clay], presets.THUMBNAIL_SIZE)
    assert len(bakes) == len(paths), "the thumbnails drawn were those of these settings"
    assert drawn.max() > 0.1


def test_making_a_table_touches_neither_the_scene_nor_its_output_settings(scene, view_transform):
    output = scene.render.image_settings
    # An output the table's 16-bit PNG is not (in 5.0 of another media type).
    if hasattr(output, "media_type"):
        output.media_type = "MULTI_LAYER_IMAGE"
    output.file_format = "OPEN_EXR_MULTILAYER"
    output.color_depth, output.exr_codec = "32", "PIZ"
    colour_settings(scene, "Filmic", exposure=-1.25, gamma=0.9)

    def state():
        written = [(struct, p.identifier) for struct in (output, scene.view_settings, scene.display_settings)
                   for p in struct.bl_rna.properties if not p.is_readonly and p.type != "POINTER"]
        return ({(struct.bl_rna.identifier, name): getattr(struct, name) for struct, name in written},
                sorted(s.name for s in bpy.data.scenes), sorted(i.name for i in bpy.data.images))

    before = state()
    table = view_transform.table(scene)
    assert state() == before
    # Made for the scene's settings, once; then found.
    assert table.settings == view_transform.settings(scene) and view_transform.cached(scene) is table
