"""Studio-light file names of baked matcaps (no bpy here).

Blender caches a matcap's image by studio-light *name* and names a studio light after its
file, so every bake gets a new versioned file name: ``mcc_<slug>_v<version>.exr``. The
prefix sorts after Blender's first bundled matcap (``basic_bright.exr``): Blender falls back
to the first matcap in case-insensitive order when one goes missing, and that must stay
Blender's own.
"""

import re

PREFIX = "mcc_"
EXTENSION = ".exr"
_MAX_SLUG = 48
_PATTERN = re.compile(r"^mcc_(?P<slug>[a-z0-9_]+)_v(?P<version>[0-9]+)\.exr$")


def slug(name: str) -> str:
    """A file-name-safe, lower-case form of a matcap's display name."""
    text = re.sub(r"[^a-z0-9]+", "_", name.lower()).strip("_")
    return text[:_MAX_SLUG].strip("_") or "matcap"


def file_name(slug_text: str, version: int) -> str:
    if version < 1:
        raise ValueError(f"version: must be at least 1 (got {version})")
    return f"{PREFIX}{slug_text}_v{version:03d}{EXTENSION}"


def parse(name: str) -> tuple[str, int] | None:
    """(slug, version) of a name this add-on generated, else None."""
    match = _PATTERN.match(name)
    if match is None:
        return None
    return match["slug"], int(match["version"])


def versions_of(slug_text: str, names) -> list[str]:
    """The generated names among `names` that belong to the matcap `slug_text`."""
    return [n for n in names if (p := parse(n)) is not None and p[0] == slug_text]


def next_file_name(slug_text: str, names, floor: int = 0) -> str:
    """A new version's file name: above every version in `names` and above `floor` (the
    highest version issued earlier in this session, which may since have been removed but
    is still in Blender's texture cache)."""
    highest = max([floor, *(parse(n)[1] for n in versions_of(slug_text, names))])
    return file_name(slug_text, highest + 1)
