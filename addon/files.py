"""Output formats and the add-on's own file writing (no bpy)."""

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


def write_text_atomic(path: str, text: str) -> None:
    """Write through a temporary file in the same folder and rename it into place, so a
    reader never sees half a file; the result gets an ordinary file's permissions."""
    folder = os.path.dirname(os.path.abspath(path))
    handle, temporary = tempfile.mkstemp(dir=folder, prefix=".", suffix=".part")
    try:
        with os.fdopen(handle, "w", encoding="utf-8") as out:
            out.write(text)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(temporary, 0o666 & ~umask)
        os.replace(temporary, path)
    except BaseException:
        if os.path.exists(temporary):
            os.remove(temporary)
        raise
