"""Output formats and the add-on's own file writing (no bpy)."""

import errno
import os
import tempfile

# The native formats: (key, label, description, file extension).
FORMATS = [
    ("exr2", "Blender Two-Pass EXR", "Diffuse and specular passes, as Blender's own matcaps", ".exr"),
    ("exr", "EXR", "Linear float, combined", ".exr"),
    ("png", "PNG 8-bit", "sRGB, combined", ".png"),
    ("png16", "PNG 16-bit", "sRGB, combined", ".png"),
]
EXTENSIONS = {key: ext for key, _, _, ext in FORMATS}


def format_for(path: str, current: str) -> str:
    """The format a file name asks for: `current` when its extension fits (or is none of
    ours), else the first format with that extension."""
    extension = os.path.splitext(path)[1].lower()
    if extension == EXTENSIONS[current] or extension not in EXTENSIONS.values():
        return current
    return next(key for key, ext in EXTENSIONS.items() if ext == extension)


def with_extension(path: str, format: str) -> str:
    """`path` with the extension of `format` (replacing one of ours, else appended)."""
    stem, extension = os.path.splitext(path)
    if extension.lower() in EXTENSIONS.values():
        path = stem
    return path + EXTENSIONS[format]


def write_text_atomic(path: str, text: str) -> None:
    """Write through a temporary file in the same folder and rename it into place, so a
    reader never sees half a file; the result gets an ordinary file's permissions. Errors
    name `path`, never the temporary file."""
    if os.path.isdir(path):
        raise IsADirectoryError(errno.EISDIR, "is a folder, not a file", path)
    folder = os.path.dirname(os.path.abspath(path))
    try:
        handle, temporary = tempfile.mkstemp(dir=folder, prefix=".", suffix=".part")
    except OSError as error:
        raise type(error)(error.errno, f"cannot create a file in {folder}: {error.strerror}", path) from None
    try:
        with os.fdopen(handle, "w", encoding="utf-8") as out:
            out.write(text)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(temporary, 0o666 & ~umask)
        os.replace(temporary, path)
    except BaseException as error:
        if os.path.exists(temporary):
            os.remove(temporary)
        if isinstance(error, OSError):
            raise type(error)(error.errno, error.strerror, path) from None
        raise
