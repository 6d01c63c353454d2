"""The add-on's preferences: where exports go by default, the size and samples new scenes
start with, the live viewport's size, and the bake backend."""

import os

import bpy
import matcap_native

from . import changes, properties

# The add-on's package (this module's package is its `blender`): the name Blender keeps its
# preferences under.
ADDON_PACKAGE = __package__.rpartition(".")[0]
# The backend choices as `matcap_native.bake` names them.
BACKENDS = {"AUTO": "auto", "GPU": "gpu", "CPU": "cpu"}

# `matcap_native.backends()`, asked once per session: the search for GPU adapters takes a while.
_found = None


def backends_found() -> list:
    global _found
    if _found is None:
        _found = matcap_native.backends()
    return _found


def describe(entry: dict) -> str:
    """One adapter in the user's words, e.g. "llvmpipe (software, vulkan)"."""
    kind = "software" if entry["type"] == "cpu" else entry["type"]
    return f"{entry['name']} ({kind}, {entry['api']})"


class MATCAP_AP_preferences(bpy.types.AddonPreferences):
    bl_idname = ADDON_PACKAGE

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
        description="Where bakes and mesh previews run: the live preview, Live, Bake & Apply, Export and Render Preview",
        items=[
            ("AUTO", "Automatic", "A hardware GPU for bakes large enough to gain from it, else the CPU (a "
             "software GPU adapter is never used)"),
            ("GPU", "GPU", "The GPU adapter found, a software one included; bakes fail where there is none"),
            ("CPU", "CPU", "The multithreaded CPU bake"),
        ],
        default="AUTO",
        update=lambda self, context: matcap_native.warm_up(BACKENDS[self.backend]),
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
        gpus = [entry for entry in backends_found() if entry["backend"] == "gpu"]
        column = layout.column(align=True)
        if not gpus:
            column.label(text="No GPU adapter found: bakes run on the CPU", icon="INFO")
        for entry in gpus:
            use = "Automatic uses it" if entry["hardware"] else "only the GPU choice uses it"
            column.label(text=f"GPU: {describe(entry)}, {use}", icon="CHECKMARK" if entry["hardware"] else "INFO")


def get():
    return bpy.context.preferences.addons[ADDON_PACKAGE].preferences


def backend() -> str:
    """The chosen backend, as `matcap_native.bake`'s `backend` names it."""
    return BACKENDS[get().backend]


def warm_up() -> None:
    """Open the chosen backend's GPU device on a thread ahead of the first bake, in an
    interactive session (a batch run opens it when it first bakes). Called at registration,
    when the preferences exist. (Not from a timer: Blender 4.2 crashes at exit in background
    mode over a timer that never ran.)"""
    addon = bpy.context.preferences.addons.get(ADDON_PACKAGE)
    if addon is not None and not bpy.app.background:
        matcap_native.warm_up(BACKENDS[addon.preferences.backend])


def output_folder() -> str:
    """The export folder, one the user can find: the preference, else the .blend's own
    folder, else the home folder."""
    folder = bpy.path.abspath(get().output_folder)
    if folder:
        os.makedirs(folder, exist_ok=True)
        return folder
    return os.path.dirname(bpy.data.filepath) if bpy.data.filepath else os.path.expanduser("~")


classes = (MATCAP_AP_preferences,)
