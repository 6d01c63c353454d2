"""The packaged extension: built with Blender's own extension tool, installed into an
isolated user folder with `package_install_files`, enabled, and used end to end, in a fresh
Blender process that can only import the native module from the extension's own wheel."""

import pathlib
import subprocess
import sys

import bpy

ADDON = pathlib.Path(__file__).resolve().parents[1] / "addon"
TOOL = pathlib.Path(bpy.utils.system_resource("SCRIPTS")) / "addons_core" / "bl_pkg" / "cli" / "blender_ext.py"

INSTALL_AND_BAKE = r'''
import importlib.machinery, os, sys
os.environ["BLENDER_USER_RESOURCES"] = sys.argv[2]

class ExtensionCopyOnly:
    """matcap_native from the installed extension's wheel, never from the test's venv."""
    def find_spec(self, name, path=None, target=None):
        if name != "matcap_native":
            return None
        spec = importlib.machinery.PathFinder.find_spec(name, [p for p in sys.path if "extensions" in p])
        if spec is None:
            raise ImportError("matcap_native is not in the extension's site-packages")
        return spec

sys.meta_path.insert(0, ExtensionCopyOnly())
import bpy
assert bpy.ops.extensions.package_install_files(filepath=sys.argv[1], repo="user_default", enable_on_install=True) == {"FINISHED"}
assert "bl_ext.user_default.matcap_creator" in {a.module for a in bpy.context.preferences.addons}
import matcap_native
print("native:", matcap_native.__file__)
bpy.ops.wm.read_homefile(use_empty=True)
assert bpy.ops.matcap.bake_and_apply() == {"FINISHED"}
print("installed:", bpy.context.scene.matcap_creator.installed_name)
'''


def test_the_built_zip_installs_enables_and_bakes(tmp_path):
    out = tmp_path / "dist"
    out.mkdir()
    build = subprocess.run([sys.executable, TOOL, "build", "--source-dir", ADDON, "--output-dir", out], capture_output=True, text=True)
    assert build.returncode == 0, build.stdout + build.stderr
    (zip_path,) = out.glob("matcap_creator-*.zip")
    validate = subprocess.run([sys.executable, TOOL, "validate", zip_path], capture_output=True, text=True)
    assert validate.returncode == 0, validate.stdout + validate.stderr
    user = tmp_path / "user"
    run = subprocess.run([sys.executable, "-c", INSTALL_AND_BAKE, zip_path, user], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    assert "extensions" in run.stdout.split("native:")[1].splitlines()[0]
    name = run.stdout.split("installed:")[1].split()[0]
    assert (user / "datafiles" / "studiolights" / "matcap" / name).is_file()
