"""The packaged extension: one zip per platform as `make extension` builds them with Blender's
own extension tool (scripts/extension.py), each with only its platform's wheel; this machine's
installed into an isolated user folder with `package_install_files`, enabled, and used end to
end, in a fresh Blender process that can only import the native module from the extension's
own wheel."""

import pathlib
import subprocess
import sys
import tomllib
import zipfile

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "scripts"))
import extension  # noqa: E402  (scripts/extension.py, what `make extension` runs)
import wheels  # noqa: E402

# Every module of the add-on, its packages' (core/, blender/, operators/, ui/, cli/) included.
MODULES = sorted(p.relative_to(wheels.ADDON).as_posix() for p in wheels.ADDON.rglob("*.py") if "__pycache__" not in p.parts)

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


def test_every_platforms_zip_holds_the_addon_only_its_wheel_and_names_only_its_platform(tmp_path):
    zips = extension.build(wheels.manifest()["platforms"], tmp_path)
    for platform, zip_path in zip(wheels.manifest()["platforms"], zips):
        assert zip_path.name == f"matcap_creator-0.1.0-{platform.replace('-', '_')}.zip"
        with zipfile.ZipFile(zip_path) as archive:
            inside = [n for n in archive.namelist() if n.startswith("wheels/")]
            assert inside == [f"wheels/{wheels.manifest_wheel(platform)}"], inside
            assert set(MODULES) <= set(archive.namelist()), sorted(set(MODULES) - set(archive.namelist()))
            manifest = tomllib.loads(archive.read("blender_manifest.toml").decode())
        # As Blender reads a built zip's manifest: its [build.generated] table in effect.
        wheels.blender_ext().pkg_manifest_dict_apply_build_generated_table(manifest)
        assert manifest["platforms"] == [platform]
        assert manifest["wheels"] == [f"./wheels/{wheels.manifest_wheel(platform)}"]


def test_the_linux_zip_installs_enables_and_bakes(tmp_path):
    # This machine's zip built alone, as `make extension PLATFORMS=linux-x64` builds it (the
    # staged one-platform manifest; scripts/extension.py validates the zip).
    (zip_path,) = extension.build(["linux-x64"], tmp_path / "dist")
    user = tmp_path / "user"
    run = subprocess.run([sys.executable, "-c", INSTALL_AND_BAKE, zip_path, user], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    assert "extensions" in run.stdout.split("native:")[1].splitlines()[0]
    name = run.stdout.split("installed:")[1].split()[0]
    assert (user / "datafiles" / "studiolights" / "matcap" / name).is_file()
