"""The add-on's preferences: where exports go by default, the size and samples new scenes
start with, the live viewport's size, and the bake backend."""

import os

import bpy

from . import changes, properties


class MATCAP_AP_preferences(bpy.types.AddonPreferences):
    bl_idname = __package__

    output_folder: properties.file_path(
        "Output Folder",
        "Default folder for exported matcaps (empty: the .blend's folder, or the home folder for an unsaved file)",
        subtype="DIR_PATH",
    )
    default_size: bpy.props.IntProperty(
        name="Default Size", description="Matcap size new scenes start with", min=1, max=8192, soft_max=2048,
        default=properties.DEFAULT["size"],
    )
    default_sampling: bpy.props.EnumProperty(
        name="Default Sampling", description="The sampling new scenes start with", items=properties.SAMPLING,
        default="ADAPTIVE",
    )
    default_samples: bpy.props.IntProperty(
        name="Default Samples", description="Sub-samples per axis new scenes start with, with Fixed sampling", min=1,
        max=16, default=properties.FIXED_SAMPLES,
    )
    live_size: bpy.props.IntProperty(
        name="Live Size", description="Side in pixels of the matcap Live shows in the 3D views while you edit "
        "(larger is sharper but updates less often; Bake & Apply bakes at the scene's Size)", min=16, max=2048,
        default=512, update=changes.on_update,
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
        row.prop(self, "default_sampling")
        row.prop(self, "default_samples")
        layout.prop(self, "live_size")
        layout.prop(self, "backend")


def get():
    return bpy.context.preferences.addons[__package__].preferences


def output_folder() -> str:
    """The export folder, one the user can find: the preference, else the .blend's own
    folder, else the home folder."""
    folder = bpy.path.abspath(get().output_folder)
    if folder:
        os.makedirs(folder, exist_ok=True)
        return folder
    return os.path.dirname(bpy.data.filepath) if bpy.data.filepath else os.path.expanduser("~")


classes = (MATCAP_AP_preferences,)
