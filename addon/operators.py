"""Operators. Errors from the native layer (`native_errors.NATIVE_ERRORS`) are reported here, in one
place, through ``self.report``. Bakes started from the UI run off the main thread (`_ModalWork`):
Blender's progress indicator shows them and Esc cancels; from scripts and `--background` they
run to their end before the operator returns."""

import json
import os
import traceback

import bpy
import matcap_native
from bpy_extras.io_utils import ExportHelper, ImportHelper

from . import bake_service, changes, files, long_work, preferences, recipe_convert, studio
from .native_errors import NATIVE_ERRORS, NATIVE_OR_FILE_ERRORS, message


class _SceneOperator:
    @classmethod
    def poll(cls, context):
        if context.scene is None or not hasattr(context.scene, "matcap_creator"):
            cls.poll_message_set("Needs a scene")
            return False
        return True


def in_a_window(context) -> bool:
    """Whether work may run modally: Blender has a window to run the modal loop in."""
    return not bpy.app.background and context.window is not None


class _ModalWork:
    """Runs work (`run(job)`, which must not touch bpy) on a worker thread while a modal loop
    shows its progress (the window manager's indicator, the status bar) and Esc cancels it;
    `finish(context, value)` then does the bpy part on the main thread. Other events pass
    through: the user keeps working while it bakes."""

    POLL_S = 0.1

    def start_scene_bake(self, context) -> set:
        """`start` the bake of the scene's recipe (`bake_service.scene_bake`), or say why not."""
        try:
            run = bake_service.scene_bake(context.scene)
        except NATIVE_ERRORS as error:
            self.report({"ERROR"}, message(error))
            return {"CANCELLED"}
        return self.start(context, run)

    def start(self, context, run) -> set:
        self._work = long_work.Work(run)
        wm = context.window_manager
        self._timer = wm.event_timer_add(self.POLL_S, window=context.window)
        wm.progress_begin(0, 100)
        wm.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        if event.type == "ESC" and event.value == "PRESS":
            self._work.cancel()
        if not self._work.done():
            progress = self._work.progress
            context.window_manager.progress_update(round(progress * 100))
            if context.workspace is not None:
                context.workspace.status_text_set(f"{self.bl_label}: {progress:.0%} (Esc to cancel)")
            return {"RUNNING_MODAL"} if event.type == "ESC" else {"PASS_THROUGH"}
        self._end(context)
        try:
            value = self._work.outcome()
        except matcap_native.Cancelled:
            self.report({"WARNING"}, f"{self.bl_label} cancelled: nothing was changed")
            return {"CANCELLED"}
        except NATIVE_ERRORS as error:
            self.report({"ERROR"}, message(error))
            return {"CANCELLED"}
        except BaseException as error:
            # A bug's or a native panic's (a BaseException): the work has ended all the same,
            # so it is reported here, in its own words, with its traceback on the console,
            # rather than raised into Blender's event loop.
            traceback.print_exception(error)
            self.report({"ERROR"}, f"{self.bl_label} failed: {message(error)}")
            return {"CANCELLED"}
        return self.finish(context, value)

    def cancel(self, context):
        # Blender ends the loop itself (a file is loaded, the window closes): stop the work
        # and let it end before anything it would write to is freed.
        self._work.cancel()
        self._work.wait()
        self._end(context)

    def _end(self, context):
        context.window_manager.event_timer_remove(self._timer)
        context.window_manager.progress_end()
        if context.workspace is not None:
            context.workspace.status_text_set(None)


class MATCAP_OT_bake_and_apply(_ModalWork, _SceneOperator, bpy.types.Operator):
    """Bake the scene's matcap recipe, install it as a studio light and show it in every 3D view (Esc cancels the bake)"""

    bl_idname = "matcap.bake_and_apply"
    bl_label = "Bake & Apply"
    bl_options = {"REGISTER", "UNDO"}

    def invoke(self, context, event):
        return self.start_scene_bake(context) if in_a_window(context) else self.execute(context)

    def execute(self, context):
        try:
            result = bake_service.bake_scene(context.scene)
        except NATIVE_ERRORS as error:
            self.report({"ERROR"}, message(error))
            return {"CANCELLED"}
        return self.finish(context, result)

    def finish(self, context, result):
        try:
            name = bake_service.install_bake(context.scene, result)
        except NATIVE_OR_FILE_ERRORS as error:
            self.report({"ERROR"}, message(error))
            return {"CANCELLED"}
        for note in bake_service.environment_notes(context.scene):
            self.report({"WARNING"}, note)
        self.report({"INFO"}, f"Installed matcap {name}")
        return {"FINISHED"}


class MATCAP_OT_load_recipe(_SceneOperator, bpy.types.Operator, ImportHelper):
    """Replace the scene's matcap recipe with one read from a JSON file"""

    bl_idname = "matcap.load_recipe"
    bl_label = "Load Recipe"
    bl_options = {"REGISTER", "UNDO"}
    filename_ext = ".json"
    filter_glob: bpy.props.StringProperty(default="*.json", options={"HIDDEN"})

    def execute(self, context):
        try:
            recipe = json.loads(matcap_native.read_recipe(self.filepath))
        except NATIVE_ERRORS as error:
            self.report({"ERROR"}, message(error))
            return {"CANCELLED"}
        recipe_convert.from_recipe(context.scene.matcap_creator, recipe)
        changes.notify()
        return {"FINISHED"}


class MATCAP_OT_save_recipe(_SceneOperator, bpy.types.Operator, ExportHelper):
    """Write the scene's matcap recipe to a JSON file"""

    bl_idname = "matcap.save_recipe"
    bl_label = "Save Recipe"
    filename_ext = ".json"
    filter_glob: bpy.props.StringProperty(default="*.json", options={"HIDDEN"})

    def execute(self, context):
        try:
            text = matcap_native.normalize_recipe(bake_service.recipe_of(context.scene))
            # The file browser asked before an existing file is replaced (check_existing).
            files.write_text_atomic(self.filepath, text + "\n")
        except NATIVE_OR_FILE_ERRORS as error:
            self.report({"ERROR"}, message(error))
            return {"CANCELLED"}
        return {"FINISHED"}


class MATCAP_OT_export(_ModalWork, _SceneOperator, bpy.types.Operator, ExportHelper):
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
        self.filepath = os.path.join(preferences.output_folder(), studio.naming.slug(settings.name) + files.EXTENSIONS[self.format])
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
            run = bake_service.scene_export(context.scene, path, self.format, self.overwrite)
            if in_a_window(context):
                return self.start(context, run)
            run()
        except FileExistsError:
            # The file browser's confirmation is what replaces a file (a script: overwrite=True).
            self.report({"ERROR"}, f"{path}: already exists (choose it again in the file browser to replace it)")
            return {"CANCELLED"}
        except NATIVE_ERRORS as error:
            self.report({"ERROR"}, message(error))
            return {"CANCELLED"}
        return self.finish(context, None)

    def finish(self, context, _):
        self.report({"INFO"}, f"Wrote {files.with_extension(self.filepath, self.format)}")
        return {"FINISHED"}


class MATCAP_OT_remove_old_versions(_SceneOperator, bpy.types.Operator):
    """Remove this scene's older installed versions of its matcap (never one that a scene, a 3D view or the saved file shows)"""

    bl_idname = "matcap.remove_old_versions"
    bl_label = "Remove Old Versions"

    @classmethod
    def poll(cls, context):
        if not super().poll(context):
            return False
        if studio.owner_of(context.scene) is None:
            cls.poll_message_set("Nothing to remove: this file has not baked a matcap of its own yet")
            return False
        if not studio.removable_versions(context.scene):
            cls.poll_message_set("Nothing to remove: no older version that nothing shows")
            return False
        return True

    def invoke(self, context, event):
        count = len(studio.removable_versions(context.scene))
        return context.window_manager.invoke_confirm(self, event, message=f"Remove {count} old version(s)?")

    def execute(self, context):
        removed = studio.removable_versions(context.scene)
        studio.remove_names(removed)
        self.report({"INFO"}, f"Removed {len(removed)} old version(s)")
        return {"FINISHED"}


class MATCAP_OT_remove(_SceneOperator, bpy.types.Operator):
    """Remove this scene's matcap: every installed version of it, studio lights and files"""

    bl_idname = "matcap.remove"
    bl_label = "Remove Matcap"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        if not super().poll(context):
            return False
        settings = context.scene.matcap_creator
        if not settings.installed_name:
            cls.poll_message_set("Nothing installed yet: Bake & Apply first")
            return False
        if not studio.removable_matcap(context.scene):
            cls.poll_message_set("This matcap belongs to another file (or the one this was copied from), or another "
                                 "scene shows it: Bake & Apply makes one of this scene's own")
            return False
        return True

    def invoke(self, context, event):
        name = context.scene.matcap_creator.installed_name
        return context.window_manager.invoke_confirm(self, event, message=f"Remove {name} and its older versions?")

    def execute(self, context):
        removed = studio.removable_matcap(context.scene)
        studio.remove_names(removed)
        context.scene.matcap_creator.installed_name = ""
        self.report({"INFO"}, f"Removed {len(removed)} version(s) of {context.scene.matcap_creator.name}")
        return {"FINISHED"}


classes = (
    MATCAP_OT_bake_and_apply,
    MATCAP_OT_load_recipe,
    MATCAP_OT_save_recipe,
    MATCAP_OT_export,
    MATCAP_OT_remove_old_versions,
    MATCAP_OT_remove,
)
