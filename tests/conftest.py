"""Runs inside the `bpy` module. Blender's user data goes to a temporary folder (set before
bpy is imported), and the add-on is enabled from its source folder as an extension."""

import os
import pathlib
import subprocess
import sys
import tempfile

os.environ["BLENDER_USER_RESOURCES"] = tempfile.mkdtemp(prefix="mcc-user-")

import bpy  # noqa: E402,F401  (first: it puts Blender's own modules on the path)
import pytest  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "scripts"))
import blender_dev  # noqa: E402

_ADDON = blender_dev.enable_from_source()


def pytest_report_header(config):
    """What the GPU tests run on, in the run's output (CI's log included): every processor the
    native module can bake on, as `backends()` lists them."""
    import matcap_native

    found = [f"{b['name']} ({', '.join(filter(None, [b['type'], b['api'], b['driver']]))})"
             for b in matcap_native.backends()]
    return f"matcap_native backends: {'; '.join(found)}"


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
    return pathlib.Path(addon.blender.studio.user_matcap_dir())


def _tmpfs(path: pathlib.Path, options: str):
    """A tmpfs mounted at `path` for the test. Tests run as root, which writes through a chmod
    0555 folder: file-system faults need a file system that has them."""
    path.mkdir()
    mount = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(path)], capture_output=True, text=True)
    if mount.returncode:
        pytest.fail(f"cannot mount a tmpfs (the tests run as root): {mount.stderr.strip()}")
    try:
        yield path
    finally:
        subprocess.run(["umount", str(path)], check=True)


@pytest.fixture
def read_only_dir(tmp_path):
    """An empty folder on a read-only file system."""
    yield from _tmpfs(tmp_path / "read-only", "ro,size=1m")


@pytest.fixture
def full_disk_dir(tmp_path):
    """An empty folder on a writable file system of 64 KiB, to fill up for full-disk faults."""
    yield from _tmpfs(tmp_path / "full-disk", "size=64k")
