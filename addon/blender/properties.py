"""The scene's matcap recipe as PropertyGroups: saved with the .blend and undoable.
`recipe_convert` turns them into the native recipe and back; defaults come from the native
default recipe, so an untouched scene bakes what `{}` bakes."""

import json
import math

import bpy
import matcap_native
from bpy.props import (
    BoolProperty,
    CollectionProperty,
    EnumProperty,
    FloatProperty,
    FloatVectorProperty,
    IntProperty,
    PointerProperty,
    StringProperty,
)

from ..core import files
from . import changes

DEFAULT = json.loads(matcap_native.default_recipe())
_M = DEFAULT["material"]
LEVEL = 1.0e4  # the recipe's upper bound for colours, coefficients and intensities
SAMPLING = [
    ("ADAPTIVE", "Adaptive", "As many sub-samples as each pixel needs: 2×2 where colour is smooth, 4×4 or "
     "8×8 at texture edges, highlight cores and terminators, 12×12 at the textured rim"),
    ("FIXED", "Fixed", "The same k×k sub-samples in every pixel"),
]
DEFAULT_SAMPLING = "ADAPTIVE" if DEFAULT["samples"] == "adaptive" else "FIXED"
# The sub-samples per axis of Fixed sampling until the user picks another count.
FIXED_SAMPLES = 4


# Settings that are not part of the recipe, so changing them need not bake again.
_NOT_RECIPE = {
    "name", "initialized", "version", "installed_name", "preset", "active_light", "active_shape", "format",
    "tool_mode", "tool_color", "tool_edge_color", "tool_point_size", "tool_softness", "preview_shape",
}


def notifies_changes(cls):
    """Class decorator: every recipe property of `cls` tells the followers of changes (the
    live preview, the live viewport; addon/blender/changes.py) when it changes (nested groups have
    their own; the operators that edit collections tell them)."""
    for name, prop in list(cls.__annotations__.items()):
        nested = prop.function is CollectionProperty or (
            prop.function is PointerProperty and issubclass(prop.keywords["type"], bpy.types.PropertyGroup))
        if name in _NOT_RECIPE or nested:
            continue
        cls.__annotations__[name] = prop.function(**{**prop.keywords, "update": changes.on_update})
    return cls


def colour(name, default, description):
    return FloatVectorProperty(name=name, description=description, subtype="COLOR", size=3,
                               min=0.0, max=LEVEL, soft_max=1.0, default=default)


# Blender 4.5 and later warn of a '//' (next to the .blend) path set in a path field that does
# not declare it takes them; 4.2 to 4.4 have neither the option nor the warning. The operators
# resolve such paths with `bpy.path.abspath`.
_RELATIVE_PATHS = {"options": {"PATH_SUPPORTS_BLEND_RELATIVE"}} if bpy.app.version >= (4, 5, 0) else {}


def file_path(name, description, subtype="FILE_PATH"):
    """A file (or, with subtype DIR_PATH, folder) path field that takes '//' paths."""
    return StringProperty(name=name, description=description, subtype=subtype, **_RELATIVE_PATHS)


def canvas_point(name, description, default):
    # COORDINATES: a generic vector, labelled X and Y, without a unit (TRANSLATION would show
    # scene lengths, metres, for what are canvas pixels).
    return FloatVectorProperty(name=name, description=description, subtype="COORDINATES", size=2,
                               default=default, min=-1e6, max=1e6)


@notifies_changes
class MATCAP_PG_light(bpy.types.PropertyGroup):
    type: EnumProperty(name="Type", description="How the light reaches the sphere", items=[
        ("DIRECTIONAL", "Directional", "Light from a direction, as from far away"),
        ("POINT", "Point", "Light from a point in view space (the sphere has radius 1)"),
    ], default="DIRECTIONAL")
    direction: FloatVectorProperty(name="Direction", description="View-space direction towards the light",
                                   subtype="DIRECTION", size=3, default=(-0.55, 0.65, 0.55))
    position: FloatVectorProperty(name="Position", description="View-space position",
                                  subtype="XYZ", size=3, default=(0.0, 0.0, 3.0), min=-1e6, max=1e6)
    falloff: EnumProperty(name="Falloff", description="How a point light's light fades with distance", items=[
        ("NONE", "None", "The same light at any distance: Intensity multiplies the colour"),
        ("INVERSE_SQUARE", "Inverse Square",
         "Fades with the square of the distance, as a real light: Intensity is the light at distance 1 (the sphere's radius)"),
    ], default="NONE")
    color: colour("Color", (1.0, 1.0, 1.0), "Colour of the light")
    intensity: FloatProperty(name="Intensity", description="Multiplier of the light's colour",
                             min=0.0, max=LEVEL, soft_max=10.0, default=1.0)


@notifies_changes
class MATCAP_PG_material(bpy.types.PropertyGroup):
    ka: FloatProperty(name="Ambient", description="Ambient coefficient", min=0.0, max=LEVEL, soft_max=1.0, default=_M["ka"])
    kd: FloatProperty(name="Diffuse", description="Diffuse coefficient", min=0.0, max=LEVEL, soft_max=1.0, default=_M["kd"])
    ks: FloatProperty(name="Specular", description="Specular coefficient", min=0.0, max=LEVEL, soft_max=1.0, default=_M["ks"])
    shininess: FloatProperty(name="Shininess", description="Specular exponent: higher makes a smaller, sharper highlight",
                             min=0.0, max=1e6, soft_max=500.0, default=_M["shininess"])
    ambient: colour("Ambient Color", _M["ambient"], "Colour of the material under the ambient light")
    diffuse: colour("Diffuse Color", _M["diffuse"], "Colour of the material under the lights")
    specular: colour("Specular Color", _M["specular"], "Colour of the highlights (the texture never tints them)")


@notifies_changes
class MATCAP_PG_shape(bpy.types.PropertyGroup):
    type: EnumProperty(name="Type", description="Kind of shape", items=[
        ("POINT", "Point", "A round or square dot"),
        ("TRIANGLE", "Triangle", "A triangle with interpolated vertex colours"),
        ("CIRCLE", "Circle", "A disc fading from centre colour to edge colour"),
        ("SPHERE_CIRCLE", "Sphere Circle", "A circle on the sphere itself: round even at the poles"),
    ], default="CIRCLE")
    position: canvas_point("Position", "Canvas pixels from the top-left (circle centre, point, first vertex)", (512.0, 256.0))
    point_b: canvas_point("Vertex B", "Second vertex, in canvas pixels from the top-left", (600.0, 300.0))
    point_c: canvas_point("Vertex C", "Third vertex, in canvas pixels from the top-left", (450.0, 320.0))
    color: colour("Color", (1.0, 1.0, 1.0), "Colour of the shape (a circle's centre, the first vertex)")
    color_b: colour("Color B", (1.0, 1.0, 1.0), "Colour at vertex B")
    color_c: colour("Color C", (1.0, 1.0, 1.0), "Colour at vertex C")
    use_edge_color: BoolProperty(name="Edge Color", description="Fade to another colour at the edge", default=False)
    edge_color: colour("Edge Color", (0.0, 0.0, 0.0), "Colour at the circle's edge")
    size: FloatProperty(name="Size", description="Diameter of a round point, side of a square one, in canvas pixels",
                        min=0.0, max=1e6, soft_max=100.0, default=8.0)
    round: BoolProperty(name="Round", description="A round point (off: a square)", default=True)
    radius: FloatProperty(name="Radius", description="Radius in canvas pixels", min=0.0, max=1e6, soft_max=512.0, default=40.0)
    softness: FloatProperty(name="Softness", description="Fade towards the edge: 0 is a crisp edge, 1 fades over the whole radius",
                            min=0.0, max=1.0, default=0.0, subtype="FACTOR")
    opacity: FloatProperty(name="Opacity", description="How much the shape covers the ones below",
                           min=0.0, max=1.0, default=1.0, subtype="FACTOR")
    # Angles are stored in radians and shown in degrees (subtype ANGLE); the recipe holds degrees.
    longitude: FloatProperty(name="Longitude", description="Centre east of the texture's centre column", subtype="ANGLE",
                             min=math.radians(-1e6), max=math.radians(1e6), soft_min=-math.pi, soft_max=math.pi, default=0.0)
    latitude: FloatProperty(name="Latitude", description="Centre north of the equator", subtype="ANGLE",
                            min=-math.pi / 2, max=math.pi / 2, default=0.0)
    angular_radius: FloatProperty(name="Angular Radius", description="Radius on the sphere: the angle from the centre to the edge",
                                  subtype="ANGLE", min=0.0, max=math.pi, default=math.radians(10.0))


@notifies_changes
class MATCAP_PG_painting(bpy.types.PropertyGroup):
    width: IntProperty(name="Width", description="Canvas width in pixels (longitude across)", min=1, max=8192, default=1024)
    height: IntProperty(name="Height", description="Canvas height in pixels (north pole at the top)", min=1, max=8192, default=512)
    background: colour("Background", (0.5, 0.5, 0.5), "Canvas colour under every shape")
    interpolation: EnumProperty(name="Interpolation", description="Where colours blend and composite", items=[
        ("SRGB", "sRGB", "Blend colours as a 2D paint program does"),
        ("LINEAR", "Linear", "Blend colours in linear light"),
    ], default="SRGB")
    use_image: BoolProperty(name="Image Background", description="Start from an image file instead of the background colour",
                            default=False)
    image_path: file_path("Image", "Image file resampled to the canvas as the background")
    shapes: CollectionProperty(type=MATCAP_PG_shape, name="Shapes", description="Painted in order, each over the ones before")
    active_shape: IntProperty(name="Active Shape", description="The shape being edited", default=0)
    # The interactive tool's brush (not part of the recipe).
    tool_mode: EnumProperty(name="Click Adds", description="What a click of Paint Shapes adds (a drag adds a circle)", items=[
        ("POINT", "Points", "Each click adds a point"),
        ("TRIANGLE", "Triangles", "Every three clicks add a triangle"),
    ], default="POINT")
    tool_color: colour("Brush Color", (1.0, 1.0, 1.0), "Colour of the shapes Paint Shapes adds")
    tool_edge_color: colour("Brush Edge Color", (0.0, 0.0, 0.0), "Edge colour of circles made by dragging")
    tool_point_size: FloatProperty(name="Point Size", description="Size of the points Paint Shapes adds, in canvas pixels",
                                   min=0.0, max=1e6, soft_max=100.0, default=8.0)
    tool_softness: FloatProperty(name="Circle Softness", description="Softness of the circles made by dragging",
                                 min=0.0, max=1.0, default=0.0, subtype="FACTOR")


class MATCAP_PG_owner(bpy.types.PropertyGroup):
    """Which installed matcaps are this scene's to replace and remove (addon/core/naming.py)."""

    id: StringProperty(name="Owner", description="The owner id in this scene's matcap file names", options={"HIDDEN"})
    file: StringProperty(name="Owner File", description="The .blend the id was issued for ('' before the first save)",
                         options={"HIDDEN"})
    session: StringProperty(name="Owner Session", description="The Blender session that issued an unsaved file's id",
                            options={"HIDDEN"})
    saved_names: StringProperty(name="Saved Names", description="Matcaps the file pointed at when last saved (JSON list)",
                                options={"HIDDEN"})
    lineages: StringProperty(name="Former Owners",
                             description="The owner id of each of the scene's other matcaps, by name (JSON object)",
                             options={"HIDDEN"})


def _bundled_worlds(_self, _context, _edit_text) -> list[str]:
    """The World HDRI field's menu: Blender's bundled world HDRIs (the field takes no other)."""
    return matcap_native.world_names()


@notifies_changes
class MATCAP_PG_settings(bpy.types.PropertyGroup):
    name: StringProperty(name="Name", description="Name of the matcap; each bake installs a new version of it", default="matcap")
    initialized: BoolProperty(default=False, options={"HIDDEN"})
    version: IntProperty(name="Settings Version", description="Which add-on version's units the settings are in "
                         "(recipe_convert.SETTINGS_VERSION)", default=0, options={"HIDDEN"})
    size: IntProperty(name="Size", description="Side of the baked matcap in pixels", min=1, max=8192, soft_max=2048, default=DEFAULT["size"])
    sampling: EnumProperty(name="Sampling", description="How many sub-samples each pixel gets", items=SAMPLING,
                           default=DEFAULT_SAMPLING)
    samples: IntProperty(name="Samples", description="Sub-samples per axis and pixel, with Fixed sampling", min=1, max=16,
                         default=FIXED_SAMPLES)
    rotation: FloatVectorProperty(name="Rotation", description="Rotation of the textured sphere in view space (Blender's XYZ Euler order): X tilts it towards you, Y turns it left and right, Z rolls the picture",
                                  subtype="EULER", size=3, default=(0.0, 0.0, 0.0))
    flip: BoolProperty(name="Flip", description="Mirror left and right, as Blender's matcap flip does", default=False)
    texture_source: EnumProperty(name="Texture", description="Where the sphere's texture comes from", items=[
        ("NONE", "None", "No texture"),
        ("IMAGE", "Image", "An Image datablock wrapped on the sphere, as Blender holds it (unsaved painting included)"),
        ("FILE", "File", "An image file wrapped on the sphere"),
        ("PAINT", "Painted", "A texture painted from shapes"),
    ], default="NONE")
    image: PointerProperty(name="Image", type=bpy.types.Image, description="Equirectangular texture: longitude across, north pole at the top")
    image_path: file_path("Image File", "Equirectangular image file: longitude across, north pole at the top")
    painting: PointerProperty(type=MATCAP_PG_painting, name="Painting", description="The texture painted from shapes")
    material: PointerProperty(type=MATCAP_PG_material, name="Material", description="The sphere's material")
    environment_source: EnumProperty(name="Environment", description="An HDRI that lights the sphere besides the lights", items=[
        ("NONE", "None", "No image-based light"),
        ("WORLD", "Blender World", "One of Blender's bundled studio-light world HDRIs, by name: works on any install"),
        ("FILE", "File", "An equirectangular HDRI file (EXR, HDR: linear; PNG, JPEG: sRGB)"),
    ], default="NONE")
    environment_world: StringProperty(name="World HDRI", description="File name of one of Blender's bundled world HDRIs",
                                      default="forest.exr", search=_bundled_worlds, search_options={"SORT"})
    environment_image: file_path("HDRI File", "Equirectangular HDRI: longitude across, +Z at the top, +X in the middle")
    environment_strength: FloatProperty(name="Strength", description="Scales the HDRI's light", min=0.0, max=1e4,
                                        soft_max=10.0, default=1.0)
    environment_rotation: FloatVectorProperty(name="World Rotation", subtype="EULER", size=3, default=(0.0, 0.0, 0.0),
                                              description="Rotation of the world around the sphere in world space (Blender's XYZ Euler order): Z turns the HDRI about the vertical, as a Mapping node's Z does")
    ambient_light: colour("Ambient Light", DEFAULT["ambient_light"], "Light reaching every point from every direction")
    lights: CollectionProperty(type=MATCAP_PG_light, name="Lights", description="The lights, in view space")
    active_light: IntProperty(name="Active Light", description="The light being edited", default=0)
    installed_name: StringProperty(name="Installed", description="Studio light of the latest bake", default="")
    preset: StringProperty(name="Preset", description="File of the preset last chosen or added in this scene: the "
                           "Presets menu's title, and what its − button removes", default="", options={"HIDDEN"})
    owner: PointerProperty(type=MATCAP_PG_owner, name="Owner",
                           description="Which installed matcaps are this scene's to replace and remove")
    format: EnumProperty(name="Format", description="File format of Export (Bake & Apply always installs a two-pass EXR)",
                         items=[f[:3] for f in files.FORMATS], default="exr2")
    preview_shape: EnumProperty(name="Preview On", description="What the sidebar's preview shows the matcap on", items=[
        ("SPHERE", "Sphere", "The matcap itself"),
        ("SUZANNE", "Suzanne", "Suzanne drawn with the matcap, natively as Workbench would"),
        ("ACTIVE", "Active Object", "The active mesh object (its own front view) drawn with the matcap"),
    ], default="SPHERE", update=changes.on_shown_on_update)


classes = (MATCAP_PG_light, MATCAP_PG_material, MATCAP_PG_shape, MATCAP_PG_painting, MATCAP_PG_owner, MATCAP_PG_settings)


def attach() -> None:
    bpy.types.Scene.matcap_creator = PointerProperty(type=MATCAP_PG_settings)


def detach() -> None:
    del bpy.types.Scene.matcap_creator
