"""The module's errors: each one the user's input or machine causes is a `MatcapError` and also
the builtin it replaced, a native error of each kind raises its class, and the add-on reports
those while a bug of its own (a plain ValueError) reaches the console as a traceback."""

import errno
import os

import bpy
import matcap_native
import numpy as np
import pytest
from matcap_native import MatcapError

# Each class of the hierarchy and the builtin it also is.
HIERARCHY = [
    (matcap_native.RecipeError, ValueError),
    (matcap_native.BackendError, RuntimeError),
    (matcap_native.MatcapFileError, OSError),
    (matcap_native.MatcapFileNotFoundError, FileNotFoundError),
    (matcap_native.MatcapFileExistsError, FileExistsError),
    (matcap_native.MatcapIsADirectoryError, IsADirectoryError),
    (matcap_native.MatcapNotADirectoryError, NotADirectoryError),
    (matcap_native.MatcapPermissionError, PermissionError),
    (matcap_native.FileContentError, OSError),
]


@pytest.mark.parametrize("error, builtin", HIERARCHY, ids=[error.__name__ for error, _ in HIERARCHY])
def test_each_error_is_a_matcap_error_and_its_builtin(error, builtin):
    assert issubclass(error, MatcapError) and issubclass(error, builtin)
    assert error.__module__ == "matcap_native"
    if issubclass(error, OSError) and error is not matcap_native.MatcapFileError:
        assert issubclass(error, matcap_native.MatcapFileError)


def test_a_cancel_and_a_bug_are_outside_the_hierarchy():
    assert issubclass(matcap_native.Cancelled, Exception)
    assert not issubclass(matcap_native.Cancelled, MatcapError)
    # A fault of ours is a RuntimeError that the add-on does not report as the user's.
    assert issubclass(matcap_native.InternalError, RuntimeError)
    assert not issubclass(matcap_native.InternalError, MatcapError)
    with pytest.raises(matcap_native.InternalError):
        matcap_native._panic_for_tests(False)


def _result():
    return matcap_native.bake({"size": 4, "samples": 1})


def _file(d, name, content="x"):
    path = os.path.join(d, name)
    with open(path, "w", encoding="utf-8") as f:
        f.write(content)
    return path


# (kind, the call, its class, its errno). `d` is the test's own folder.
KINDS = [
    ("an invalid value", lambda d: matcap_native.bake({"size": -5}), matcap_native.RecipeError, None),
    ("an invalid argument", lambda d: _result().save(os.path.join(d, "a.tif"), "tiff"), matcap_native.RecipeError,
     None),
    ("a missing file", lambda d: matcap_native.read_recipe(os.path.join(d, "none.json")),
     matcap_native.MatcapFileNotFoundError, errno.ENOENT),
    ("a file that exists", lambda d: _result().save(_file(d, "e.png"), "png"), matcap_native.MatcapFileExistsError,
     None),
    ("a folder for a file", lambda d: _result().save(d, "png"), matcap_native.MatcapIsADirectoryError, errno.EISDIR),
    ("a file for a folder", lambda d: matcap_native.read_recipe(os.path.join(_file(d, "f"), "r.json")),
     matcap_native.MatcapNotADirectoryError, errno.ENOTDIR),
    ("damaged content", lambda d: matcap_native.Texture.load(_file(d, "x.png", "hello")),
     matcap_native.FileContentError, None),
]


@pytest.mark.parametrize("kind, call, error, number", KINDS, ids=[kind for kind, *_ in KINDS])
def test_a_native_error_of_each_kind_raises_its_class(tmp_path, kind, call, error, number):
    with pytest.raises(error) as raised:
        call(str(tmp_path))
    assert type(raised.value) is error
    if number is not None:
        assert raised.value.errno == number


def test_an_errno_of_no_builtin_subclass_raises_the_file_error(read_only_dir):
    image = np.zeros((4, 4, 3), np.float32)
    with pytest.raises(matcap_native.MatcapFileError) as raised:
        matcap_native.save_image(image, str(read_only_dir / "i.png"))
    assert type(raised.value) is matcap_native.MatcapFileError
    assert raised.value.errno == errno.EROFS and raised.value.filename == str(read_only_dir / "i.png")


def test_a_cancelled_job_raises_cancelled():
    job = matcap_native.Job()
    job.cancel()
    with pytest.raises(matcap_native.Cancelled):
        matcap_native.bake({"size": 64}, job=job)


def test_the_add_on_reports_a_recipe_error_and_lets_a_bug_through(scene, tmp_path, monkeypatch):
    def refused(path):
        raise matcap_native.RecipeError("size: must be a whole number between 1 and 8192 (got -5)")

    monkeypatch.setattr(matcap_native, "read_recipe", refused)
    with pytest.raises(RuntimeError) as reported:
        bpy.ops.matcap.load_recipe(filepath=str(tmp_path / "r.json"))
    assert str(reported.value).strip() == "Error: size: must be a whole number between 1 and 8192 (got -5)"

    def bug(path):
        raise ValueError("a bug of ours")

    monkeypatch.setattr(matcap_native, "read_recipe", bug)
    with pytest.raises(RuntimeError) as propagated:
        bpy.ops.matcap.load_recipe(filepath=str(tmp_path / "r.json"))
    # Blender hands an operator's exception on with its traceback, not as the operator's report.
    assert "Traceback" in str(propagated.value) and "ValueError: a bug of ours" in str(propagated.value)
