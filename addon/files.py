"""File writing for the add-on's own text files (no bpy)."""

import os
import tempfile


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
