"""Enable the add-on from its source folder inside a headless `bpy` session (tests and demo).

Blender loads extensions from repositories; a local repository whose folder links
`matcap_creator` to `addon/` makes the source tree the installed extension, importable as
``bl_ext.<repo>.matcap_creator``.
"""

import pathlib
import tempfile

import addon_utils
import bpy

REPO_ROOT = pathlib.Path(__file__).resolve().parents[1]
EXTENSION_REPO = "mcc_dev"
ADDON_MODULE = f"bl_ext.{EXTENSION_REPO}.matcap_creator"


def raise_error(error: BaseException) -> None:
    """addon_utils' error handler that raises instead of printing."""
    raise error


def enable_from_source():
    """Enable the add-on from `addon/` and return its module."""
    repo_dir = pathlib.Path(tempfile.mkdtemp(prefix="mcc-repo-"))
    (repo_dir / "matcap_creator").symlink_to(REPO_ROOT / "addon", target_is_directory=True)
    bpy.context.preferences.extensions.repos.new(
        name=EXTENSION_REPO, module=EXTENSION_REPO, custom_directory=str(repo_dir), source="USER"
    )
    module = addon_utils.enable(ADDON_MODULE, default_set=True, handle_error=raise_error)
    if module is None:
        raise RuntimeError(f"could not enable {ADDON_MODULE}")
    return module
