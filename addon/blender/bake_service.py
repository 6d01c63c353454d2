"""From a scene to a bake: the scene's recipe and texture, the bake, the install. The one
place the operators, the live preview and the live viewport get them from,
so that none of them imports another (data flows properties → recipe → bake → install)."""

import bpy
import matcap_native

from ..core import bake_worker, image_pixels, recipe_convert
from ..core.native_errors import NATIVE_ERRORS
from . import changes, preferences, properties, studio


def settings_of(scene):
    """The scene's settings. Every property's default is the default recipe's value; only
    the light list cannot have a default, so the default lights are added on first use, and
    a size and sample count still at their defaults take the preferences' values then."""
    settings = scene.matcap_creator
    if not settings.initialized:
        settings.version = recipe_convert.SETTINGS_VERSION
        recipe_convert.add_lights(settings, properties.DEFAULT["lights"])
        prefs = preferences.get()
        if settings.size == properties.DEFAULT["size"]:
            settings.size = prefs.default_size
        if (settings.sampling, settings.samples) == (properties.DEFAULT_SAMPLING, properties.FIXED_SAMPLES):
            settings.sampling, settings.samples = prefs.default_sampling, prefs.default_samples
        settings.initialized = True
    return settings


def recipe_for_file(scene) -> dict:
    """The scene's recipe as a recipe file holds it (an Image texture as its file's path)."""
    return recipe_convert.to_recipe(settings_of(scene), bpy.path.abspath)


def recipe_for_bake(scene) -> dict:
    """The recipe to bake: as `recipe_for_file`, but an Image texture is left to `texture_of`."""
    return recipe_convert.to_recipe(settings_of(scene), bpy.path.abspath, image_as_file=False)


def environment_notes(scene) -> list[str]:
    """What to tell the user of the scene's environment image (one that is not 2:1 is read as
    equirectangular all the same: `matcap_native.environment_warnings`); none where it has no
    image file (Blender's own worlds are 2:1), or one the bake itself refuses, naming it."""
    image = (recipe_for_bake(scene).get("environment") or {}).get("image")
    try:
        return matcap_native.environment_warnings(image) if image else []
    except NATIVE_ERRORS:
        return []


def texture_of(scene) -> dict:
    """`matcap_native.bake`'s texture keywords: an Image texture's pixels as Blender holds
    them (unsaved painting included), decoded once into a `matcap_native.Texture` that bakes
    may share; none for the other sources."""
    settings = settings_of(scene)
    if settings.texture_source != "IMAGE":
        return {}
    pixels = image_pixels.bake_arguments(settings.image)
    return {"texture": matcap_native.Texture(pixels["texture"], srgb=pixels["texture_srgb"])}


# The operators take what they need of the preferences from here: importing preferences in an
# operator module made Blender 4.2's bpy module crash at exit, in a Python class's free after
# Python had finalised (caught by tests/test_ownership.py's second process).


def backend() -> str:
    """The preferences' backend, as `matcap_native` names it, for callers that draw as well as
    bake."""
    return preferences.backend()


def export_folder() -> str:
    """The folder an export is offered in (`preferences.output_folder`)."""
    return preferences.output_folder()


def prepare_bake(scene):
    """The bake of the scene's recipe at its output settings, read from bpy now and run later
    on any thread: `run(job=None)` returns the BakeResult (as `matcap_native.bake`, with its
    job) and raises what `native_errors.NATIVE_ERRORS` lists."""
    recipe, keywords = recipe_for_bake(scene), {"backend": preferences.backend(), **texture_of(scene)}
    return lambda job=None: matcap_native.bake(recipe, job=job, **keywords)


def bake_scene(scene):
    """Bake the scene's recipe at its output settings now (`prepare_bake`, run here). Raises what
    `native_errors.NATIVE_ERRORS` lists."""
    return prepare_bake(scene)()


def prepare_export(scene, path: str, format: str, overwrite: bool):
    """The export of the scene's recipe straight into the file `path` as `format` on the
    preferences' backend (from the CPU a band of rows at a time: the whole float passes are
    never in memory), read from bpy now and run later on any thread: `run(job=None)` raises
    `native_errors.NATIVE_ERRORS` (FileExistsError for an existing file unless `overwrite`;
    cancelled, it leaves no file and an earlier one as it was)."""
    recipe, keywords = recipe_for_bake(scene), {"backend": preferences.backend(), **texture_of(scene)}
    return lambda job=None: matcap_native.bake_to_file(recipe, path, format, overwrite=overwrite, job=job, **keywords)


def prepare_install(scene):
    """The bake of the scene's recipe at its output settings straight into the file of the
    next version of the scene's own studio light (a two-pass EXR in the user folder, a band
    of rows at a time: the float passes never reach Python), read from bpy now and run later
    on any thread. Returns `(path, run)`: `run(job=None)` writes the file (cancelled, it
    leaves none) and raises what `native_errors.NATIVE_ERRORS` lists; then
    `install_file(scene, path)` shows it."""
    recipe, keywords = recipe_for_bake(scene), {"backend": preferences.backend(), **texture_of(scene)}
    path = studio.new_file(settings_of(scene).name, studio.owner_of(scene, create=True))
    return path, lambda job=None: matcap_native.bake_to_file(recipe, path, "exr2", job=job, **keywords)


def install_file(scene, path: str) -> str:
    """Install the file `prepare_install` wrote as the scene's studio light (shown in `scene`
    and the 3D views that show a matcap); records and returns its name. Raises
    `native_errors.NATIVE_OR_FILE_ERRORS`."""
    return studio.install_file(path, studio.owner_of(scene, create=True), scene)


class BackgroundBake:
    """The scene's recipe baked on a worker thread whenever it or the texture changes, the
    newest only (bake_worker); the texture's pixels are read and decoded when they change,
    not with each recipe. `then(result)`, if given, runs on the worker thread after the bake
    (the live viewport writes its file there) and its value is what `take` returns."""

    def __init__(self, thread_name: str, then=None):
        self._baker = bake_worker.LatestOnlyBaker(self._bake, thread_name)
        self._then = then
        self._submitted = None
        # (texture key, bake keywords) of the decoded texture the bakes share.
        self._texture = None

    def _bake(self, recipe, **keywords):
        result = matcap_native.bake(recipe, **keywords)
        return result if self._then is None else self._then(result)

    def submit(self, scene, recipe: dict) -> None:
        """Bake `recipe` with the scene's texture unless that is what was submitted last.
        Raises ValueError when the texture cannot be read."""
        key = (recipe, changes.texture_key(scene))
        if key == self._submitted:
            return
        # An edited Image too large for the timer to hash is read again each time.
        if self._texture is None or self._texture[0] != key[1] or changes.unhashed_edit(scene):
            self._texture = (key[1], texture_of(scene))
        # (The backend is read here: the worker thread must not touch bpy.)
        self._baker.submit(recipe, {**self._texture[1], "backend": preferences.backend()})
        self._submitted = key

    def forget(self) -> None:
        """Bake the next recipe submitted even if it looks unchanged, its texture read again."""
        self._submitted = self._texture = None

    def busy(self) -> bool:
        return self._baker.busy()

    def take(self):
        """The newest finished bake's result (or `then`'s value), or the error
        it raised, once; else None."""
        finished = self._baker.take()
        return None if finished is None else finished[1]

    def wait(self) -> None:
        """Let a bake under way finish (its result is dropped)."""
        self._baker.wait()
        self._baker.take()
