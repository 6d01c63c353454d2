"""Runs inside the `bpy` module. Blender's user data goes to a temporary folder (set before
bpy is imported), and the add-on is enabled from its source folder as an extension."""

import os
import pathlib
import sys
import tempfile

os.environ["BLENDER_USER_RESOURCES"] = tempfile.mkdtemp(prefix="mcc-user-")

import bpy  # noqa: E402,F401  (first: it puts Blender's own modules on the path)
import pytest  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "scripts"))
import blender_dev  # noqa: E402

_ADDON = blender_dev.enable_from_source()


@pytest.fixture(scope="session")
def addon():
    return _ADDON


@pytest.fixture
def scene(addon):
    """An empty scene in a fresh home file (preferences and the add-on stay)."""
    bpy.ops.wm.read_homefile(use_empty=True)
    return bpy.context.scene


@pytest.fixture
def user_matcaps(addon):
    return pathlib.Path(addon.studio.user_matcap_dir())
