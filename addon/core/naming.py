"""Studio-light file names of baked matcaps, and which of them a file may remove (no bpy here).

Blender caches a matcap's image by studio-light *name* and names a studio light after its
file, so every bake gets a new versioned file name: ``mcc_<slug>_<owner>_v<version>.exr``.
``owner`` is the id of the scene (in one .blend) that baked it: every project starts with the
name "matcap", and without the owner one project's clean-up would delete another's matcaps.
The slug keeps names readable in Blender's matcap list; ownership does not depend on it, so
renaming a matcap keeps its earlier versions. The prefix sorts after Blender's first bundled
matcap (``basic_bright.exr``): Blender falls back to the first matcap in case-insensitive
order when one goes missing, and that must stay Blender's own.
"""

import hashlib
import os
import re
import secrets
from typing import NamedTuple

PREFIX = "mcc_"
EXTENSION = ".exr"
_MAX_SLUG = 48
_OWNER_HEX = 8
_LIVE_PATTERN = re.compile(r"^mcc_live_[0-9a-f]{8}_[0-9]{6}\.exr$")
# The owner and version are anchored at the end, so a slug may hold anything of [a-z0-9_].
_PATTERN = re.compile(rf"^mcc_(?P<slug>[a-z0-9_]+)_(?P<owner>[0-9a-f]{{{_OWNER_HEX}}})_v(?P<version>[0-9]+)\.exr$")


class Name(NamedTuple):
    slug: str
    owner: str
    version: int


def slug(name: str) -> str:
    """A file-name-safe, lower-case form of a matcap's display name."""
    text = re.sub(r"[^a-z0-9]+", "_", name.lower()).strip("_")
    return text[:_MAX_SLUG].strip("_") or "matcap"


def new_owner() -> str:
    """A new owner id: random, so that files made on other machines or in other sessions
    never share one."""
    return secrets.token_hex(_OWNER_HEX // 2)


def owner_of_file(path: str) -> str:
    """The owner id of matcaps installed from a recipe file by the batch command: the same
    for the same file, so a re-run replaces its earlier install."""
    digest = hashlib.sha256(os.path.abspath(path).encode("utf-8", "surrogateescape")).hexdigest()
    return digest[:_OWNER_HEX]


def file_name(slug_text: str, owner: str, version: int) -> str:
    if version < 1:
        raise ValueError(f"version: must be at least 1 (got {version})")
    return f"{PREFIX}{slug_text}_{owner}_v{version:03d}{EXTENSION}"


def live_file_name(run: str, number: int) -> str:
    """The file name of the live viewport's `number`th temporary matcap in the Blender session
    `run` (a new_owner id): a fresh name per update, since Blender caches images by name.
    Never one of a baked version's names (`parse` gives None), and it sorts after Blender's
    own matcaps like those."""
    return f"{PREFIX}live_{run}_{number:06d}{EXTENSION}"


def is_live(name: str) -> bool:
    """Whether `name` is one of the live viewport's temporary matcaps (`live_file_name`)."""
    return _LIVE_PATTERN.match(name) is not None


def parse(name: str) -> Name | None:
    """(slug, owner, version) of a name this add-on generated, else None (names of other
    origin, and those of versions before owners existed, belong to nobody we can prove)."""
    match = _PATTERN.match(name)
    if match is None:
        return None
    return Name(match["slug"], match["owner"], int(match["version"]))


def versions_of(owner: str, names) -> list[str]:
    """The generated names among `names` that belong to `owner`, oldest first."""
    owned = {n for n in names if (p := parse(n)) is not None and p.owner == owner}
    return sorted(owned, key=lambda n: parse(n).version)


def next_file_name(slug_text: str, owner: str, names, floor: int = 0) -> str:
    """A new version's file name: above every version of `owner` in `names` and above `floor`
    (the highest version issued earlier in this session, which may since have been removed but
    is still in Blender's texture cache)."""
    highest = max([floor, *(parse(n).version for n in versions_of(owner, names))])
    return file_name(slug_text, owner, highest + 1)


def removable(owner: str, names, keep, protected) -> list[str]:
    """The versions of `owner` among `names` that may be removed: all but those in `keep`
    and `protected` (what an open scene, a 3D view or a file at its last save points at)."""
    spared = set(keep) | set(protected)
    return [n for n in versions_of(owner, names) if n not in spared]


def owns(owner: str, owner_file: str, owner_session: str, filepath: str, session: str) -> bool:
    """Whether a scene's recorded owner id is still its own: the id was issued for the file
    now open, or, in a file not saved yet, in this session. A copy made by Save As (another
    path), a file copied outside Blender, and a saved startup file (unsaved, another session)
    need a new id at their first bake."""
    if not owner:
        return False
    if owner_file:
        return owner_file == filepath
    return filepath == "" and owner_session == session
