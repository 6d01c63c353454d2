"""Runs inside the `bpy` module. Blender's user data goes to a temporary folder (set before
bpy is imported), and the add-on is enabled from its source folder as an extension."""

import os
import pathlib
import sys
import tempfile

USER_RESOURCES = tempfile.mkdtemp(prefix="mcc-user-")
os.environ["BLENDER_USER_RESOURCES"] = USER_RESOURCES

import bpy  # noqa: E402  (first: it puts Blender's own modules on the path)
import addon_utils  # noqa: E402
import pytest  # noqa: E402

REPO = pathlib.Path(__file__).resolve().parents[1]
EXTENSION_REPO = "mcc_dev"
ADDON_MODULE = f"bl_ext.{EXTENSION_REPO}.matcap_creator"


def raise_error(error: BaseException) -> None:
    """addon_utils' error handler that fails the test instead of printing."""
    raise error


def _enable_from_source() -> None:
    repo_dir = pathlib.Path(tempfile.mkdtemp(prefix="mcc-repo-"))
    (repo_dir / "matcap_creator").symlink_to(REPO / "addon", target_is_directory=True)
    bpy.context.preferences.extensions.repos.new(
        name=EXTENSION_REPO, module=EXTENSION_REPO, custom_directory=str(repo_dir), source="USER"
    )
    if addon_utils.enable(ADDON_MODULE, default_set=True, handle_error=raise_error) is None:
        raise RuntimeError(f"could not enable {ADDON_MODULE}")


_enable_from_source()
sys.path.insert(0, str(pathlib.Path(__file__).parent))


@pytest.fixture(scope="session")
def addon():
    return sys.modules[ADDON_MODULE]


@pytest.fixture
def scene(addon):
    """An empty scene in a fresh home file (preferences and the add-on stay)."""
    bpy.ops.wm.read_homefile(use_empty=True)
    return bpy.context.scene


@pytest.fixture
def user_matcaps(addon):
    return pathlib.Path(addon.studio.user_matcap_dir())
