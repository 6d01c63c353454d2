"""The list operators (lights, painted shapes) and the sidebar's registration."""

import types

import bpy


def light_intensities(scene):
    return [round(light.intensity, 3) for light in scene.matcap_creator.lights]


def test_light_list_add_duplicate_move_remove(scene):
    edit = bpy.ops.matcap.list_edit
    assert edit(list="LIGHTS", action="ADD") == {"FINISHED"}
    settings = scene.matcap_creator
    assert len(settings.lights) == 3, "the two default lights, then the new one"
    assert settings.active_light == 2
    settings.lights[2].intensity = 5.0
    edit(list="LIGHTS", action="DUPLICATE")
    assert light_intensities(scene) == [1.0, 0.3, 5.0, 5.0] and settings.active_light == 3
    settings.lights[3].intensity = 7.0
    edit(list="LIGHTS", action="UP")
    assert light_intensities(scene) == [1.0, 0.3, 7.0, 5.0] and settings.active_light == 2
    edit(list="LIGHTS", action="DOWN")
    edit(list="LIGHTS", action="DOWN")  # already last: nothing moves
    assert light_intensities(scene) == [1.0, 0.3, 5.0, 7.0]
    edit(list="LIGHTS", action="REMOVE")
    assert light_intensities(scene) == [1.0, 0.3, 5.0] and settings.active_light == 2


def test_shape_list_and_duplicates_copy_every_field(scene):
    edit = bpy.ops.matcap.list_edit
    painting = scene.matcap_creator.painting
    edit(list="SHAPES", action="ADD")
    shape = painting.shapes[0]
    shape.type, shape.radius, shape.color, shape.softness = "SPHERE_CIRCLE", 12.0, (1.0, 0.0, 0.5), 0.25
    edit(list="SHAPES", action="DUPLICATE")
    copy = painting.shapes[1]
    assert (copy.type, copy.radius, tuple(copy.color), copy.softness) == ("SPHERE_CIRCLE", 12.0, (1.0, 0.0, 0.5), 0.25)
    edit(list="SHAPES", action="REMOVE")
    edit(list="SHAPES", action="REMOVE")
    assert len(painting.shapes) == 0
    assert edit(list="SHAPES", action="REMOVE") == {"CANCELLED"}, "nothing left to remove"


def test_the_sidebar_is_registered():
    for name in ("MATCAP_PT_main", "MATCAP_PT_texture", "MATCAP_PT_material", "MATCAP_PT_lights", "MATCAP_PT_sphere_output"):
        panel = getattr(bpy.types, name)
        assert (panel.bl_space_type, panel.bl_region_type, panel.bl_category) == ("VIEW_3D", "UI", "MatCap")


def test_clear_all_empties_either_list_and_undo_brings_it_back(scene, addon):
    edit = bpy.ops.matcap.list_edit
    settings = addon.blender.bake_service.settings_of(scene)
    for _ in range(5):
        edit(list="SHAPES", action="ADD")
    bpy.ops.ed.undo_push(message="five shapes")
    assert edit(list="SHAPES", action="CLEAR") == {"FINISHED"}
    assert len(settings.painting.shapes) == 0
    bpy.ops.ed.undo_push(message="cleared")
    assert bpy.ops.ed.undo() == {"FINISHED"}
    assert len(bpy.context.scene.matcap_creator.painting.shapes) == 5
    settings = bpy.context.scene.matcap_creator
    assert edit(list="LIGHTS", action="CLEAR") == {"FINISHED"}
    assert len(settings.lights) == 0 and addon.blender.bake_service.recipe_for_file(bpy.context.scene)["lights"] == []
    assert len(addon.blender.bake_service.settings_of(bpy.context.scene).lights) == 0, "the default lights do not come back"
    assert edit(list="LIGHTS", action="CLEAR") == {"CANCELLED"}, "an empty list: nothing to clear"


def test_clear_all_asks_first_only_for_more_than_a_few(scene, addon):
    asked = []
    manager = types.SimpleNamespace(invoke_confirm=lambda op, event, **kw: asked.append(kw) or {"RUNNING_MODAL"})
    context = types.SimpleNamespace(scene=scene, window_manager=manager)
    settings = addon.blender.bake_service.settings_of(scene)
    cleared = []
    operator = types.SimpleNamespace(
        list="SHAPES", action="CLEAR", execute=lambda context: cleared.append(True) or {"FINISHED"},
        _owner=lambda context: addon.operators.lists.MATCAP_OT_list_edit._owner(operator, context),
    )
    for _ in range(addon.operators.lists.CONFIRM_CLEAR_OVER):
        settings.painting.shapes.add()
    assert addon.operators.lists.MATCAP_OT_list_edit.invoke(operator, context, None) == {"FINISHED"} and cleared
    settings.painting.shapes.add()
    assert addon.operators.lists.MATCAP_OT_list_edit.invoke(operator, context, None) == {"RUNNING_MODAL"}
    assert asked == [{"message": f"Remove all {addon.operators.lists.CONFIRM_CLEAR_OVER + 1} shapes?"}]
    assert len(settings.painting.shapes) == addon.operators.lists.CONFIRM_CLEAR_OVER + 1, "asking removed nothing"
