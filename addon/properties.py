"""The scene's matcap recipe as PropertyGroups: saved with the .blend and undoable.
`recipe_convert` turns them into the native recipe and back; defaults come from the native
default recipe, so an untouched scene bakes what `{}` bakes."""

import json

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

from . import files, preview

DEFAULT = json.loads(matcap_native.default_recipe())
_M = DEFAULT["material"]
LEVEL = 1.0e4  # the recipe's upper bound for colours, coefficients and intensities


# Settings that are not part of the recipe, so changing them need not refresh the preview.
_NOT_RECIPE = {
    "name", "initialized", "installed_name", "active_light", "active_shape", "format",
    "tool_mode", "tool_color", "tool_edge_color", "tool_point_size", "tool_softness",
}


def refreshes_preview(cls):
    """Class decorator: every recipe property of `cls` refreshes the live preview when it
    changes (nested groups have their own; collections are refreshed by the operators that
    edit them)."""
    for name, prop in list(cls.__annotations__.items()):
        nested = prop.function is CollectionProperty or (
            prop.function is PointerProperty and issubclass(prop.keywords["type"], bpy.types.PropertyGroup))
        if name in _NOT_RECIPE or nested:
            continue
        cls.__annotations__[name] = prop.function(**{**prop.keywords, "update": preview.on_change})
    return cls


def colour(name, default, description=""):
    return FloatVectorProperty(name=name, description=description, subtype="COLOR", size=3,
                               min=0.0, max=LEVEL, soft_max=1.0, default=default)


@refreshes_preview
class MATCAP_PG_light(bpy.types.PropertyGroup):
    type: EnumProperty(name="Type", items=[
        ("DIRECTIONAL", "Directional", "Light from a direction, as from far away"),
        ("POINT", "Point", "Light from a point in view space (the sphere has radius 1)"),
    ], default="DIRECTIONAL")
    direction: FloatVectorProperty(name="Direction", description="View-space direction towards the light",
                                   subtype="DIRECTION", size=3, default=(-0.55, 0.65, 0.55))
    position: FloatVectorProperty(name="Position", description="View-space position",
                                  subtype="XYZ", size=3, default=(0.0, 0.0, 3.0), min=-1e6, max=1e6)
    color: colour("Color", (1.0, 1.0, 1.0))
    intensity: FloatProperty(name="Intensity", min=0.0, max=LEVEL, soft_max=10.0, default=1.0)


@refreshes_preview
class MATCAP_PG_material(bpy.types.PropertyGroup):
    ka: FloatProperty(name="Ambient", description="Ambient coefficient", min=0.0, max=LEVEL, soft_max=1.0, default=_M["ka"])
    kd: FloatProperty(name="Diffuse", description="Diffuse coefficient", min=0.0, max=LEVEL, soft_max=1.0, default=_M["kd"])
    ks: FloatProperty(name="Specular", description="Specular coefficient", min=0.0, max=LEVEL, soft_max=1.0, default=_M["ks"])
    shininess: FloatProperty(name="Shininess", min=0.0, max=1e6, soft_max=500.0, default=_M["shininess"])
    ambient: colour("Ambient Color", _M["ambient"])
    diffuse: colour("Diffuse Color", _M["diffuse"])
    specular: colour("Specular Color", _M["specular"])


@refreshes_preview
class MATCAP_PG_shape(bpy.types.PropertyGroup):
    type: EnumProperty(name="Type", items=[
        ("POINT", "Point", "A round or square dot"),
        ("TRIANGLE", "Triangle", "A triangle with interpolated vertex colours"),
        ("CIRCLE", "Circle", "A disc fading from centre colour to edge colour"),
        ("SPHERE_CIRCLE", "Sphere Circle", "A circle on the sphere itself: round even at the poles"),
    ], default="CIRCLE")
    position: FloatVectorProperty(name="Position", description="Canvas pixels from the top-left (circle centre, point, first vertex)",
                                  size=2, default=(512.0, 256.0), min=-1e6, max=1e6)
    point_b: FloatVectorProperty(name="Vertex B", size=2, default=(600.0, 300.0), min=-1e6, max=1e6)
    point_c: FloatVectorProperty(name="Vertex C", size=2, default=(450.0, 320.0), min=-1e6, max=1e6)
    color: colour("Color", (1.0, 1.0, 1.0))
    color_b: colour("Color B", (1.0, 1.0, 1.0))
    color_c: colour("Color C", (1.0, 1.0, 1.0))
    use_edge_color: BoolProperty(name="Edge Color", description="Fade to another colour at the edge", default=False)
    edge_color: colour("Edge Color", (0.0, 0.0, 0.0))
    size: FloatProperty(name="Size", min=0.0, max=1e6, soft_max=100.0, default=8.0)
    round: BoolProperty(name="Round", default=True)
    radius: FloatProperty(name="Radius", min=0.0, max=1e6, soft_max=512.0, default=40.0)
    softness: FloatProperty(name="Softness", min=0.0, max=1.0, default=0.0, subtype="FACTOR")
    opacity: FloatProperty(name="Opacity", min=0.0, max=1.0, default=1.0, subtype="FACTOR")
    longitude: FloatProperty(name="Longitude", description="Degrees east of the texture's centre", min=-1e6, max=1e6, soft_min=-180.0, soft_max=180.0, default=0.0)
    latitude: FloatProperty(name="Latitude", description="Degrees north", min=-90.0, max=90.0, default=0.0)
    angular_radius: FloatProperty(name="Angular Radius", description="Degrees", min=0.0, max=180.0, default=10.0)


@refreshes_preview
class MATCAP_PG_painting(bpy.types.PropertyGroup):
    width: IntProperty(name="Width", min=1, max=8192, default=1024)
    height: IntProperty(name="Height", min=1, max=8192, default=512)
    background: colour("Background", (0.5, 0.5, 0.5))
    interpolation: EnumProperty(name="Interpolation", items=[
        ("SRGB", "sRGB", "Blend colours as a 2D paint program does"),
        ("LINEAR", "Linear", "Blend colours in linear light"),
    ], default="SRGB")
    use_image: BoolProperty(name="Image Background", default=False)
    image_path: StringProperty(name="Image", subtype="FILE_PATH")
    shapes: CollectionProperty(type=MATCAP_PG_shape)
    active_shape: IntProperty(name="Active Shape", default=0)
    # The interactive tool's brush (not part of the recipe).
    tool_mode: EnumProperty(name="Click Adds", items=[
        ("POINT", "Points", "Each click adds a point"),
        ("TRIANGLE", "Triangles", "Every three clicks add a triangle"),
    ], default="POINT")
    tool_color: colour("Brush Color", (1.0, 1.0, 1.0))
    tool_edge_color: colour("Brush Edge Color", (0.0, 0.0, 0.0), "Edge colour of circles made by dragging")
    tool_point_size: FloatProperty(name="Point Size", min=0.0, max=1e6, soft_max=100.0, default=8.0)
    tool_softness: FloatProperty(name="Circle Softness", min=0.0, max=1.0, default=0.0, subtype="FACTOR")


@refreshes_preview
class MATCAP_PG_settings(bpy.types.PropertyGroup):
    name: StringProperty(name="Name", description="Name of the matcap; each bake installs a new version of it", default="matcap")
    initialized: BoolProperty(default=False, options={"HIDDEN"})
    size: IntProperty(name="Size", description="Side of the baked matcap in pixels", min=1, max=8192, soft_max=2048, default=DEFAULT["size"])
    samples: IntProperty(name="Samples", description="Sub-samples per axis and pixel", min=1, max=16, default=DEFAULT["samples"])
    rotation: FloatVectorProperty(name="Rotation", subtype="EULER", size=3, default=(0.0, 0.0, 0.0))
    flip: BoolProperty(name="Flip", description="Mirror left and right, as Blender's matcap flip does", default=False)
    texture_source: EnumProperty(name="Texture", items=[
        ("NONE", "None", "No texture"),
        ("IMAGE", "Image", "An Image datablock wrapped on the sphere, as Blender holds it (unsaved painting included)"),
        ("FILE", "File", "An image file wrapped on the sphere"),
        ("PAINT", "Painted", "A texture painted from shapes"),
    ], default="NONE")
    image: PointerProperty(name="Image", type=bpy.types.Image, description="Equirectangular texture: longitude across, north pole at the top")
    image_path: StringProperty(name="Image File", subtype="FILE_PATH")
    painting: PointerProperty(type=MATCAP_PG_painting)
    material: PointerProperty(type=MATCAP_PG_material)
    ambient_light: colour("Ambient Light", DEFAULT["ambient_light"])
    lights: CollectionProperty(type=MATCAP_PG_light)
    active_light: IntProperty(name="Active Light", default=0)
    installed_name: StringProperty(name="Installed", description="Studio light of the latest bake", default="")
    format: EnumProperty(name="Format", description="File format of Export (Bake & Apply always installs a two-pass EXR)",
                         items=[f[:3] for f in files.FORMATS], default="exr2")


classes = (MATCAP_PG_light, MATCAP_PG_material, MATCAP_PG_shape, MATCAP_PG_painting, MATCAP_PG_settings)


def attach() -> None:
    bpy.types.Scene.matcap_creator = PointerProperty(type=MATCAP_PG_settings)


def detach() -> None:
    del bpy.types.Scene.matcap_creator
