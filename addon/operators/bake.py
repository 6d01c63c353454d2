"""Bake & Apply (bake the scene's recipe, install it, show it) and Export (bake it into a file);
both run modally from the UI (`ModalWork`)."""

import os

import bpy
from bpy_extras.io_utils import ExportHelper

from ..blender import bake_service
from ..core import files, naming
from ..core.native_errors import NATIVE_ERRORS, NATIVE_OR_FILE_ERRORS, message
from .base import ModalWork, SceneOperator


class MATCAP_OT_bake_and_apply(ModalWork, SceneOperator, bpy.types.Operator):
    """Bake the scene's matcap recipe, install it as a studio light and show it in every 3D view (Esc cancels the bake)"""

    bl_idname = "matcap.bake_and_apply"
    bl_label = "Bake & Apply"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        try:
            return self.run_or_start(context, self.prepare(context))
        except NATIVE_ERRORS as error:
            self.report({"ERROR"}, message(error))
            return {"CANCELLED"}

    def prepare(self, context):
        """The bake straight into the studio light's file (`bake_service.prepare_install`),
        whose path `finish` installs."""
        self._path, run = bake_service.prepare_install(context.scene)
        return run

    def finish(self, context, _made_by):
        try:
            name = bake_service.install_file(context.scene, self._path)
        except NATIVE_OR_FILE_ERRORS as error:
            self.report({"ERROR"}, message(error))
            return {"CANCELLED"}
        for note in bake_service.environment_notes(context.scene):
            self.report({"WARNING"}, note)
        self.report({"INFO"}, f"Installed matcap {name}")
        return {"FINISHED"}


class MATCAP_OT_export(ModalWork, SceneOperator, bpy.types.Operator, ExportHelper):
    """Bake the scene's matcap and write it to a file (Esc cancels, leaving no file)"""

    bl_idname = "matcap.export"
    bl_label = "Export Matcap"
    filename_ext = ".exr"
    filter_glob: bpy.props.StringProperty(default="*.exr;*.png", options={"HIDDEN"})
    format: bpy.props.EnumProperty(name="Format", items=[f[:3] for f in files.FORMATS], default="exr2")
    # The format the file name's extension was last made to follow, to tell which of the two
    # the user changed in the file browser.
    shown_format: bpy.props.StringProperty(options={"HIDDEN", "SKIP_SAVE"})
    overwrite: bpy.props.BoolProperty(
        name="Overwrite", description="Replace an existing file (the file browser has warned about it)",
        default=False, options={"HIDDEN", "SKIP_SAVE"},
    )

    def invoke(self, context, event):
        settings = bake_service.settings_of(context.scene)
        self.format = self.shown_format = settings.format
        self.filepath = os.path.join(bake_service.export_folder(), naming.slug(settings.name) + files.EXTENSIONS[self.format])
        # The file browser's own red warning is the confirmation for replacing a file.
        self.overwrite = True
        context.window_manager.fileselect_add(self)
        return {"RUNNING_MODAL"}

    def check(self, context):
        # The extension follows a newly chosen format; a typed extension chooses the format.
        if self.format == self.shown_format:
            self.format = files.format_for(self.filepath, self.format)
        self.shown_format = self.format
        self.filename_ext = files.EXTENSIONS[self.format]
        return super().check(context)

    def execute(self, context):
        path = files.with_extension(self.filepath, self.format)
        folder = os.path.dirname(path)
        try:
            os.makedirs(folder or ".", exist_ok=True)
        except OSError as error:
            self.report({"ERROR"}, f"Cannot make the folder {folder}: {error.strerror or error}")
            return {"CANCELLED"}
        try:
            run = bake_service.prepare_export(context.scene, path, self.format, self.overwrite)
            return self.run_or_start(context, run)
        except FileExistsError:
            # The file browser's confirmation is what replaces a file (a script: overwrite=True).
            self.report({"ERROR"}, f"{path}: already exists (choose it again in the file browser to replace it)")
            return {"CANCELLED"}
        except NATIVE_ERRORS as error:
            self.report({"ERROR"}, message(error))
            return {"CANCELLED"}

    def finish(self, context, _made_by):
        self.report({"INFO"}, f"Wrote {files.with_extension(self.filepath, self.format)}")
        return {"FINISHED"}


classes = (MATCAP_OT_bake_and_apply, MATCAP_OT_export)
