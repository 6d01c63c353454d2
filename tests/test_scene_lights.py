"""Use Scene Lights against Cycles: a white Diffuse BSDF sphere in a black world under each
kind of Blender light, rendered by Cycles through an orthographic camera, and the matcap that
Use Scene Lights makes of the same lights (kd = 1, white, no specular or ambient), compared at
every pixel of the disk. The conversion's pure parts are tested without Blender's renderer."""

import math
import os
import tempfile

import bpy
import numpy as np
import pytest
import workbench

SIZE = 96
MATCAP_SIZE = 512


def white_diffuse_sphere(scene) -> None:
    """workbench's sphere and orthographic camera, with a white Diffuse BSDF, in a black world,
    rendered by Cycles with direct light only (the sphere is convex: nothing else reaches it)."""
    workbench.add_sphere(scene)
    material = bpy.data.materials.new("white")
    material.use_nodes = True
    nodes = material.node_tree.nodes
    nodes.clear()
    diffuse = nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
    output = nodes.new("ShaderNodeOutputMaterial")
    material.node_tree.links.new(diffuse.outputs[0], output.inputs[0])
    scene.objects["sphere"].data.materials.append(material)
    world = bpy.data.worlds.new("black")
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.0
    scene.world = world
    scene.render.engine = "CYCLES"
    scene.cycles.samples = 32
    scene.cycles.use_denoising = False
    scene.cycles.max_bounces = 0
    scene.view_settings.view_transform = "Standard"


def cycles_render(scene) -> np.ndarray:
    scene.render.resolution_x = scene.render.resolution_y = SIZE
    scene.render.resolution_percentage = 100
    settings = scene.render.image_settings
    settings.file_format, settings.color_depth = "OPEN_EXR", "32"
    folder = tempfile.mkdtemp(prefix="mcc-cycles-")
    scene.render.filepath = os.path.join(folder, "render.exr")
    bpy.ops.render.render(write_still=True, scene=scene.name)
    image = bpy.data.images.load(scene.render.filepath)
    pixels = np.empty(SIZE * SIZE * 4, dtype=np.float32)
    image.pixels.foreach_get(pixels)
    bpy.data.images.remove(image)
    os.remove(scene.render.filepath)
    os.rmdir(folder)
    return pixels.reshape(SIZE, SIZE, 4)[::-1, :, :3]


def matcap_at(matcap: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """The matcap's colour at view normals, bilinear, by Workbench's lookup (the disk's limb at
    0.496 of the side from its centre; row 0 the top)."""
    size = matcap.shape[0]
    u = (0.496 * normals[..., 0] + 0.5) * size - 0.5
    v = (0.5 - 0.496 * normals[..., 1]) * size - 0.5
    x0, y0 = np.floor(u).astype(int), np.floor(v).astype(int)
    fx, fy = (u - x0)[..., None], (v - y0)[..., None]
    at = lambda y, x: matcap[np.clip(y, 0, size - 1), np.clip(x, 0, size - 1)]  # noqa: E731
    top = at(y0, x0) * (1 - fx) + at(y0, x0 + 1) * fx
    bottom = at(y0 + 1, x0) * (1 - fx) + at(y0 + 1, x0 + 1) * fx
    return top * (1 - fy) + bottom * fy


def baked_with_scene_lights(addon, scene) -> tuple[np.ndarray, str]:
    settings = addon.blender.bake_service.settings_of(scene)
    material = settings.material
    material.ka, material.kd, material.ks = 0.0, 1.0, 0.0
    material.diffuse = (1.0, 1.0, 1.0)
    settings.ambient_light = (0.0, 0.0, 0.0)
    settings.size, settings.sampling = MATCAP_SIZE, "ADAPTIVE"
    bpy.context.view_layer.objects.active = scene.objects["sphere"]
    bpy.context.view_layer.update()
    assert bpy.ops.matcap.use_scene_lights() == {"FINISHED"}
    return addon.blender.bake_service.bake_scene(scene).combined[..., :3]


def compare(addon, scene) -> float:
    """The largest |Δ| between Cycles' render and the matcap over the disk (inside 0.97 of the
    radius, where the pixel filter does not blend in the background), as a share of the peak."""
    rendered = cycles_render(scene)
    baked = baked_with_scene_lights(addon, scene)
    normals, on_sphere = workbench.sphere_normals(SIZE)
    inside = on_sphere & (np.hypot(normals[..., 0], normals[..., 1]) < 0.97)
    difference = np.abs(rendered - matcap_at(baked, normals))[inside]
    peak = rendered[inside].max()
    assert peak > 0.05, "the light reaches the sphere"
    return float(difference.max() / peak)


# Each case: the light, and the greatest |Δ| (share of the peak) it may leave.
CASES = {
    "sun": (dict(kind="SUN", name="Key", rotation=(math.radians(-35.0), math.radians(25.0), 0.0), energy=3.0), 0.05),
    "point": (dict(kind="POINT", name="Key", location=(2.0, 1.5, 3.0), energy=400.0, shadow_soft_size=0.0), 0.05),
    "spot, warm, exposed": (dict(kind="SPOT", name="Key", location=(-1.5, 2.0, 3.5), rotation=(math.radians(-30.0), math.radians(-20.0), 0.0),
                                 energy=300.0, shadow_soft_size=0.0, spot_size=math.radians(60.0), spot_blend=0.2,
                                 use_temperature=True, temperature=4000.0, exposure=1.0), 0.05),
    # Lights with a size, at twice their size or more from the sphere.
    "point with a radius": (dict(kind="POINT", name="Bulb", location=(0.0, -1.0, 4.0), energy=500.0, shadow_soft_size=0.5), 0.05),
    "area": (dict(kind="AREA", name="Softbox", location=(1.0, 1.0, 3.5), rotation=(math.radians(-15.0), math.radians(15.0), 0.0),
                  energy=600.0, size=1.0), 0.05),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_use_scene_lights_matches_cycles_on_a_white_diffuse_sphere(addon, scene, case):
    settings, tolerance = CASES[case]
    white_diffuse_sphere(scene)
    light = bpy.data.lights.new(settings["name"], settings["kind"])
    for key, value in settings.items():
        # (Temperature and exposure came with Blender 4.5: 4.2's spot is the plain one.)
        if key not in {"kind", "name", "location", "rotation"} and (hasattr(light, key) or bpy.app.version >= (4, 5)):
            setattr(light, key, value)
    obj = bpy.data.objects.new(settings["name"], light)
    obj.location = settings.get("location", (0.0, 0.0, 0.0))
    obj.rotation_euler = settings.get("rotation", (0.0, 0.0, 0.0))
    scene.collection.objects.link(obj)
    worst = compare(addon, scene)
    print(f"{case}: largest |Δ| {worst:.1%} of the peak")
    assert worst <= tolerance


# Which lights count, and from where they are seen.


def report_of(addon, context) -> tuple[set, list]:
    """Run Use Scene Lights' execute in `context` (a stand-in for the sidebar's): its result and
    its reports."""
    reports = []
    operator = type("Operator", (), {"report": lambda self, kind, text: reports.append((kind.pop(), text))})()
    result = addon.operators.scene_lights.MATCAP_OT_use_scene_lights.execute(operator, context)
    return result, reports


def sidebar_context(scene, view_matrix):
    """A 3D View's sidebar as operators see it: no region_data, the view's region_3d."""
    from types import SimpleNamespace

    return SimpleNamespace(scene=scene, view_layer=bpy.context.view_layer, active_object=None, region_data=None,
                           space_data=SimpleNamespace(region_3d=SimpleNamespace(view_matrix=view_matrix)),
                           evaluated_depsgraph_get=bpy.context.evaluated_depsgraph_get)


def test_use_scene_lights_and_from_world_see_the_scene_from_the_sidebars_3d_view(addon, scene):
    from mathutils import Matrix

    workbench.add_sphere(scene)  # with an active camera, which the 3D view wins over
    sun = bpy.data.objects.new("Key", bpy.data.lights.new("Key", "SUN"))
    scene.collection.objects.link(sun)  # shining down: towards the light is world +Z
    view = Matrix.Rotation(math.radians(90.0), 4, "X")  # the view looks along world +Y: world +Z is view −Y
    result, reports = report_of(addon, sidebar_context(scene, view))
    assert result == {"FINISHED"}, reports
    (light,) = addon.blender.bake_service.recipe_for_file(scene)["lights"]
    np.testing.assert_allclose(light["direction"], [0.0, -1.0, 0.0], atol=1e-6)
    # From World turns the HDRI by the same view: its rotation is the view's, inverted.
    operator = type("Operator", (), {"report": lambda self, kind, text: None, "source": "forest.exr"})()
    assert addon.operators.worlds.MATCAP_OT_from_world.execute(operator, sidebar_context(scene, view)) == {"FINISHED"}
    expected = addon.blender.worlds.environment_rotation(Matrix.Identity(3), view.to_3x3().transposed())
    assert tuple(scene.matcap_creator.environment_rotation) == pytest.approx(tuple(expected), abs=1e-6)
    # Without a 3D view, both take the active camera (looking down world −Z: the sun is view +Z).
    no_view = sidebar_context(scene, None)
    no_view.space_data = None
    result, reports = report_of(addon, no_view)
    (light,) = addon.blender.bake_service.recipe_for_file(scene)["lights"]
    np.testing.assert_allclose(light["direction"], [0.0, 0.0, 1.0], atol=1e-6)


def test_the_lights_that_count_are_those_the_scene_renders_and_the_rest_are_named(addon, scene):
    from mathutils import Matrix

    workbench.add_sphere(scene)
    hidden = bpy.data.collections.new("Hidden")
    excluded = bpy.data.collections.new("Excluded")
    for collection in (hidden, excluded):
        scene.collection.children.link(collection)
    hidden.hide_render = True
    bpy.context.view_layer.layer_collection.children["Excluded"].exclude = True
    lights = {}
    for name, kind, where in (("Key", "AREA", scene.collection), ("Fill", "SPOT", scene.collection),
                              ("Rim", "POINT", scene.collection), ("NoRender", "POINT", scene.collection),
                              ("InHidden", "SUN", hidden), ("InExcluded", "SUN", excluded)):
        lights[name] = bpy.data.objects.new(name, bpy.data.lights.new(name, kind))
        lights[name].location = (0.0, 0.0, 4.0)
        where.objects.link(lights[name])
    lights["Fill"].data.spot_size = math.radians(120.0)
    lights["NoRender"].hide_render = True
    lights["Rim"].hide_viewport = True  # hidden in the viewport, rendered all the same
    bpy.context.view_layer.update()
    result, reports = report_of(addon, sidebar_context(scene, Matrix.Identity(4)))
    assert result == {"FINISHED"}
    (kind, text), = reports
    assert kind == "INFO" and text.startswith("Using 3 scene light(s): ")
    for part in ("Area 'Key' as 4 points", "Spot 'Fill' as a point light (100% of its cone's light towards the sphere)",
                 "Point 'Rim'", "skipped ", "Point 'NoRender' (not rendered)", "Sun 'InHidden' (not rendered)",
                 "Sun 'InExcluded' (not rendered)"):
        assert part in text, text
    recipe = addon.blender.bake_service.recipe_for_file(scene)
    assert [light["type"] for light in recipe["lights"]] == ["point"] * 6
    assert all(light["falloff"] == "inverse_square" for light in recipe["lights"])


def test_a_light_inside_the_sphere_or_away_from_it_is_skipped_by_name(addon, scene):
    from mathutils import Matrix

    workbench.add_sphere(scene)
    inside = bpy.data.objects.new("Inside", bpy.data.lights.new("Inside", "POINT"))
    away = bpy.data.objects.new("Away", bpy.data.lights.new("Away", "SPOT"))
    away.location = (0.0, 0.0, 4.0)
    away.rotation_euler = (math.pi, 0.0, 0.0)  # pointing up, away from the sphere
    for obj in (inside, away):
        scene.collection.objects.link(obj)
    bpy.context.view_layer.update()
    result, reports = report_of(addon, sidebar_context(scene, Matrix.Identity(4)))
    assert result == {"CANCELLED"}
    assert reports == [("ERROR", "The scene renders no light that reaches the sphere; skipped Point 'Inside' "
                                 "(inside the sphere), Spot 'Away' (shines away from the sphere)")]


# The conversion, without Blender.


def light(addon, kind, **fields):
    matrix = fields.pop("matrix", np.eye(4))
    return addon.core.scene_lights.SceneLight(name="L", kind=kind, matrix=matrix, color=fields.pop("color", (1.0, 1.0, 1.0)),
                                         energy=fields.pop("energy", 1.0), **fields)


def test_light_units_follow_cycles_for_a_lambertian_sphere(addon):
    convert = addon.core.scene_lights.view_lights
    # A sun of strength S gives irradiance S: radiance S/π off a white diffuse surface.
    (sun,) = convert([light(addon, "SUN", energy=3.0)], np.eye(3), np.zeros(3), 1.0).lights
    assert sun["intensity"] == pytest.approx(3.0 / math.pi) and sun["direction"] == pytest.approx([0.0, 0.0, 1.0])
    # A point light of P W at distance d gives P/(4π d²); in the sphere's radii, at unit distance
    # P/(4π r²), over π.
    at = np.eye(4)
    at[:3, 3] = (0.0, 0.0, 6.0)
    (point,) = convert([light(addon, "POINT", energy=100.0, matrix=at)], np.eye(3), np.zeros(3), 2.0).lights
    assert point["position"] == pytest.approx([0.0, 0.0, 3.0]) and point["falloff"] == "inverse_square"
    assert point["intensity"] == pytest.approx(100.0 / (4.0 * math.pi * 4.0) / math.pi)
    # Exposure doubles per step; normalize off multiplies by the emitting area (4πr²).
    (brighter,) = convert([light(addon, "POINT", energy=100.0, matrix=at, exposure=2.0, normalize=False, radius=0.5)],
                          np.eye(3), np.zeros(3), 2.0).lights
    assert brighter["intensity"] == pytest.approx(point["intensity"] * 4.0 * math.pi * 0.25 * 4.0)
    # An area light's four points share its power, each emitting P/4 · cos θ / π per steradian.
    area = convert([light(addon, "AREA", energy=100.0, matrix=at, size=1.0)], np.eye(3), np.zeros(3), 2.0).lights
    assert len(area) == 4 and {tuple(np.round(p["position"], 6)) for p in area} == {
        (x, y, 3.0) for x in (-0.125, 0.125) for y in (-0.125, 0.125)}
    cos = 3.0 / math.sqrt(3.0 ** 2 + 2 * 0.125 ** 2)
    assert area[0]["intensity"] == pytest.approx(25.0 / math.pi * cos / (math.pi * 4.0))


def test_spot_cones_area_spreads_and_colour_temperature(addon):
    scene_lights = addon.core.scene_lights
    spot = light(addon, "SPOT", spot_size=math.radians(60.0), spot_blend=0.5)
    down = np.array([0.0, 0.0, -1.0])
    assert scene_lights.spot_cone(spot, down) == 1.0
    off = lambda degrees: np.array([math.sin(math.radians(degrees)), 0.0, -math.cos(math.radians(degrees))])  # noqa: E731
    assert scene_lights.spot_cone(spot, off(31.0)) == 0.0
    assert 0.0 < scene_lights.spot_cone(spot, off(25.0)) < 1.0, "the blend's smooth edge"
    assert scene_lights.spot_cone(light(addon, "SPOT", spot_size=math.radians(60.0)), off(29.0)) == 1.0, "no blend: a hard edge"
    # A spread of 180° is Lambert's cos θ; a narrower one keeps the power and puts it nearer the normal.
    assert scene_lights.spread_share(math.pi, 0.5) == pytest.approx(0.5)
    narrow = math.radians(90.0)
    angles = np.linspace(0.0, math.pi / 2, 20001)
    emitted = np.trapz([scene_lights.spread_share(narrow, math.cos(a)) * 2 * math.pi * math.sin(a) for a in angles], angles)
    assert emitted == pytest.approx(math.pi, rel=1e-3)
    assert scene_lights.spread_share(narrow, math.cos(math.radians(50.0))) == 0.0
    # Light temperature: luminance 1, warm below 6500 K and cool above.
    for kelvin in (2000.0, 6500.0, 12000.0):
        rgb = scene_lights.blackbody(kelvin)
        assert rgb @ [0.2126, 0.7152, 0.0722] == pytest.approx(1.0) and (rgb >= 0.0).all()
    assert scene_lights.blackbody(2000.0)[0] > 2.0 > scene_lights.blackbody(12000.0)[2]
    np.testing.assert_allclose(scene_lights.blackbody(6500.0), [1.04, 0.98, 1.03], atol=0.02)


def test_blenders_startup_scene_gives_a_matcap_that_does_not_clip(addon):
    # The startup file (this user folder has none of its own: the factory one): a cube, a
    # camera and a 1000 W point light. Before the conversion followed Cycles, 16 % of the
    # disk clipped white.
    bpy.ops.wm.read_homefile()
    scene = bpy.context.scene
    bpy.context.view_layer.objects.active = scene.objects["Cube"]
    assert bpy.ops.matcap.use_scene_lights() == {"FINISHED"}
    (light,) = addon.blender.bake_service.recipe_for_file(scene)["lights"]
    assert light["falloff"] == "inverse_square"
    combined = addon.blender.bake_service.bake_scene(scene).combined
    centres = (np.arange(combined.shape[0]) + 0.5) / combined.shape[0] - 0.5
    x, y = np.meshgrid(centres, centres)
    disk = combined[np.hypot(x, y) < 0.496 * 0.99]
    clipped = (disk >= 1.0).any(axis=-1).mean()
    print(f"startup scene: {clipped:.2%} of the disk clips, brightest {disk.max():.2f}")
    assert clipped < 0.01 and disk.max() > 0.3
