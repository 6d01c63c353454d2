"""The extension manifest passes Blender's own extension tool."""

import pathlib
import subprocess
import sys

import bpy

ADDON = pathlib.Path(__file__).resolve().parents[1] / "addon"


def test_manifest_validates_with_blenders_extension_tool():
    tool = pathlib.Path(bpy.utils.system_resource("SCRIPTS")) / "addons_core" / "bl_pkg" / "cli" / "blender_ext.py"
    assert tool.is_file(), tool
    run = subprocess.run([sys.executable, tool, "validate", str(ADDON)], capture_output=True, text=True)
    assert run.returncode == 0 and "Success" in run.stdout, run.stdout + run.stderr

