"""The batch command:

    blender --background --command matcap_creator bake RECIPE.json... --out DIR
            [--size N] [--format png|png16|exr|exr2] [--overwrite] [--install]
    blender --background --command matcap_creator presets --out DIR [same options]
    blender --background --command matcap_creator contact-sheet --mesh MESH --matcaps FILE_OR_DIR...
            --out IMAGE [--cell N] [--overwrite]

`--preview MESH` (bake and presets) also writes `<name>_preview.png` beside each matcap: the
mesh (glTF or OBJ) drawn with it as Workbench would, natively (docs/preview.md).

One line per recipe (and its progress every 2 s while a large one bakes), then a summary; exit
code 0, or 1 with a clear message for each failed recipe (the others still finish). Ctrl+C
(SIGINT) stops the bake under way within a band of rows, leaves no partial file (an earlier file
of that name as it was), skips the rest and exits with 130. An unusable --out folder, or two recipes that would write
the same file (same name, different folders), stops the batch before anything is written.
`--help` prints the help and returns 0, bad arguments return 1: never SystemExit, which
would escape Blender's command callback."""

import argparse
import json
import contextlib
import os
import signal
import sys
import time

import matcap_native

from . import mesh_arrays, naming, worlds
from .files import EXTENSIONS
from .native_errors import NATIVE_ERRORS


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
PREVIEW_SIZE = 512


class _Preview:
    """A mesh to draw beside each baked matcap, framed from the front once, on `backend`."""

    def __init__(self, path: str, backend: str):
        self.backend = backend
        self.mesh = matcap_native.load_mesh(path)
        self.view, self.projection = matcap_native.frame(self.mesh, (PREVIEW_SIZE, PREVIEW_SIZE))

    def draw(self, matcap_path: str) -> str:
        """Draw the mesh with the matcap file into `<name>_preview.png` beside it (replaced: it
        belongs to the matcap just written)."""
        image = matcap_native.render_preview(
            self.mesh, matcap_path, self.view, self.projection, size=(PREVIEW_SIZE, PREVIEW_SIZE), samples=2,
            backend=self.backend, workbench=mesh_arrays.WORKBENCH,
        )
        target = os.path.splitext(matcap_path)[0] + "_preview.png"
        matcap_native.save_image(image, target, "png", overwrite=True)
        return target


def contact_sheet(args) -> int:
    """The contact-sheet command: exit 0, or 1 naming the file at fault."""
    err = sys.stderr
    paths = []
    for given in args.matcaps:
        if os.path.isdir(given):
            found = sorted(os.path.join(given, n) for n in os.listdir(given) if n.lower().endswith(MATCAP_EXTENSIONS))
            if not found:
                print(f"matcap_creator: --matcaps {given}: no matcap files in the folder", file=err)
                return 1
            paths.extend(found)
        else:
            paths.append(given)
    formats = {".png": "png", ".exr": "exr"}
    extension = os.path.splitext(args.out)[1].lower()
    if extension not in formats:
        print(f"matcap_creator: --out {args.out}: must end in .png or .exr", file=err)
        return 1
    try:
        mesh = matcap_native.load_mesh(args.mesh)
    except NATIVE_ERRORS as error:
        print(f"matcap_creator: --mesh: {error}", file=err)
        return 1
    try:
        sheet = matcap_native.contact_sheet(
            mesh, paths, cell=(args.cell, args.cell), samples=2, workbench=mesh_arrays.WORKBENCH
        )
        matcap_native.save_image(sheet, args.out, formats[extension], overwrite=args.overwrite)
    except NATIVE_ERRORS as error:
        print(f"matcap_creator: {error}", file=err)
        return 1
    print(f"{len(paths)} matcaps → {args.out} ({sheet.shape[1]}×{sheet.shape[0]})", file=sys.stdout)
    return 0


def _read_recipe_file(path: str) -> dict:
    return json.loads(matcap_native.read_recipe(path))


def _read_preset(path: str) -> dict:
    from . import presets

    return json.loads(matcap_native.normalize_recipe(presets.read_preset(path)))


def file_stem(path: str) -> str:
    return os.path.splitext(os.path.basename(path))[0]


def _target(args, path, name_of) -> tuple[str, str]:
    """The name and output file of the recipe file `path`."""
    stem = name_of(path)
    return stem, os.path.join(args.out, stem + EXTENSIONS[args.format])


def _collisions(args, paths, name_of) -> list[str]:
    """A message for each recipe file whose output file an earlier one of `paths` writes too."""
    first = {}
    clashes = []
    for path in paths:
        target = _target(args, path, name_of)[1]
        key = target.casefold()  # macOS and Windows folders ignore case
        if key in first:
            clashes.append(f"{first[key]} and {path} would both write {target}")
        else:
            first[key] = path
    return clashes


def _out_folder_problem(path: str):
    """Why the output folder `path` can't be used (None once it exists)."""
    if os.path.exists(path) and not os.path.isdir(path):
        return "is a file, not a folder"
    try:
        os.makedirs(path, exist_ok=True)
    except OSError as error:
        return f"cannot create the folder: {error.strerror or error}"
    return None


class _Recipe:
    """A recipe standing in for the bake `studio.install` saves: its `save` bakes the recipe
    straight into the file, as the batch writes every file, so no whole bake is ever held."""

    def __init__(self, recipe: dict, backend: str):
        self.recipe, self.backend = recipe, backend

    def save(self, path, format="png", overwrite=False):
        matcap_native.bake_to_file(self.recipe, path, format, overwrite=overwrite, backend=self.backend)


# Seconds between progress lines of one recipe's bake.
PROGRESS_EVERY_S = 2.0


@contextlib.contextmanager
def _interruptible():
    """Ctrl+C raises KeyboardInterrupt while the batch runs: `blender --background` installs a
    SIGINT handler of its own, which the native bakes would never see. Blender's is put back
    after (a handler set outside Python cannot be, and leaves the default: the command is
    Blender's last act)."""
    previous = signal.getsignal(signal.SIGINT)
    signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, signal.SIG_DFL if previous is None else previous)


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


def bake_files(args, paths, read, install=None, name_of=file_stem) -> int:
    """Bake each file of `paths` (its recipe from `read(path)`, its output named
    `name_of(path)`) with parsed `args`, straight into its file (the whole float passes of an
    8192² bake are never in memory); `install(bake, name, path)` registers a studio light from
    `bake`, which saves as a BakeResult does."""
    out, err = sys.stdout, sys.stderr
    # Checked before anything is written: with --overwrite the second would replace the
    # first's output, without it the batch would stop half done.
    clashes = _collisions(args, paths, name_of)
    for clash in clashes:
        print(f"matcap_creator: {clash}", file=err)
    if clashes:
        return 1
    problem = _out_folder_problem(args.out)
    if problem:
        print(f"matcap_creator: --out {args.out}: {problem}", file=err)
        return 1
    preview = None
    if args.preview:
        try:
            preview = _Preview(args.preview, args.backend)
        except NATIVE_ERRORS as error:
            print(f"matcap_creator: --preview: {error}", file=err)
            return 1
    failures = written = 0
    total = len(paths)
    began = time.perf_counter()
    with _interruptible():
        for i, path in enumerate(paths, 1):
            stem, target = _target(args, path, name_of)
            start = time.perf_counter()
            try:
                recipe = worlds.resolve(read(path), worlds.folder())
                if args.size is not None:
                    recipe["size"] = args.size
                image = (recipe.get("environment") or {}).get("image")
                for note in matcap_native.environment_warnings(image) if image else ():
                    print(f"[{i}/{total}] {path}: warning: {note}", file=err, flush=True)
                made_by = matcap_native.bake_to_file(
                    recipe, target, args.format, overwrite=args.overwrite, backend=args.backend,
                    progress=_progress_lines(f"[{i}/{total}] {path}", out),
                )
                written += 1
                notes = f", {made_by}"
                notes += f", installed as {install(_Recipe(recipe, args.backend), stem, path)}" if install else ""
                if preview is not None:
                    notes += f", preview {preview.draw(target)}"
            except NATIVE_ERRORS as error:
                failures += 1
                print(f"[{i}/{total}] {path}: FAILED: {error}", file=err, flush=True)
                continue
            except KeyboardInterrupt:
                print(f"[{i}/{total}] {path}: interrupted, nothing written for it", file=err, flush=True)
                print(f"matcap_creator: interrupted: {written} of {total} written, {failures} failed, "
                      f"{total - i} not started", file=err, flush=True)
                return 130
            ms = (time.perf_counter() - start) * 1000
            print(f"[{i}/{total}] {path} → {target} ({ms:.0f} ms{notes})", file=out, flush=True)
    seconds = time.perf_counter() - began
    print(f"matcap_creator: {written} of {total} written, {failures} failed ({seconds:.1f} s)", file=out, flush=True)
    return 1 if failures else 0


def execute(argv) -> int:
    """The registered command: `argv` are the arguments after `--command matcap_creator`."""
    try:
        args = parser().parse_args(list(argv))
    except ValueError as error:
        print(f"matcap_creator: {error}", file=sys.stderr)
        return 1
    except _Exit as done:
        return done.status
    if args.command == "contact-sheet":
        return contact_sheet(args)
    install = None
    if args.install:
        from . import studio

        # Each recipe file owns its installs: a re-run replaces its last one, and leaves the
        # other recipes' and every project's own alone.
        install = lambda bake, name, path: studio.install(bake, name, naming.owner_of_file(path))  # noqa: E731
    if args.command == "presets":
        from . import presets

        # Named as the menu names them: a user preset named like a shipped one is "… (user)".
        return bake_files(args, presets.preset_files(), _read_preset, install,
                          lambda path: naming.slug(presets.preset_name(path)))
    return bake_files(args, args.recipes, _read_recipe_file, install)
