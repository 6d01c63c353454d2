"""The batch command:

    blender --background --command matcap_creator bake RECIPE.json... --out DIR
            [--size N] [--format png|png16|exr|exr2] [--overwrite] [--install]
    blender --background --command matcap_creator presets --out DIR [same options]
    blender --background --command matcap_creator contact-sheet --mesh MESH --matcaps FILE_OR_DIR...
            --out IMAGE [--cell N] [--overwrite]

`--preview MESH` (bake and presets) also writes `<name>_preview.png` beside each matcap: the
mesh (glTF or OBJ) drawn with it as Workbench would, natively (docs/preview.md). Previews and
sheets are marked as such, and a folder given to contact-sheet yields each matcap once, no
previews.

One line per recipe (and its progress every 2 s while a large one bakes), then a summary; exit
code 0, or 1 with a clear message for each failed recipe (the others still finish). Ctrl+C
(SIGINT) stops the bake under way within a band of rows, leaves no partial file (an earlier file
of that name as it was), skips the rest and exits with 130; SIGTERM does the same and exits with
143. A run first removes the temporary files (`.NAME.XXXXXX.part`) that an earlier run, killed
outright, left of the outputs it writes. An unusable --out folder, two recipes that would write
the same file (same name, different folders), or an output that is one of the run's inputs (a
recipe or preset file, a texture or environment image a recipe names, the mesh, a matcap of the
contact sheet) stops the batch before anything is written. Every name and path is printed with
its control characters escaped (`shown`). `--help` prints the help and returns 0, bad arguments
return 1: never SystemExit, which would escape Blender's command callback."""

import argparse
import contextlib
import json
import os
import re
import signal
import stat
import sys
import time
import unicodedata

import matcap_native

from ..blender import mesh_arrays
from ..core import naming
from ..core.files import EXTENSIONS
from ..core.native_errors import NATIVE_ERRORS, NATIVE_OR_FILE_ERRORS, message
from ..core.presets import read_preset

# Characters a terminal acts on rather than shows (controls: ESC sequences, carriage return,
# newline), that reorder or hide text (format characters: bidirectional overrides), that break
# a line, and the lone surrogates that stand for the bytes of a file name that is not UTF-8.
_HIDDEN_CATEGORIES = frozenset({"Cc", "Cf", "Zl", "Zp", "Cs"})


def shown(text) -> str:
    """`text` (a name, a path, a message naming one) as the batch prints it: what
    `_HIDDEN_CATEGORIES` lists escaped as Python writes it (`\\n`, `\\x1b`, `\\u202e`,
    `\\udcff`), so that a recipe named to clear the screen or fake a line prints as one line
    of plain text; the rest as it is, backslashes included (Windows paths)."""
    text = os.fsdecode(text) if isinstance(text, bytes) else str(text)
    if text.isprintable():
        return text
    return "".join(repr(c)[1:-1] if unicodedata.category(c) in _HIDDEN_CATEGORIES else c for c in text)


class _Exit(Exception):
    """argparse is done (`--help`) or failed: `status` is the exit code for `execute` to return."""

    def __init__(self, status):
        super().__init__(status)
        self.status = status


class _Parser(argparse.ArgumentParser):
    # argparse exits through SystemExit, which would escape Blender's command callback.
    def exit(self, status=0, message=None):
        if message:
            print(message, end="", file=sys.stderr)
        raise _Exit(status)

    def error(self, message):
        raise ValueError(message)


def _whole(lo: int, hi: int):
    """An argparse type: a whole number in lo..hi, refused in the recipe's words."""

    def whole(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = None
        if value is None or not lo <= value <= hi:
            raise argparse.ArgumentTypeError(f"must be a whole number between {lo} and {hi} (got {text!r})")
        return value

    return whole


def _one_of(words):
    """An argparse type: one of `words`, refused as the native layer refuses a word. (argparse's
    own `choices` message changes between Python versions.)"""

    def word(text: str) -> str:
        if text not in words:
            listed = ", ".join(f'"{w}"' for w in words[:-1]) + f' or "{words[-1]}"'
            raise argparse.ArgumentTypeError(f"must be {listed} (got {text!r})")
        return text

    return word


def parser() -> argparse.ArgumentParser:
    p = _Parser(prog="blender --background --command matcap_creator", description="Bake matcaps from recipe files.")
    commands = p.add_subparsers(dest="command", required=True)
    bake = commands.add_parser("bake", help="bake recipe files")
    bake.add_argument("recipes", nargs="+", help="recipe JSON files (docs/recipe.md)")
    presets = commands.add_parser("presets", help="bake every preset (shipped and the user's)")
    formats = sorted(EXTENSIONS)
    for command in (bake, presets):
        command.add_argument("--out", required=True, help="output folder (created if missing)")
        command.add_argument("--size", type=_whole(1, matcap_native.MAX_SIZE), help="override each recipe's size")
        command.add_argument("--format", type=_one_of(formats), metavar="|".join(formats), default="exr2", help="file format (default: Blender two-pass EXR)")
        command.add_argument("--overwrite", action="store_true", help="replace existing output files")
        command.add_argument("--install", action="store_true", help="also install each as a studio light")
        command.add_argument("--preview", metavar="MESH", help="also draw this glTF/OBJ mesh with each matcap")
        command.add_argument("--backend", type=_one_of(("auto", "gpu", "cpu")), metavar="auto|gpu|cpu", default="auto",
                             help="where to bake and draw: auto (a hardware GPU for large jobs, else the CPU), "
                             "gpu (any adapter; an error without one) or cpu (docs/gpu.md)")
    sheet = commands.add_parser("contact-sheet", help="one mesh with many matcaps in a labelled grid")
    sheet.add_argument("--mesh", required=True, help="a glTF (.gltf, .glb) or OBJ file")
    sheet.add_argument("--matcaps", nargs="+", required=True, help="matcap files, or folders of them")
    sheet.add_argument("--out", required=True, help="the sheet to write: a .png or .exr file")
    sheet.add_argument("--cell", type=_whole(1, matcap_native.MAX_SIZE), default=256, help="each picture's size in pixels (default 256)")
    sheet.add_argument("--overwrite", action="store_true", help="replace an existing output file")
    return p


# The matcap files a folder given to contact-sheet contributes, by extension.
MATCAP_EXTENSIONS = (".exr", ".png", ".jpg", ".jpeg", ".hdr", ".tif", ".tiff")
# The end of the name `--preview` gives each matcap's preview picture.
_PICTURE_SUFFIX = "_preview.png"
PICTURE_SIZE = 512


class _MeshPicture:
    """A mesh to draw beside each baked matcap, framed from the front once, on `backend`."""

    def __init__(self, path: str, backend: str):
        self.backend = backend
        self.mesh = matcap_native.load_mesh(path)
        self.view, self.projection = matcap_native.frame(self.mesh, (PICTURE_SIZE, PICTURE_SIZE))

    @staticmethod
    def target(matcap_path: str) -> str:
        """The picture drawn with the matcap file `matcap_path`: `<name>_preview.png` beside it."""
        return os.path.splitext(matcap_path)[0] + "_preview.png"

    def draw(self, bake, matcap_path: str) -> str:
        """Draw the mesh with `bake`, the matcap just written into `matcap_path`, into its
        `target` (replaced: it belongs to that matcap)."""
        image = matcap_native.render_preview(
            self.mesh, bake, self.view, self.projection, size=(PICTURE_SIZE, PICTURE_SIZE), samples=2,
            backend=self.backend, workbench=mesh_arrays.WORKBENCH,
        )
        target = self.target(matcap_path)
        matcap_native.save_image(image, target, "png", overwrite=True, preview=True)
        return target


def _not_regular(path: str, what: str) -> str | None:
    """Why `path` is not opened as the run's `what` ("matcap", "mesh"): a FIFO, a device or a
    socket, whose open or read can wait forever, out of reach of Ctrl+C (the native loaders
    refuse them too, in these words). None for anything else, a missing file included: its
    loader says what is wrong with it."""
    try:
        mode = os.stat(path).st_mode
    except (OSError, ValueError):
        return None
    kinds = ((stat.S_ISFIFO, "a pipe (FIFO)"), (stat.S_ISCHR, "a device"), (stat.S_ISBLK, "a device"),
             (stat.S_ISSOCK, "a socket"))
    for is_kind, kind in kinds:
        if is_kind(mode):
            return f"cannot open the {what}: it is {kind}"
    return None


def _matcap_files(folder: str) -> list[str]:
    """The matcap files of a folder given to contact-sheet, sorted: regular files only (through
    symlinks), so that a FIFO or a device in it is never opened; no previews (`*_preview.png`,
    or a file carrying the preview marker, `matcap_native.is_preview`); and one file per stem,
    the first of `MATCAP_EXTENSIONS`' order (`bake --format exr2` and `png` of one recipe: its
    two-pass EXR)."""
    by_stem = {}
    with os.scandir(folder) as entries:
        for entry in entries:
            stem, extension = os.path.splitext(entry.name)
            extension = extension.lower()
            if extension not in MATCAP_EXTENSIONS or entry.name.lower().endswith(_PICTURE_SUFFIX) or not entry.is_file():
                continue
            by_stem.setdefault(stem, []).append((MATCAP_EXTENSIONS.index(extension), entry.path))
    chosen = (min(found)[1] for found in by_stem.values())
    return sorted(path for path in chosen if not matcap_native.is_preview(path))


def _outputs_over_inputs(outputs, inputs) -> list[str]:
    """A message for each of `outputs` (paths the run would write) that is the same file, as
    os.path.samefile tells (links, other spellings, case-insensitive folders), as one of
    `inputs` ((path, what it is) pairs): writing it would replace what the run reads."""
    read = {}
    for path, what in inputs:
        try:
            found = os.stat(path)
        except (OSError, ValueError):
            continue
        read.setdefault((found.st_dev, found.st_ino), (path, what))
    problems = []
    for path in outputs:
        try:
            found = os.stat(path)
        except (OSError, ValueError):
            continue
        if (found.st_dev, found.st_ino) in read:
            source, what = read[(found.st_dev, found.st_ino)]
            problems.append(f"--out: {shown(path)} would replace {shown(source)}, {what}; nothing was written")
    return problems


# The temporary file the native writer writes an output through (native/core/src/files.rs,
# `write_atomic`): `.<file name>.` then six random letters or digits, then `.part`.
_PARTIAL_FILE = re.compile(r"\.(.+)\.[A-Za-z0-9]{6}\.part", re.DOTALL)
# The most of an output's name (UTF-8 bytes) that its temporary file's name carries: the native
# writer cuts longer names, at a character, so that ".NAME.XXXXXX.part" fits a file system's
# 255 bytes.
_TEMPORARY_NAME_BYTES = 255 - len("..XXXXXX.part")


def _temporary_stem(name: str) -> str:
    """The NAME that the native writer puts in the temporary file of an output called `name`:
    the name as UTF-8 (bytes that are not, as U+FFFD), cut to `_TEMPORARY_NAME_BYTES` at a
    character."""
    utf8 = os.fsencode(name).decode("utf-8", "replace").encode()
    return utf8[:_TEMPORARY_NAME_BYTES].decode("utf-8", "ignore")


def _remove_partial_files(outputs) -> None:
    """Remove the temporary files that a run killed outright (SIGKILL, a power cut) left of
    any of `outputs`: no running write of this run can be among them, and nothing else is
    named so (two names alike in their first `_TEMPORARY_NAME_BYTES` bytes share their
    temporary files' names). A run writing the same outputs at the same time is not supported:
    its write would fail."""
    names = {}
    for path in outputs:
        names.setdefault(os.path.dirname(path), set()).add(_temporary_stem(os.path.basename(path)))
    for folder, outputs_there in names.items():
        try:
            with os.scandir(folder or ".") as entries:
                left = [e for e in entries if e.is_file(follow_symlinks=False)
                        and (match := _PARTIAL_FILE.fullmatch(e.name)) and match.group(1) in outputs_there]
        except OSError:
            continue  # a folder the run cannot list it cannot write to either: the write says so
        for entry in left:
            path = os.path.join(folder, entry.name)
            try:
                os.remove(path)
            except OSError as error:
                print(f"matcap_creator: cannot remove {shown(path)}, left by an earlier run: "
                      f"{error.strerror or error}", file=sys.stderr, flush=True)
            else:
                print(f"matcap_creator: removed {shown(path)}, left by an earlier run", file=sys.stdout, flush=True)


@contextlib.contextmanager
def _in_command_line_words(path: str):
    """A write refused because `path` exists, told as the command line has it: the native
    message names the keyword argument `overwrite=True`, where the batch has --overwrite."""
    try:
        yield
    except matcap_native.MatcapFileExistsError:
        raise matcap_native.MatcapFileExistsError(f"{path}: already exists (pass --overwrite to replace it)") from None


def contact_sheet(args) -> int:
    """The contact-sheet command: exit 0, 1 naming the file at fault, or 130 (SIGINT) or 143
    (SIGTERM) with nothing written."""
    err = sys.stderr
    paths = []
    for given in args.matcaps:
        if os.path.isdir(given):
            found = _matcap_files(given)
            if not found:
                print(f"matcap_creator: --matcaps {shown(given)}: no matcap files in the folder", file=err)
                return 1
            paths.extend(found)
        else:
            problem = _not_regular(given, "matcap")
            if problem:
                print(f"matcap_creator: --matcaps {shown(given)}: {problem}", file=err)
                return 1
            paths.append(given)
    formats = {".png": "png", ".exr": "exr"}
    extension = os.path.splitext(args.out)[1].lower()
    if extension not in formats:
        print(f"matcap_creator: --out {shown(args.out)}: must end in .png or .exr", file=err)
        return 1
    problems = _outputs_over_inputs([args.out], [(args.mesh, "the --mesh mesh"), *((p, "a matcap") for p in paths)])
    for problem in problems:
        print(f"matcap_creator: {problem}", file=err)
    if problems:
        return 1
    problem = _not_regular(args.mesh, "mesh")
    if problem:
        print(f"matcap_creator: --mesh: {shown(args.mesh)}: {problem}", file=err)
        return 1
    try:
        mesh = matcap_native.load_mesh(args.mesh)
    except NATIVE_ERRORS as error:
        print(f"matcap_creator: --mesh: {shown(message(error))}", file=err)
        return 1
    _remove_partial_files([args.out])
    try:
        with _interruptible():
            sheet = matcap_native.contact_sheet(
                mesh, paths, cell=(args.cell, args.cell), samples=2, workbench=mesh_arrays.WORKBENCH
            )
            with _in_command_line_words(args.out):
                matcap_native.save_image(sheet, args.out, formats[extension], overwrite=args.overwrite, preview=True)
    except NATIVE_ERRORS as error:
        print(f"matcap_creator: {shown(message(error))}", file=err)
        return 1
    except KeyboardInterrupt as stop:
        word, status = _stopped(stop)
        print(f"matcap_creator: {word}: nothing written", file=err, flush=True)
        return status
    print(f"{len(paths)} matcaps → {shown(args.out)} ({sheet.shape[1]}×{sheet.shape[0]})", file=sys.stdout)
    return 0


def _read_recipe_file(path: str) -> dict:
    return json.loads(matcap_native.read_recipe(path))


def _read_preset(path: str) -> dict:
    try:
        text = read_preset(path)
    except SyntaxError as error:
        # A user's preset file that is not Python: that preset fails, the others bake.
        raise matcap_native.RecipeError(f"{path}: not a MatCap Creator preset ({error.msg})") from None
    return json.loads(matcap_native.normalize_recipe(text))


def file_stem(path: str) -> str:
    return os.path.splitext(os.path.basename(path))[0]


def _target(args, path, name_of) -> tuple[str, str]:
    """The name and output file of the recipe file `path`."""
    stem = name_of(path)
    return stem, os.path.join(args.out, stem + EXTENSIONS[args.format])


def _outputs(args, target: str) -> list[str]:
    """The files the run writes in --out for the recipe whose matcap is `target`."""
    return [target, _MeshPicture.target(target)] if args.preview else [target]


def _collisions(args, paths, name_of) -> list[str]:
    """A message for each recipe file whose output file (a matcap, a preview) an earlier one of
    `paths` writes too."""
    first = {}
    clashes = []
    for path in paths:
        for target in _outputs(args, _target(args, path, name_of)[1]):
            key = target.casefold()  # macOS and Windows folders ignore case
            if key in first:
                clashes.append(f"{shown(first[key])} and {shown(path)} would both write {shown(target)}")
            else:
                first[key] = path
    return clashes


# What the images a recipe reads are, by the field that names them.
_IMAGE_FIELDS = (
    (("texture", "image"), "the texture"),
    (("texture", "paint", "image"), "the painting's background image"),
    (("environment", "image"), "the environment image"),
)


def _images_read(recipe: dict, path: str):
    """(file, what it is) for each image file `recipe`, read from `path`, names."""
    for fields, what in _IMAGE_FIELDS:
        value = recipe
        for field in fields:
            value = value.get(field) if isinstance(value, dict) else None
        if isinstance(value, str):
            yield value, f"{what} of {path}"


def _out_folder_problem(path: str):
    """Why the output folder `path` can't be used (None once it exists)."""
    if os.path.exists(path) and not os.path.isdir(path):
        return "is a file, not a folder"
    try:
        os.makedirs(path, exist_ok=True)
    except OSError as error:
        return f"cannot create the folder: {error.strerror or error}"
    return None


# Seconds between progress lines of one recipe's bake.
PROGRESS_EVERY_S = 2.0


class _Terminated(KeyboardInterrupt):
    """SIGTERM, raised as Ctrl+C's KeyboardInterrupt is, so that it stops the work the same way:
    the native call polls Python's signal handlers and cancels on the exception."""


def _terminate(signum, frame):
    raise _Terminated()


def _stopped(stop: KeyboardInterrupt) -> tuple[str, int]:
    """The word for a stop and the exit code: 128 + the signal's number, as a shell reports a
    command its signal ended."""
    return ("terminated", 128 + signal.SIGTERM) if isinstance(stop, _Terminated) else ("interrupted", 128 + signal.SIGINT)


@contextlib.contextmanager
def _interruptible():
    """Ctrl+C raises KeyboardInterrupt while the batch runs, and SIGTERM `_Terminated`:
    `blender --background` installs a SIGINT handler of its own, which the native bakes would
    never see, and SIGTERM's default would end the process at once, leaving the temporary file
    of the output being written. Blender's handlers are put back after (one set outside Python
    cannot be, and leaves the default: the command is Blender's last act)."""
    handlers = {signal.SIGINT: signal.default_int_handler, signal.SIGTERM: _terminate}
    previous = {number: signal.getsignal(number) for number in handlers}
    for number, handler in handlers.items():
        signal.signal(number, handler)
    try:
        yield
    finally:
        for number, handler in previous.items():
            signal.signal(number, signal.SIG_DFL if handler is None else handler)


def _progress_lines(label: str, out):
    """A `progress` callback printing `label: NN%` every PROGRESS_EVERY_S while a bake runs."""
    last = time.perf_counter()

    def report(fraction: float) -> None:
        nonlocal last
        now = time.perf_counter()
        if now - last >= PROGRESS_EVERY_S:
            last = now
            print(f"{label}: {fraction:.0%}", file=out, flush=True)

    return report


def _recipe_to_bake(args, path, read):
    """The recipe of the file `path` as the batch bakes it, or the error that reading it
    raised (that recipe fails alone, in its turn)."""
    problem = _not_regular(path, "recipe")
    if problem:
        return OSError(f"{path}: {problem}")
    try:
        recipe = read(path)
    except NATIVE_OR_FILE_ERRORS as error:
        return error
    if args.size is not None:
        recipe["size"] = args.size
    return recipe


def _bake_kept(recipe: dict, target: str, args, progress):
    """Bake `recipe` once and write it into `target` as `args.format`, keeping the bake for
    the install and the preview to use rather than baking again or reading the file back (so
    the whole float passes are in memory, where the plain batch streams them into the file).
    An existing file is refused before anything is baked, as `bake_to_file` refuses it."""
    if not args.overwrite and os.path.lexists(target):
        raise matcap_native.MatcapFileExistsError(f"{target}: already exists")
    bake = matcap_native.bake(recipe, backend=args.backend, progress=progress)
    bake.save(target, args.format, overwrite=args.overwrite)
    return bake


def bake_files(args, paths, read, install=None, name_of=file_stem, kind="the recipe file") -> int:
    """Bake each file of `paths` (its recipe from `read(path)`, its output named
    `name_of(path)`, `kind` naming what it is in messages) with parsed `args`, once each:
    straight into its file (the whole float passes of an 8192² bake are never in memory), or,
    with an install or a preview to make from it, in memory (`_bake_kept`);
    `install(bake, name, path)` registers a studio light from the BakeResult `bake`."""
    out, err = sys.stdout, sys.stderr
    # Checked before anything is written: with --overwrite the second would replace the
    # first's output, without it the batch would stop half done.
    clashes = _collisions(args, paths, name_of)
    for clash in clashes:
        print(f"matcap_creator: {clash}", file=err)
    if clashes:
        return 1
    # Every recipe is read before any is baked: an output must replace none of the files the
    # run reads, a later recipe's texture included.
    recipes = [(path, *_target(args, path, name_of), _recipe_to_bake(args, path, read)) for path in paths]
    outputs = [o for _, _, target, recipe in recipes if isinstance(recipe, dict) for o in _outputs(args, target)]
    inputs = [(path, kind) for path in paths]
    inputs += [image for path, _, _, recipe in recipes if isinstance(recipe, dict) for image in _images_read(recipe, path)]
    inputs += [(args.preview, "the --preview mesh")] if args.preview else []
    problems = _outputs_over_inputs(outputs, inputs)
    for problem in problems:
        print(f"matcap_creator: {problem}", file=err)
    if problems:
        return 1
    problem = _out_folder_problem(args.out)
    if problem:
        print(f"matcap_creator: --out {shown(args.out)}: {problem}", file=err)
        return 1
    preview = None
    if args.preview:
        problem = _not_regular(args.preview, "mesh")
        try:
            if problem:
                raise OSError(f"{args.preview}: {problem}")
            preview = _MeshPicture(args.preview, args.backend)
        except NATIVE_OR_FILE_ERRORS as error:
            print(f"matcap_creator: --preview: {shown(message(error))}", file=err)
            return 1
    _remove_partial_files(outputs)
    failures = written = 0
    total = len(recipes)
    began = time.perf_counter()
    # Where a stop (Ctrl+C, SIGTERM) finds the run: the recipe under way, and whether its
    # matcap is written (a stop while its preview is drawn or it is installed).
    i, path, target, wrote_it = 0, "", "", False
    try:
        with _interruptible():
            for i, (path, stem, target, recipe) in enumerate(recipes, 1):
                wrote_it = False
                label = f"[{i}/{total}] {shown(path)}"
                start = time.perf_counter()
                try:
                    if not isinstance(recipe, dict):
                        raise recipe  # why it could not be read, told in its turn
                    image = (recipe.get("environment") or {}).get("image")
                    for note in matcap_native.environment_warnings(image) if image else ():
                        print(f"{label}: warning: {shown(note)}", file=err, flush=True)
                    progress = _progress_lines(label, out)
                    bake = None
                    with _in_command_line_words(target):
                        if install is None and preview is None:
                            made_by = matcap_native.bake_to_file(recipe, target, args.format, overwrite=args.overwrite,
                                                                 backend=args.backend, progress=progress)
                        else:
                            bake = _bake_kept(recipe, target, args, progress)
                            made_by = bake.backend
                    written += 1
                    wrote_it = True
                    notes = f", {shown(made_by)}"
                    notes += f", installed as {shown(install(bake, stem, path))}" if install else ""
                    if preview is not None:
                        notes += f", preview {shown(preview.draw(bake, target))}"
                except NATIVE_OR_FILE_ERRORS as error:
                    failures += 1
                    print(f"{label}: FAILED: {shown(message(error))}", file=err, flush=True)
                    continue
                ms = (time.perf_counter() - start) * 1000
                print(f"{label} → {shown(target)} ({ms:.0f} ms{notes})", file=out, flush=True)
    except KeyboardInterrupt as stop:
        word, status = _stopped(stop)
        what = f"{word} after writing {shown(target)}" if wrote_it else f"{word}, nothing written for it"
        print(f"[{i}/{total}] {shown(path)}: {what}", file=err, flush=True)
        print(f"matcap_creator: {word}: {written} of {total} written, {failures} failed, "
              f"{total - i} not started", file=err, flush=True)
        return status
    seconds = time.perf_counter() - began
    print(f"matcap_creator: {written} of {total} written, {failures} failed ({seconds:.1f} s)", file=out, flush=True)
    return 1 if failures else 0


def execute(argv) -> int:
    """The registered command: `argv` are the arguments after `--command matcap_creator`."""
    try:
        args = parser().parse_args(list(argv))
    except ValueError as error:
        print(f"matcap_creator: {shown(message(error))}", file=sys.stderr)
        return 1
    except _Exit as done:
        return done.status
    if args.command == "contact-sheet":
        return contact_sheet(args)
    install = None
    if args.install:
        from ..blender import studio

        # Each recipe file owns its installs: a re-run replaces its last one, and leaves the
        # other recipes' and every project's own alone.
        install = lambda bake, name, path: studio.install(bake, name, naming.owner_of_file(path))  # noqa: E731
    if args.command == "presets":
        from ..blender import presets

        # Named as the menu names them: a user preset named like a shipped one is "… (user)".
        return bake_files(args, presets.preset_files(), _read_preset, install,
                          lambda path: naming.slug(presets.preset_name(path)), kind="the preset")
    return bake_files(args, args.recipes, _read_recipe_file, install)
