"""What the panels promise their users: tooltips on every setting, a painting panel that says
why painting is off, and a presets menu that tells alike names apart."""

import os
import types

import bpy


class Layout:
    """A stand-in UILayout that records each call, its sub-layouts' included, as
    (method, args, kwargs, result); the result is another recorder, so attributes set on an
    operator's properties are kept."""

    def __init__(self, calls):
        self._calls = calls

    def __getattr__(self, method):
        def call(*args, **kwargs):
            result = Layout(self._calls)
            self._calls.append((method, args, kwargs, result))
            return result
        return call


def drawn(draw, owner=None, **context):
    """The calls `draw(self, context)` makes, with `self.layout` recording them."""
    calls = []
    self = owner or types.SimpleNamespace()
    self.layout = Layout(calls)
    draw(self, types.SimpleNamespace(**context))
    return calls


def test_every_setting_has_a_description(addon):
    # Blender's own properties (rna_type, PropertyGroup's name) are not runtime ones.
    missing = [f"{cls.__name__}.{prop.identifier}" for cls in addon.blender.properties.classes for prop in cls.bl_rna.properties
               if prop.is_runtime and not prop.is_hidden and not prop.description.strip()]
    assert missing == []


def test_the_image_editor_panel_says_when_the_texture_is_not_painted(scene, addon):
    settings = scene.matcap_creator
    draw = bpy.types.MATCAP_PT_image_paint.draw
    calls = drawn(draw, scene=scene)
    labels = [(kw["text"], kw.get("icon")) for method, _, kw, _ in calls if method == "label"]
    assert labels == [(addon.core.paint_tool.NOT_PAINTED, "INFO")]
    assert [args for method, args, _, _ in calls if method == "prop_enum"] == [(settings, "texture_source", "PAINT")]
    assert "matcap.paint_tool" not in [args[0] for method, args, _, _ in calls if method == "operator"]
    settings.texture_source = "PAINT"
    calls = drawn(draw, scene=scene)
    assert "matcap.paint_tool" in [args[0] for method, args, _, _ in calls if method == "operator"]
    assert [method for method, *_ in calls if method in {"label", "prop_enum"}] == []


def test_the_presets_menu_tells_a_user_preset_from_a_shipped_one_of_the_same_name(addon, scene):
    folder = bpy.utils.user_resource("SCRIPTS", path=os.path.join("presets", addon.core.presets.SUBDIR), create=True)
    mine = os.path.join(folder, "clay.py")
    with open(mine, "w", encoding="utf-8") as f:
        f.write(addon.core.presets.preset_text("{}"))
    try:
        menu = types.SimpleNamespace(preset_operator=bpy.types.MATCAP_MT_presets.preset_operator)
        calls = drawn(bpy.types.MATCAP_MT_presets.draw, menu, scene=scene)
        paths = addon.blender.presets.preset_files()
        shown = addon.blender.presets.thumbnails(paths, scene.matcap_creator.preview_shape)
    finally:
        os.remove(mine)
    items = {kw["text"]: result.filepath for method, args, kw, result in calls if method == "operator"}
    assert items["Clay"] == os.path.join(addon.core.presets.SHIPPED, "clay.py")
    assert items["Clay (user)"] == mine
    assert {args[0] for method, args, _, _ in calls if method == "operator"} == {"matcap.apply_preset"}
    # Every preset in the menu's order, each under its own thumbnail.
    assert [result.filepath for method, _, _, result in calls if method == "operator"] == paths
    icons = [kw["icon_value"] for method, _, kw, _ in calls if method == "template_icon"]
    assert icons == [shown[path].icon_id for path in paths]


def test_the_two_rotations_say_which_space_they_turn_in(addon):
    settings = addon.blender.properties.MATCAP_PG_settings.bl_rna.properties
    sphere, world = settings["rotation"].description, settings["environment_rotation"].description
    assert "in view space" in sphere and "Z rolls the picture" in sphere
    assert "in world space" in world and "Z turns the HDRI about the vertical" in world
