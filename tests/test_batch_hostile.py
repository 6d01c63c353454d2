"""The batch command against hostile runs and files: SIGTERM mid-batch, temporary files an
earlier killed run left, outputs that are inputs, FIFOs among the matcaps, names holding
control characters, and an existing output's words for the command line."""

import json
import os
import pathlib
import signal
import subprocess
import sys
import textwrap
import time

import pytest

SCRIPTS = pathlib.Path(__file__).resolve().parents[1] / "scripts"
# Seconds or more of work (a fixed 16×16 at 2048²), on the CPU so that no GPU makes it short.
LONG = {"size": 2048, "samples": 16}
OBJ_QUAD = "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nf 1 2 3\nf 1 3 4\n"


def batch_process(tmp_path, *argvs) -> subprocess.Popen:
    """A Python process with bpy and the add-on that runs the batch command once for each argv
    (as Blender's command callback calls it) and prints `exit codes: [...]` last, as JSON."""
    script = textwrap.dedent(f"""
        import json, os, sys
        os.environ["BLENDER_USER_RESOURCES"] = {str(tmp_path / "user")!r}
        import bpy
        sys.path.insert(0, {str(SCRIPTS)!r})
        import blender_dev
        addon = blender_dev.enable_from_source()
        print("ready", flush=True)
        codes = [addon.cli.batch.execute(argv) for argv in {[list(map(str, a)) for a in argvs]!r}]
        print("exit codes:", json.dumps(codes), flush=True)
        sys.exit(codes[-1])
    """)
    return subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def exit_codes(stdout: str) -> list:
    return json.loads(stdout.rsplit("exit codes:", 1)[1])


def part_files(folder) -> list[str]:
    return sorted(p.name for p in pathlib.Path(folder).iterdir() if p.name.endswith(".part"))


# SIGTERM, and what a killed run left.


def test_sigterm_mid_batch_discards_the_partial_file_and_exits_143(tmp_path):
    recipes = []
    for name, recipe in (("first", {"size": 32}), ("second", LONG), ("third", {"size": 32})):
        recipes.append(tmp_path / f"{name}.json")
        recipes[-1].write_text(json.dumps(recipe))
    out = tmp_path / "out"
    out.mkdir()
    (out / "second.png").write_bytes(b"earlier")
    child = batch_process(tmp_path, ["bake", *recipes, "--out", out, "--format", "png", "--overwrite", "--backend", "cpu"])
    try:
        # The second recipe bakes into its temporary file: the moment a kill would leave it.
        baking = lambda: [name for name in part_files(out) if name.startswith(".second.png.")]  # noqa: E731
        deadline = time.monotonic() + 120
        while not baking() and child.poll() is None and time.monotonic() < deadline:
            time.sleep(0.01)
        assert baking(), "the second recipe's bake started"
        child.send_signal(signal.SIGTERM)
        stdout, stderr = child.communicate(timeout=60)
    finally:
        child.kill()
    assert child.returncode == 143, stderr[-3000:]
    assert "[2/3] " in stderr and "second.json: terminated, nothing written for it" in stderr
    assert "matcap_creator: terminated: 1 of 3 written, 0 failed, 1 not started" in stderr
    assert sorted(p.name for p in out.iterdir()) == ["first.png", "second.png"], "no .part file is left"
    assert (out / "second.png").read_bytes() == b"earlier"


def test_a_run_removes_the_temporary_files_an_earlier_killed_run_left_of_its_outputs(addon, tmp_path, capsys):
    recipe = tmp_path / "clay.json"
    recipe.write_text(json.dumps({"size": 16}))
    out = tmp_path / "out"
    out.mkdir()
    left = [".clay.png.aB3xY9.part", ".clay_preview.png.Zz0000.part"]
    kept = [
        ".gloss.png.aB3xY9.part",  # another output's
        ".clay.png.aB3xY.part",  # not the writer's six characters
        ".clay.png.aB3xY9.part.bak",
        "clay.png.aB3xY9.part",
        ".clay.exr.aB3xY9.part",  # an output of another format: not this run's
    ]
    for name in left + kept:
        (out / name).write_bytes(b"half a file")
    mesh = tmp_path / "quad.obj"
    mesh.write_text(OBJ_QUAD)
    assert addon.cli.batch.execute(["bake", str(recipe), "--out", str(out), "--format", "png", "--preview", str(mesh)]) == 0
    assert sorted(p.name for p in out.iterdir()) == sorted(kept + ["clay.png", "clay_preview.png"])
    printed = capsys.readouterr().out
    assert all(f"removed {out / name}, left by an earlier run" in printed for name in left), printed


def test_the_temporary_files_of_outputs_named_near_the_255_byte_limit_are_removed_too(addon, tmp_path, capsys):
    # A 247-byte output name: its temporary file carries its first 241 bytes (242 would cut
    # the "é" in half).
    stem = "a" * 241 + "é"
    recipe = tmp_path / f"{stem}.json"
    recipe.write_text(json.dumps({"size": 16}))
    out = tmp_path / "out"
    out.mkdir()
    left = f".{'a' * 241}.aB3xY9.part"
    kept = f".{'a' * 240}.aB3xY9.part"
    for name in (left, kept):
        (out / name).write_bytes(b"half a file")
    assert addon.cli.batch.execute(["bake", str(recipe), "--out", str(out), "--format", "png"]) == 0
    assert sorted(p.name for p in out.iterdir()) == sorted([f"{stem}.png", kept])
    assert f"removed {out / left}, left by an earlier run" in capsys.readouterr().out


def test_contact_sheet_removes_its_own_temporary_file_left_by_an_earlier_run(addon, tmp_path, capsys):
    matcaps = tmp_path / "caps"
    recipe = tmp_path / "m0.json"
    recipe.write_text(json.dumps({"size": 16}))
    assert addon.cli.batch.execute(["bake", str(recipe), "--out", str(matcaps), "--format", "png"]) == 0
    mesh = tmp_path / "quad.obj"
    mesh.write_text(OBJ_QUAD)
    (tmp_path / ".sheet.png.Qw3rTy.part").write_bytes(b"half a sheet")
    (tmp_path / ".other.png.Qw3rTy.part").write_bytes(b"not ours")
    argv = ["contact-sheet", "--mesh", str(mesh), "--matcaps", str(matcaps), "--out", str(tmp_path / "sheet.png"), "--cell", "16"]
    assert addon.cli.batch.execute(argv) == 0
    assert part_files(tmp_path) == [".other.png.Qw3rTy.part"]


# Outputs are never inputs.


def test_a_recipe_whose_output_is_the_recipe_file_itself_is_refused(addon, tmp_path, capsys):
    recipe = tmp_path / "clay.png"  # a recipe file of any name
    text = json.dumps({"size": 16})
    recipe.write_text(text)
    assert addon.cli.batch.execute(["bake", str(recipe), "--out", str(tmp_path), "--format", "png", "--overwrite"]) == 1
    err = capsys.readouterr().err
    assert f"matcap_creator: --out: {recipe} would replace {recipe}, the recipe file; nothing was written" in err
    assert recipe.read_text() == text
    assert sorted(p.name for p in tmp_path.iterdir()) == ["clay.png"]


def test_an_output_that_is_a_recipe_s_texture_or_the_preview_mesh_is_refused(addon, tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    texture = out / "gloss.png"
    texture.write_bytes(b"the texture")
    clay = tmp_path / "clay.json"
    clay.write_text(json.dumps({"size": 16}))
    gloss = tmp_path / "gloss.json"
    gloss.write_text(json.dumps({"size": 16, "texture": {"image": "out/gloss.png"}}))
    argv = ["bake", str(clay), str(gloss), "--out", str(out), "--format", "png", "--overwrite"]
    assert addon.cli.batch.execute(argv) == 1
    err = capsys.readouterr().err
    assert f"{out / 'gloss.png'} would replace {texture}, the texture of {gloss}; nothing was written" in err
    # A mesh linked under the name of a preview the run would write: the same file by another name.
    mesh = tmp_path / "quad.obj"
    mesh.write_text(OBJ_QUAD)
    os.link(mesh, out / "clay_preview.png")
    assert addon.cli.batch.execute(["bake", str(clay), "--out", str(out), "--format", "png", "--overwrite",
                                "--preview", str(mesh)]) == 1
    assert f"{out / 'clay_preview.png'} would replace {mesh}, the --preview mesh" in capsys.readouterr().err
    assert sorted(p.name for p in out.iterdir()) == ["clay_preview.png", "gloss.png"], "nothing was written"
    assert texture.read_bytes() == b"the texture" and mesh.read_text() == OBJ_QUAD


def test_a_contact_sheet_written_over_one_of_its_matcaps_is_refused(addon, tmp_path, capsys):
    caps = tmp_path / "caps"
    recipes = []
    for name in ("m0", "m1"):
        recipes.append(tmp_path / f"{name}.json")
        recipes[-1].write_text(json.dumps({"size": 16}))
    assert addon.cli.batch.execute(["bake", *map(str, recipes), "--out", str(caps), "--format", "png"]) == 0
    before = (caps / "m0.png").read_bytes()
    mesh = tmp_path / "quad.obj"
    mesh.write_text(OBJ_QUAD)
    capsys.readouterr()
    for target, matcaps in ((caps / "m0.png", [caps]), (caps / "m0.png", [caps / "m0.png", caps / "m1.png"])):
        argv = ["contact-sheet", "--mesh", str(mesh), "--matcaps", *map(str, matcaps), "--out", str(target), "--overwrite"]
        assert addon.cli.batch.execute(argv) == 1
        assert f"matcap_creator: --out: {target} would replace {caps / 'm0.png'}, a matcap; nothing was written" in capsys.readouterr().err
    assert (caps / "m0.png").read_bytes() == before


# FIFOs among the matcaps: never opened, so never waited on.


def test_contact_sheet_skips_fifos_in_a_folder_and_refuses_one_named(tmp_path):
    caps = tmp_path / "caps"
    recipe = tmp_path / "m0.json"
    recipe.write_text(json.dumps({"size": 16}))
    mesh = tmp_path / "quad.obj"
    mesh.write_text(OBJ_QUAD)
    caps.mkdir()
    os.mkfifo(caps / "pipe.png")
    (caps / "link.exr").symlink_to(caps / "pipe.png")
    sheet = ["contact-sheet", "--mesh", mesh, "--cell", "16", "--overwrite"]
    child = batch_process(
        tmp_path,
        ["bake", recipe, "--out", caps, "--format", "png"],
        sheet + ["--matcaps", caps, "--out", tmp_path / "sheet.png"],
        sheet + ["--matcaps", caps / "m0.png", caps / "pipe.png", "--out", tmp_path / "named.png"],
        sheet + ["--matcaps", caps / "link.exr", "--out", tmp_path / "linked.png"],
        # A FIFO as the mesh, or as a recipe, is refused as well.
        ["contact-sheet", "--mesh", caps / "pipe.png", "--matcaps", caps, "--out", tmp_path / "mesh.png"],
        ["bake", caps / "pipe.png", "--out", tmp_path / "out"],
    )
    try:
        stdout, stderr = child.communicate(timeout=60)
    finally:
        child.kill()
    assert exit_codes(stdout) == [0, 0, 1, 1, 1, 1], stderr[-3000:]
    assert f"matcap_creator: --mesh: {caps / 'pipe.png'}: cannot open the mesh: it is a pipe (FIFO)" in stderr
    assert f"[1/1] {caps / 'pipe.png'}: FAILED: {caps / 'pipe.png'}: cannot open the recipe: it is a pipe (FIFO)" in stderr
    assert "1 matcaps → " in stdout, "the folder gave its one regular file"
    assert f"matcap_creator: --matcaps {caps / 'pipe.png'}: cannot open the matcap: it is a pipe (FIFO)" in stderr
    assert f"matcap_creator: --matcaps {caps / 'link.exr'}: cannot open the matcap: it is a pipe (FIFO)" in stderr
    assert not (tmp_path / "named.png").exists() and not (tmp_path / "linked.png").exists()


# Names as the batch prints them.


def test_control_characters_in_names_are_printed_escaped(addon, tmp_path, capsys):
    good = tmp_path / "clear\x1b[2J\nscreen.json"
    good.write_text(json.dumps({"size": 16}))
    bad = tmp_path / "bad\x1b]0;title\x07\rname.json"
    bad.write_text("{not json")
    out = tmp_path / "out\x1b[31m"
    assert addon.cli.batch.execute(["bake", str(good), str(bad), "--out", str(out), "--format", "png"]) == 1
    captured = capsys.readouterr()
    for stream in (captured.out, captured.err):
        assert not any(c in stream for c in "\x1b\x07\r"), repr(stream)
    assert captured.out.count("\n") == 2 and captured.err.count("\n") == 1, "a line for each recipe and the summary"
    assert "clear\\x1b[2J\\nscreen.json → " in captured.out and "out\\x1b[31m" in captured.out
    assert "bad\\x1b]0;title\\x07\\rname.json: FAILED: " in captured.err
    assert sorted(os.listdir(out)) == ["clear\x1b[2J\nscreen.png"], "the file is named as the recipe says"


def test_an_existing_output_is_worded_for_the_command_line(addon, tmp_path, capsys):
    recipe = tmp_path / "clay.json"
    recipe.write_text(json.dumps({"size": 16}))
    out = tmp_path / "out"
    assert addon.cli.batch.execute(["bake", str(recipe), "--out", str(out), "--format", "png"]) == 0
    assert addon.cli.batch.execute(["bake", str(recipe), "--out", str(out), "--format", "png"]) == 1
    err = capsys.readouterr().err
    assert f"[1/1] {recipe}: FAILED: {out / 'clay.png'}: already exists (pass --overwrite to replace it)" in err
    assert "overwrite=True" not in err
    mesh = tmp_path / "quad.obj"
    mesh.write_text(OBJ_QUAD)
    (tmp_path / "sheet.png").write_bytes(b"earlier")
    argv = ["contact-sheet", "--mesh", str(mesh), "--matcaps", str(out), "--out", str(tmp_path / "sheet.png"), "--cell", "16"]
    assert addon.cli.batch.execute(argv) == 1
    err = capsys.readouterr().err
    assert f"matcap_creator: {tmp_path / 'sheet.png'}: already exists (pass --overwrite to replace it)" in err
    assert "overwrite=True" not in err and (tmp_path / "sheet.png").read_bytes() == b"earlier"


@pytest.mark.parametrize("text, shown", [
    ("plain name é ü 名", "plain name é ü 名"),
    ("a\nb\tc\x1b[2Jd\x7f", "a\\nb\\tc\\x1b[2Jd\\x7f"),
    ("right\u202eto left", "right\\u202eto left"),
    ("not utf-8 \udcff", "not utf-8 \\udcff"),
    ("C:\\recipes\\clay.json", "C:\\recipes\\clay.json"),
])
def test_shown_escapes_what_would_move_the_terminal_and_nothing_else(addon, text, shown):
    assert addon.cli.batch.shown(text) == shown
