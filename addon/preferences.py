"""The add-on's preferences: where exports go by default, the size and samples new scenes
start with, and the bake backend."""

import os

import bpy

from . import properties


class MATCAP_AP_preferences(bpy.types.AddonPreferences):
    bl_idname = __package__

    output_folder: bpy.props.StringProperty(
        name="Output Folder",
        description="Default folder for exported matcaps (empty: the extension's own user folder)",
        subtype="DIR_PATH",
        default="",
    )
    default_size: bpy.props.IntProperty(
        name="Default Size", description="Matcap size new scenes start with", min=1, max=8192, soft_max=2048,
        default=properties.DEFAULT["size"],
    )
    default_samples: bpy.props.IntProperty(
        name="Default Samples", description="Sub-samples per axis new scenes start with", min=1, max=16,
        default=properties.DEFAULT["samples"],
    )
    backend: bpy.props.EnumProperty(
        name="Backend",
        description="Where bakes run",
        items=[
            ("AUTO", "Automatic", "The fastest available: the CPU until the GPU path ships"),
            ("CPU", "CPU", "The multithreaded CPU bake"),
        ],
        default="AUTO",
    )

    def draw(self, context):
        layout = self.layout
        layout.prop(self, "output_folder")
        row = layout.row()
        row.prop(self, "default_size")
        row.prop(self, "default_samples")
        layout.prop(self, "backend")


def get():
    return bpy.context.preferences.addons[__package__].preferences


def output_folder() -> str:
    """The export folder: the preference, else the extension's user folder `exports`."""
    folder = bpy.path.abspath(get().output_folder)
    if not folder:
        folder = bpy.utils.extension_path_user(__package__, path="exports", create=True)
    os.makedirs(folder, exist_ok=True)
    return folder


classes = (MATCAP_AP_preferences,)
