"""What the operators share. Errors from the native layer (`NATIVE_ERRORS`) are reported by
each operator through ``self.report``. Bakes started from the UI run off the main thread
(`ModalWork`): Blender's progress indicator shows them and Esc cancels; from scripts and
`--background` they run to their end before the operator returns."""

import traceback

import bpy
import matcap_native

from ..core import long_work
from ..core.native_errors import NATIVE_ERRORS, message


class SceneOperator:
    @classmethod
    def poll(cls, context):
        if context.scene is None or not hasattr(context.scene, "matcap_creator"):
            cls.poll_message_set("Needs a scene")
            return False
        return True


def in_a_window(context) -> bool:
    """Whether work may run modally: Blender has a window to run the modal loop in."""
    return not bpy.app.background and context.window is not None


class ModalWork:
    """Runs work (`run(job)`, which must not touch bpy) on a worker thread while a modal loop
    shows its progress (the window manager's indicator, the status bar) and Esc cancels it;
    `finish(context, value)` then does the bpy part on the main thread. Other events pass
    through: the user keeps working while it bakes."""

    POLL_S = 0.1

    def run_or_start(self, context, run) -> set:
        """Do the work `run`: started modally where there is a window to run the loop in, else
        run now (from scripts and `--background`, to its end before the operator returns) and
        then `finish`ed. Raises what `run` raises when it runs now."""
        if in_a_window(context):
            return self.start(context, run)
        return self.finish(context, run())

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
