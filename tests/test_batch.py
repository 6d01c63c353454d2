"""The batch command, called as Blender calls it (`execute(argv)`)."""

import json

import bpy
import matcap_native
import pytest


@pytest.fixture
def recipes(tmp_path):
    good = tmp_path / "clay.json"
    good.write_text(json.dumps({"size": 64, "material": {"shininess": 10}}))
    second = tmp_path / "gloss.json"
    second.write_text(json.dumps({"size": 64, "material": {"shininess": 300, "ks": 1}}))
    bad = tmp_path / "broken.json"
    bad.write_text(json.dumps({"lights": [{"direction": [0, 0, 0]}]}))
    return good, second, bad


def test_bake_every_recipe_with_a_line_each(addon, recipes, tmp_path, capsys):
    good, second, _ = recipes
    out = tmp_path / "out"
    assert addon.cli.batch.execute(["bake", str(good), str(second), "--out", str(out), "--format", "png", "--size", "32"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 3 and lines[0].startswith("[1/2] ") and "clay.png" in lines[0]
    assert lines[2].startswith("matcap_creator: 2 of 2 written, 0 failed (") and lines[2].endswith(" s)")
    assert sorted(p.name for p in out.iterdir()) == ["clay.png", "gloss.png"]
    image = bpy.data.images.load(str(out / "clay.png"))
    assert tuple(image.size) == (32, 32), "--size overrides the recipe"


def test_a_bad_recipe_fails_alone_with_exit_code_1(addon, recipes, tmp_path, capsys):
    good, second, bad = recipes
    out = tmp_path / "out"
    assert addon.cli.batch.execute(["bake", str(good), str(bad), str(second), "--out", str(out)]) == 1
    captured = capsys.readouterr()
    assert "[2/3]" in captured.err and "lights[0].direction: must be non-zero" in captured.err
    assert sorted(p.name for p in out.iterdir()) == ["clay.exr", "gloss.exr"], "the others still finish"
    # Existing outputs are kept unless --overwrite.
    assert addon.cli.batch.execute(["bake", str(good), "--out", str(out)]) == 1
    assert "already exists" in capsys.readouterr().err
    assert addon.cli.batch.execute(["bake", str(good), "--out", str(out), "--overwrite"]) == 0


def test_install_registers_studio_lights_owned_by_each_recipe_file(addon, recipes, tmp_path, scene, capsys):
    good, second, _ = recipes
    owner = addon.core.naming.owner_of_file(str(good))
    assert addon.cli.batch.execute(["bake", str(good), str(second), "--out", str(tmp_path / "o"), "--install"]) == 0
    assert f"installed as mcc_clay_{owner}_v001.exr" in capsys.readouterr().out
    names = [light.name for light in bpy.context.preferences.studio_lights]
    gloss = f"mcc_gloss_{addon.core.naming.owner_of_file(str(second))}_v001.exr"
    assert f"mcc_clay_{owner}_v001.exr" in names and gloss in names, "one recipe's install keeps the other's"
    # A re-run replaces that recipe's earlier install only.
    assert addon.cli.batch.execute(["bake", str(good), "--out", str(tmp_path / "o"), "--install", "--overwrite"]) == 0
    names = [light.name for light in bpy.context.preferences.studio_lights]
    assert f"mcc_clay_{owner}_v002.exr" in names and f"mcc_clay_{owner}_v001.exr" not in names and gloss in names


def test_install_beside_another_format_installs_the_two_pass_file(addon, recipes, tmp_path, scene, user_matcaps, capsys):
    import matcap_native

    good, _, _ = recipes
    out = tmp_path / "o"
    assert addon.cli.batch.execute(["bake", str(good), "--out", str(out), "--format", "png", "--install"]) == 0
    installed = capsys.readouterr().out.split("installed as ")[1].split(")")[0]
    assert (out / "clay.png").read_bytes()[:4] == b"\x89PNG"
    matcap_native.bake(json.loads(matcap_native.read_recipe(good))).save(tmp_path / "whole.exr", "exr2")
    assert (user_matcaps / installed).read_bytes() == (tmp_path / "whole.exr").read_bytes()


def test_the_add_ons_formats_are_the_native_ones(addon):
    import matcap_native

    assert sorted(key for key, *_ in addon.core.files.FORMATS) == sorted(matcap_native.FORMATS)


def test_bad_arguments_exit_1_with_a_message(addon, capsys):
    assert addon.cli.batch.execute(["bake", "x.json"]) == 1
    assert "--out" in capsys.readouterr().err
    assert addon.cli.batch.execute(["frobnicate"]) == 1


@pytest.mark.parametrize(
    "where, message",
    [
        ("file", "is a file, not a folder"),
        ("read-only", "cannot create the folder: Read-only file system"),
        ("impossible", "cannot create the folder: Not a directory"),
    ],
)
def test_an_unusable_out_folder_is_reported_not_raised(addon, recipes, tmp_path, request, capsys, where, message):
    if where == "file":
        out = tmp_path / "a-file"
        out.write_text("")
    elif where == "read-only":
        out = request.getfixturevalue("read_only_dir") / "out"
    else:
        out = "/dev/null/x"
    good, _, _ = recipes
    assert addon.cli.batch.execute(["bake", str(good), "--out", str(out)]) == 1
    assert f"matcap_creator: --out {out}: {message}" in capsys.readouterr().err


@pytest.mark.parametrize("overwrite", [[], ["--overwrite"]])
def test_recipes_writing_the_same_file_fail_before_anything_is_written(addon, tmp_path, capsys, overwrite):
    first = tmp_path / "clay.json"
    (tmp_path / "sub").mkdir()
    second = tmp_path / "sub" / "clay.json"
    for path in (first, second):
        path.write_text(json.dumps({"size": 32}))
    out = tmp_path / "out"
    assert addon.cli.batch.execute(["bake", str(first), str(second), "--out", str(out), *overwrite]) == 1
    err = capsys.readouterr().err
    assert f"{first} and {second} would both write {out / 'clay.exr'}" in err
    assert not out.exists(), "nothing is written, not even the folder"


@pytest.mark.parametrize("argv", [["--help"], ["bake", "--help"], ["presets", "--help"]])
def test_help_prints_to_stdout_and_exits_0(addon, capsys, argv):
    assert addon.cli.batch.execute(argv) == 0
    captured = capsys.readouterr()
    assert captured.out.startswith("usage: blender --background --command matcap_creator") and not captured.err


# A quad in OBJ's x-y plane: Blender's x-z plane once converted to +Z up, facing its front view.
OBJ_QUAD = "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nf 1 2 3\nf 1 3 4\n"


def _drawn_at(path, x, y) -> bool:
    """Whether pixel (x, y) from the top-left of an image differs from its corner's: the mesh
    was drawn there."""
    image = bpy.data.images.load(str(path))
    width, height = image.size
    pixels = list(image.pixels)
    at = lambda x, y: pixels[((height - 1 - y) * width + x) * 4:][:3]  # noqa: E731
    return at(x, y) != at(0, 0)


@pytest.fixture
def mesh_file(tmp_path):
    path = tmp_path / "quad.obj"
    path.write_text(OBJ_QUAD)
    return path


def test_contact_sheet_draws_a_mesh_with_each_matcap_of_a_folder(addon, recipes, mesh_file, tmp_path, capsys):
    good, second, _ = recipes
    matcaps = tmp_path / "matcaps"
    assert addon.cli.batch.execute(["bake", str(good), str(second), "--out", str(matcaps), "--size", "32"]) == 0
    out = tmp_path / "sheet.png"
    argv = ["contact-sheet", "--mesh", str(mesh_file), "--matcaps", str(matcaps), "--out", str(out), "--cell", "48"]
    assert addon.cli.batch.execute(argv) == 0
    assert "2 matcaps" in capsys.readouterr().out
    image = bpy.data.images.load(str(out))
    # Two cells side by side, each 48 wide, 48 tall and a 12-pixel label strip.
    assert tuple(image.size) == (96, 60)
    assert _drawn_at(out, 24, 24) and _drawn_at(out, 72, 24), "the mesh in each cell"
    assert addon.cli.batch.execute(argv) == 1, "an existing sheet is kept unless --overwrite"
    assert "already exists" in capsys.readouterr().err
    assert addon.cli.batch.execute(argv + ["--overwrite"]) == 0


def test_contact_sheet_of_a_baked_folder_takes_each_matcap_once_and_no_previews(addon, recipes, mesh_file, tmp_path, capsys):
    # The README's sequence: bake with previews (two formats of each recipe), then a sheet of
    # the folder.
    good, second, _ = recipes
    baked = tmp_path / "baked"
    for fmt in ("exr2", "png"):
        assert addon.cli.batch.execute(["bake", str(good), str(second), "--out", str(baked), "--size", "32",
                                    "--format", fmt, "--preview", str(mesh_file)]) == 0
    # A picture drawn with matcaps under another name is known by its marker.
    (baked / "clay_preview.png").rename(baked / "renamed.png")
    assert matcap_native.is_preview(baked / "renamed.png") and not matcap_native.is_preview(baked / "clay.png")
    assert sorted(p.name for p in baked.iterdir()) == ["clay.exr", "clay.png", "gloss.exr", "gloss.png", "gloss_preview.png",
                                                       "renamed.png"]
    assert addon.cli.batch._matcap_files(str(baked)) == [str(baked / "clay.exr"), str(baked / "gloss.exr")]
    out = tmp_path / "sheet.png"
    argv = ["contact-sheet", "--mesh", str(mesh_file), "--matcaps", str(baked), "--out", str(out), "--cell", "48"]
    assert addon.cli.batch.execute(argv) == 0
    assert "2 matcaps" in capsys.readouterr().out
    assert matcap_native.is_preview(out), "a sheet is a picture, not a matcap, for the next sheet"


@pytest.mark.parametrize(
    "option, value, message",
    [
        ("--mesh", "missing.glb", "--mesh"),
        ("--matcaps", "notes.txt", "notes.txt"),
        ("--matcaps", "empty", "no matcap files"),
        ("--out", "sheet.bmp", "must end in .png or .exr"),
    ],
)
def test_contact_sheet_bad_input_exits_1_naming_the_file(addon, mesh_file, tmp_path, capsys, option, value, message):
    (tmp_path / "notes.txt").write_text("not a matcap")
    (tmp_path / "empty").mkdir()
    arguments = {"--mesh": str(mesh_file), "--matcaps": str(tmp_path / "notes.txt"), "--out": str(tmp_path / "s.png")}
    arguments[option] = str(tmp_path / value)
    argv = ["contact-sheet"] + [x for pair in arguments.items() for x in pair]
    assert addon.cli.batch.execute(argv) == 1
    assert message in capsys.readouterr().err


def test_bake_with_preview_writes_a_picture_beside_each_matcap(addon, recipes, mesh_file, tmp_path, capsys):
    good, _, _ = recipes
    out = tmp_path / "out"
    assert addon.cli.batch.execute(["bake", str(good), "--out", str(out), "--preview", str(mesh_file)]) == 0
    assert "preview" in capsys.readouterr().out
    assert sorted(p.name for p in out.iterdir()) == ["clay.exr", "clay_preview.png"]
    image = bpy.data.images.load(str(out / "clay_preview.png"))
    assert tuple(image.size) == (512, 512) and _drawn_at(out / "clay_preview.png", 256, 256)
    assert addon.cli.batch.execute(["bake", str(good), "--out", str(tmp_path / "o2"), "--preview", "nowhere.glb"]) == 1
    assert "--preview" in capsys.readouterr().err
