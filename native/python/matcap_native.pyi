"""MatCap Creator's native bake (Rust core, PyO3 bindings).

Recipes are Mappings (or JSON text) as documented in docs/recipe.md: numbers may be numpy
scalars, lists may be tuples or numpy arrays, file paths may be ``os.PathLike``; an object
given as an array, a set, bytes, a container inside itself or nesting deeper than 32 levels
is refused. Errors the user's input or machine causes are ``MatcapError``s, each also the builtin it
would otherwise be: validation errors raise ``RecipeError`` (a ValueError) whose message starts
with the field path (``lights[2].direction: must be non-zero``); file errors raise the
``MatcapFileError`` (an OSError) of the system's error (``MatcapFileNotFoundError``, a
FileNotFoundError; ``MatcapPermissionError``, ...; ``errno`` and ``filename`` set), or
``FileContentError`` when the file was read but its content is at fault, and
``MatcapFileExistsError`` when a file would be replaced without ``overwrite=True``; a backend
that cannot be had here (``backend="gpu"`` without an adapter) raises ``BackendError`` (a
RuntimeError). A fault inside the module (a bug) raises ``InternalError``, a RuntimeError but
no ``MatcapError``, and never a BaseException.

Long work (``bake``, ``bake_to_file``, ``paint``, ``render_preview``) runs on a thread of its
own with the GIL released while the calling thread waits: Ctrl+C stops it within a band of rows
and raises KeyboardInterrupt; ``progress(fraction)`` is called on the calling thread every
50 ms while it runs (an exception it raises stops the work and is raised); ``job`` (a ``Job``)
lets another thread read its progress and cancel it, which raises ``Cancelled``. Stopped work
returns nothing and writes nothing.
"""

from os import PathLike
from typing import Any, Callable, Final, Literal, Mapping, Required, TypedDict, final, overload

import numpy as np
import numpy.typing as npt

__version__: Final[str]
FORMATS: Final[tuple[str, str, str, str]]
MAX_SIZE: Final[int]

Format = Literal["png", "png16", "exr", "exr2"]

class Cancelled(Exception):
    """The work's Job was cancelled (``Job.cancel()``) before it finished: nothing was
    returned or written. Not a ``MatcapError``: a cancel is no error."""

class MatcapError(Exception):
    """What the module raises for the user's input or machine (a bad value, a file, a backend
    this machine lacks); each subclass is also the builtin exception it would otherwise be."""

class RecipeError(MatcapError, ValueError):
    """A value out of its domain, in a recipe, a painting or an argument: the message starts
    with the field's path (``lights[2].direction: must be non-zero``)."""

class BackendError(MatcapError, RuntimeError):
    """What was asked for cannot be had on this machine: no GPU adapter, a lost device."""

class MatcapFileError(MatcapError, OSError):
    """A file could not be read or written: ``errno``, ``strerror`` and ``filename`` as for
    OSError; the subclass of the system's error where there is one."""

class MatcapFileNotFoundError(MatcapFileError, FileNotFoundError): ...

class MatcapFileExistsError(MatcapFileError, FileExistsError):
    """The file exists and the call did not ask to overwrite it."""

class MatcapIsADirectoryError(MatcapFileError, IsADirectoryError): ...
class MatcapNotADirectoryError(MatcapFileError, NotADirectoryError): ...
class MatcapPermissionError(MatcapFileError, PermissionError): ...

class FileContentError(MatcapFileError):
    """A file was read but its content is not what was asked for (damaged, too large, not an
    image or mesh, a pipe or a device): ``filename`` names it and ``strerror`` says what is
    wrong; ``errno`` is None. ``str()`` is ``"filename: strerror"``."""

class InternalError(RuntimeError):
    """A fault inside matcap_native (a bug, never the input's): the call stopped, nothing was
    returned or written, and the module goes on working. Not a ``MatcapError``: a caller that
    reports those to the user lets a bug through, to be seen and reported."""

@final
class Job:
    """A handle on one long call: pass it as ``job=``, then from any thread read
    ``progress`` or ``cancel()`` it; the work stops within a band of rows and raises
    ``Cancelled``."""

    def __init__(self) -> None: ...
    def cancel(self) -> None:
        """Ask the work to stop at its next band of rows."""
    @property
    def cancelled(self) -> bool: ...
    @property
    def progress(self) -> float:
        """The fraction of the work done so far, 0 to 1."""

Progress = Callable[[float], object]

@final
class BakeResult:
    """A baked matcap: float32 arrays of shape (size, size, 3), linear light, row 0 = top,
    read-only."""

    @property
    def size(self) -> int: ...
    @property
    def diffuse(self) -> npt.NDArray[np.float32]:
        """Texture ⊙ (ambient + diffuse light)."""
    @property
    def specular(self) -> npt.NDArray[np.float32]:
        """The untinted specular pass."""
    @property
    def combined(self) -> npt.NDArray[np.float32]:
        """diffuse + specular."""
    @property
    def backend(self) -> str:
        """Who made it: "cpu", "cpu (why not the GPU)" or "gpu: adapter (type, api)"."""
    def save(self, path: str | PathLike[str], format: Format = "png", overwrite: bool = False) -> None:
        """Write atomically as "png" (8-bit sRGB), "png16", "exr" (linear combined) or "exr2"
        (Blender's two-pass diffuse + specular, half float)."""

@final
class Texture:
    """A texture decoded to linear light once, for ``bake(recipe, texture=...)`` to use again
    without decoding: from a float32 (height, width, 3 or 4) array with row 0 = the top (alpha
    ignored; linear, or sRGB-encoded values in [0, 1] with ``srgb``), or from a file."""

    def __new__(cls, pixels: npt.NDArray[np.float32], srgb: bool = False) -> Texture: ...
    @staticmethod
    def load(path: str | PathLike[str]) -> Texture:
        """Decode an image file (PNG/JPEG as sRGB, EXR/HDR linear), once while the file is
        unchanged (a bounded cache, also used for files named in recipes)."""
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...

Backend = Literal["auto", "gpu", "cpu"]
# The Blender whose Workbench a preview matches (render_preview, contact_sheet).
Workbench = Literal["5.0", "4.2"]

def bake(
    recipe: Mapping[str, Any] | str,
    texture: Texture | npt.NDArray[np.float32] | None = None,
    texture_srgb: bool = False,
    backend: Backend = "auto",
    job: Job | None = None,
    progress: Progress | None = None,
) -> BakeResult:
    """Validate and bake a recipe; the GIL is released while baking. ``texture`` (a
    ``Texture``, or a float32 array decoded for this bake only: linear light, or sRGB-encoded
    values in [0, 1] with ``texture_srgb``) replaces the recipe's own texture. Files named in
    the recipe are decoded once while unchanged. ``backend``: "auto" (a hardware GPU for jobs
    large enough to gain, else the CPU; never a software adapter), "gpu" (any adapter,
    RuntimeError where there is none or it fails) or "cpu". On the GPU an adaptive recipe is
    baked at a fixed 16×16. The result's ``backend`` says who made it. ``job`` and ``progress``:
    see the module's notes on long work."""

class BackendInfo(TypedDict):
    backend: Literal["cpu", "gpu"]
    name: str
    type: Literal["cpu", "discrete", "integrated", "virtual", "other"]
    driver: str
    api: str
    hardware: bool

def backends() -> list[BackendInfo]:
    """What can bake here: the CPU, then each GPU adapter found ("type" "cpu" for software
    adapters such as lavapipe, which only "gpu" uses; "hardware" says whether "auto" may)."""

def warm_up(backend: Backend = "auto") -> None:
    """Start opening the GPU device ``backend`` would use on a thread of its own, so that the
    first GPU bake does not wait for it; returns at once."""

def bake_to_file(
    recipe: Mapping[str, Any] | str,
    path: str | PathLike[str],
    format: Format = "png",
    overwrite: bool = False,
    texture: Texture | npt.NDArray[np.float32] | None = None,
    texture_srgb: bool = False,
    backend: Backend = "auto",
    job: Job | None = None,
    progress: Progress | None = None,
) -> str:
    """Validate a recipe and bake it straight into a file on ``backend`` (as for ``bake``), and
    return who made it (as ``BakeResult.backend`` says it): the file
    ``bake(recipe).save(path, format, overwrite)`` writes. On the CPU, and for files over
    4096², a band of rows at a time, without the whole float passes in memory (an 8192²
    two-pass EXR needs tens of MB, not three 805 MB arrays); on the GPU baked whole, then
    written. Written atomically; FileExistsError, before anything is baked, unless
    ``overwrite``. ``texture``, ``texture_srgb``, ``job`` and ``progress`` are as for ``bake``;
    stopped, it leaves no file and an earlier file of that name as it was. The GIL is released
    while baking and writing."""

# (A stub holds only the overloads; the last one is for an `srgb8` known only when run.)
@overload
def paint(
    spec: Mapping[str, Any] | str, srgb8: Literal[False] = False, job: Job | None = None, progress: Progress | None = None
) -> npt.NDArray[np.float32]:
    """Paint a texture (the object under a recipe's ``texture.paint``, docs/painting.md):
    float32 (height, width, 4), linear light, straight alpha, row 0 = top; with ``srgb8``,
    uint8 8-bit sRGB. Errors name the field, e.g. ``shapes[3].radius: ...``; shapes covering
    more than 2³³ canvas pixels in all (each shape's box, summed) are refused. ``job`` and
    ``progress`` as for ``bake``."""
@overload
def paint(
    spec: Mapping[str, Any] | str, srgb8: Literal[True], job: Job | None = None, progress: Progress | None = None
) -> npt.NDArray[np.uint8]: ...
@overload
def paint(
    spec: Mapping[str, Any] | str, srgb8: bool = False, job: Job | None = None, progress: Progress | None = None
) -> npt.NDArray[np.float32] | npt.NDArray[np.uint8]: ...

def save_image(
    image: npt.NDArray[np.float32],
    path: str | PathLike[str],
    format: Literal["png", "png16", "exr"] = "png",
    overwrite: bool = False,
    preview: bool = False,
) -> None:
    """Write a linear float32 (height, width, 3 or 4) image atomically: "png" (8-bit sRGB),
    "png16" or "exr" (linear float). FileExistsError unless ``overwrite``. A ``preview`` PNG
    carries the marker ``is_preview`` finds (a picture drawn with matcaps, not a matcap)."""

def is_preview(path: str | PathLike[str]) -> bool:
    """Whether ``path`` is a PNG that ``save_image(..., preview=True)`` marked; False for any
    other file, and for one that cannot be read."""

def linear_to_srgb(linear: npt.NDArray[np.float32]) -> npt.NDArray[np.float32]:
    """sRGB-encoded display values in [0, 1] of linear light (clamped first), as a new
    float32 array of the same shape."""

def default_recipe() -> str:
    """The default recipe (what ``{}`` means) as JSON text, version 1."""

def normalize_recipe(recipe: Mapping[str, Any] | str) -> str:
    """Validate a recipe and return it as JSON text with every default filled in, written as
    the oldest version that holds the fields it uses (docs/recipe.md, Versions): version 1,
    byte for byte as before, unless a newer field is used (a point light's
    ``"falloff": "inverse_square"``: version 2), and a newer field only where it is not its
    default. Any version this build reads may be given, whatever fields it uses; a newer one
    is refused by its version (ValueError ``version: the recipe is version 3, ...``)."""

def read_recipe(path: str | PathLike[str]) -> str:
    """Read and validate a recipe file, resolving relative texture paths against its folder;
    returns JSON text, written as ``normalize_recipe`` writes it."""

def environment_warnings(path: str | PathLike[str]) -> tuple[str, ...]:
    """Load an environment image (a recipe's ``environment.image``) as a bake would, leaving it
    cached for the bake, and return what is accepted but worth telling the user (an image
    that is not 2:1). Raises as a bake would for a missing or unreadable image."""

def set_worlds_folder(folder: str | PathLike[str] | None) -> None:
    """Find the world HDRIs that recipes name (``environment.world``, such as "forest.exr",
    matched in any case) in ``folder`` from now on: Blender's bundled studio-light worlds,
    which the add-on gives as it starts. ``None`` (the default at import) finds them nowhere,
    and such a recipe is refused by name."""

def world_names() -> list[str]:
    """The world HDRIs' file names (.exr, .hdr) in the folder ``set_worlds_folder`` gave,
    sorted; none where there is none or it cannot be read."""

Matrix4 = npt.ArrayLike
"""A row-major 4×4 (a numpy array, nested sequences, Blender's ``mathutils.Matrix``)."""

@final
class Mesh:
    """A triangle mesh in world space (Blender's +Z up): float32 (N, 3) positions and unit
    normals, uint32 (M, 3) indices. From ``load_mesh``, or from arrays (normals None: computed,
    area-weighted); coordinates must be finite and within ±1e12, indices within the vertices."""

    def __new__(cls, positions: npt.ArrayLike, normals: npt.ArrayLike | None, indices: npt.ArrayLike) -> Mesh: ...
    @property
    def positions(self) -> npt.NDArray[np.float32]: ...
    @property
    def normals(self) -> npt.NDArray[np.float32]: ...
    @property
    def indices(self) -> npt.NDArray[np.uint32]: ...

MeshLike = Mesh | tuple[npt.ArrayLike, npt.ArrayLike | None, npt.ArrayLike]
"""A Mesh, or a (positions, normals, indices) tuple of arrays."""

class MeshEntry(TypedDict, total=False):
    """One placed mesh: ``matrix`` maps object → world (default identity), ``base_color``
    tints its diffuse pass, ``shading`` "flat" draws each triangle with its face's normal."""

    mesh: Required[MeshLike]
    matrix: Matrix4
    base_color: tuple[float, float, float]
    shading: Literal["smooth", "flat"]

def load_mesh(path: str | PathLike[str]) -> Mesh:
    """Read a glTF 2.0 (.gltf with its buffers, .glb) or Wavefront .obj file: every mesh of the
    scene in world space, converted to Blender's +Z up as its importers do; normals computed
    (area-weighted) where the file has none. The GIL is released while reading."""

def render_preview(
    meshes: MeshLike | MeshEntry | list[MeshLike | MeshEntry],
    matcap: BakeResult | str | PathLike[str],
    view: Matrix4,
    projection: Matrix4,
    size: tuple[int, int] = (512, 512),
    base_color: tuple[float, float, float] = (0.8, 0.8, 0.8),
    background: tuple[float, float, float, float] = (0.05, 0.05, 0.05, 1.0),
    flip: bool = False,
    samples: int = 1,
    backend: Backend = "auto",
    report_backend: bool = False,
    job: Job | None = None,
    progress: Progress | None = None,
    workbench: Workbench = "5.0",
) -> npt.NDArray[np.float32] | tuple[npt.NDArray[np.float32], str]:
    """Draw meshes with a matcap as Blender's Workbench does (docs/preview.md), with no GL
    context, on ``backend`` (as for ``bake``; "auto" takes a hardware GPU for pictures of at
    least 2²⁰ samples): float32 (height, width, 4), linear, straight alpha, row 0 = top; with
    ``report_backend``, (that, who drew it, as ``BakeResult.backend`` says it). ``matcap`` is a
    bake or a PNG / EXR / Blender two-pass EXR file; ``view`` maps world → camera and
    ``projection`` camera → OpenGL clip (as ``Object.calc_matrix_camera`` returns it);
    ``samples`` sub-samples per axis (1 to 8) anti-alias. ``base_color`` is for entries without
    their own. ``job`` and ``progress`` as for ``bake``. ``workbench`` names the Blender whose
    Workbench to match: "4.2" looks perspective matcaps up through the incident vector of
    4.2 LTS and 4.3, "5.0" through that of 4.4 and later. Save with ``save_image``."""

def frame(
    mesh: MeshLike, size: tuple[int, int] = (512, 512), direction: tuple[float, float, float] = (0.0, -1.0, 0.0)
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """A view and projection (row-major 4×4s) of Blender's default perspective lens that frame
    ``mesh`` in an image of ``size``, looking from ``direction`` (from the mesh's centre towards
    the camera; the default is Blender's front view), world Z up."""

def contact_sheet(
    mesh: MeshLike | MeshEntry,
    matcaps: list[BakeResult | str | PathLike[str]],
    labels: list[str] | None = None,
    view: Matrix4 | None = None,
    projection: Matrix4 | None = None,
    cell: tuple[int, int] = (256, 256),
    columns: int | None = None,
    base_color: tuple[float, float, float] = (0.8, 0.8, 0.8),
    background: tuple[float, float, float, float] = (0.05, 0.05, 0.05, 1.0),
    flip: bool = False,
    samples: int = 1,
    workbench: Workbench = "5.0",
    job: Job | None = None,
    progress: Progress | None = None,
) -> npt.NDArray[np.float32]:
    """One mesh drawn with each matcap in a grid of ``cell``-sized pictures, each labelled (by
    default a file's name, or "bake N") in a strip under it: float32 (height, width, 4), linear,
    straight alpha, row 0 = top. ``columns`` defaults to as square a grid as the count allows;
    without ``view`` and ``projection`` the mesh is framed from the front (``frame``).
    ``workbench`` as for ``render_preview``; ``job`` and ``progress`` as for ``bake``."""
